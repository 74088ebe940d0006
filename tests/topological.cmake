# Stage 1, topological localization (localize/topological,
# camploc::topological).
camploc_add_test(topo_test
    SOURCES topological/descriptor_test.cpp topological/pca_gmm_test.cpp
            topological/hmm_test.cpp
    DEPS camploc::topological)
# The map file and the model's sections in it; the models are trained with
# the mapping library's descriptor extraction and training.
camploc_add_test(topo_map_file_test
    SOURCES topological/map_file_test.cpp
    DEPS camploc::mapping)
if(TARGET camploc_sim)
    # Stage 1 through the camera path: rendered survey, YUYV round-tripped
    # queries (hal's conversion), in memory.
    camploc_add_test(topo_camera_path_test
        SOURCES topological/camera_path_test.cpp
        DEPS camploc::sim camploc::mapping camploc::hal)
endif()
