# camplocd replaying a recorded drive in lock-step, with the CAN output written
# to a candump log instead of a bus:
#   camplocd -c config/camplocd-replay.yaml
# Lock-step: every frame is localized, as fast as the machine allows, on the
# recording's clock; camplocd exits 0 at the end of the recording, and two
# runs write byte-identical logs (the log is appended to: remove it first).
# Paths are relative to this file's folder (tools/demo.sh writes out/demo/).

map: ../out/demo/site.map

camera:
  driver: recording
  recording:
    path: ../out/demo/drive
    mode: lockstep             # lockstep | realtime (paced by the recorded times)

can:
  transport: candump
  interface: can0
  log:
    output: ../out/demo/camploc-can.log

localizer:
  stage2: true

# Return-to-camp guidance from the first frame (see config/camplocd.yaml):
#guidance:
#  goal: fuel                  # a tag, place:NAME or place:ID
