# The V4L2 output writer: feeds frames into a video output node,
# e.g. vivid's, for the bench's output-to-capture loop.
target_sources(camploc_hal PRIVATE src/camera/v4l2_output.cpp)
