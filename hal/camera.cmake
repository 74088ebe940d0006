# The camera layer: frame-source interface, driver registry, pixel
# conversion, and the v4l2, libcamera, recording and pattern drivers.
target_sources(camploc_hal PRIVATE
    src/camera/frame_source.cpp
    src/camera/pixel_convert.cpp
    src/camera/pattern_source.cpp
    src/camera/recording_source.cpp
    src/camera/v4l2_device.cpp
    src/camera/v4l2_source.cpp)
target_link_libraries(camploc_hal PUBLIC camploc::core ${CAMPLOC_YAML_TARGET}
    PRIVATE opencv_imgproc opencv_imgcodecs opencv_videoio fmt::fmt)
if(CAMPLOC_HAVE_LIBCAMERA)
    target_sources(camploc_hal PRIVATE src/camera/libcamera_source.cpp)
    target_compile_definitions(camploc_hal PRIVATE CAMPLOC_HAVE_LIBCAMERA=1)
    target_link_libraries(camploc_hal PRIVATE PkgConfig::LIBCAMERA)
endif()
