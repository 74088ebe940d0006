format: camploc-recording
version: 1
source: sim
width_px: 640
height_px: 240
pixel_format: bgr8
frame_rate_hz: 10
image_codec: png
intrinsics: {fx_px: 300, fy_px: 300, cx_px: 320, cy_px: 120}
