# Stage 1, topological localization (issue 6): descriptors, PCA, mixtures,
# HMM classifiers, the topological model and the map file container.
target_sources(camploc_localize PRIVATE
    ${CMAKE_CURRENT_LIST_DIR}/src/map_file.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/descriptor.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/pca.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/gmm.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/hmm.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/topo_model.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/topo_map.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/topo_eval.cpp)
target_link_libraries(camploc_localize PUBLIC opencv_core opencv_imgproc opencv_imgcodecs fmt::fmt
    PRIVATE opencv_objdetect ZLIB::ZLIB Threads::Threads)
