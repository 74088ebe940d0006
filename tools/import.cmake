# camploc import: posed image sequences (KITTI, TUM, GNSS CSV, image folders)
# into survey folders and recordings (docs/real-video.md).
target_sources(camploc PRIVATE camploc/import_commands.cpp)
target_link_libraries(camploc PRIVATE camploc::hal camploc::mapping camploc::eval
    opencv_imgcodecs opencv_imgproc)
