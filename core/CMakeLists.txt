# core: vocabulary types shared by every module (frame, pose, camera
# intrinsics, place belief, result type, time), logging, validating YAML
# access, and the binary encoding and CRC-32 of camploc's files. No devices.
camploc_add_library(core
    SOURCES src/binary_io.cpp src/camera_intrinsics.cpp src/files.cpp src/log.cpp src/parse.cpp
        src/result.cpp src/statistics.cpp src/yaml.cpp
    PUBLIC_DEPS opencv_core Eigen3::Eigen fmt::fmt ${CAMPLOC_YAML_TARGET} Threads::Threads
    PRIVATE_DEPS ZLIB::ZLIB)
