# Stage 1, topological localization (issue 6).
camploc_add_test(topo_test
    SOURCES topo/descriptor_test.cpp topo/pca_gmm_test.cpp topo/hmm_test.cpp
            topo/map_file_test.cpp
    DEPS camploc::localize)
