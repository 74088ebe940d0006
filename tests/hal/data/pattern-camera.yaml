# A camera section as the daemon configuration will hold it (docs/camera.md).
camera:
  driver: pattern
  width_px: 80
  height_px: 60
  frame_rate_hz: 20
  output: gray8
  pattern: {kind: checker}
