camera:
  driver: v4l2
  v4l2:
    device: /dev/video0
    pixel_format: nv12
