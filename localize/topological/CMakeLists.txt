# camploc::topological: stage 1, which place of the camp an image shows:
# global descriptors, PCA and the linear discriminant, per-place Gaussian
# mixtures, the HMM and its baselines, the topological model and its map
# sections.
camploc_add_library(topological
    SOURCES src/descriptor.cpp src/pca.cpp src/gmm.cpp src/hmm.cpp src/topo_model.cpp
            src/topo_map.cpp
    PUBLIC_DEPS camploc::site opencv_core fmt::fmt
    PRIVATE_DEPS opencv_imgproc opencv_objdetect)
