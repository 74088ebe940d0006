# camplocd configuration for a rover: a V4L2 camera and a SocketCAN bus.
# Every key is checked at start-up: a misspelt or unknown key, or a value out
# of range, stops the daemon with a message that names this file, the line
# and the key. Relative paths are relative to this file's folder.
# config/camplocd-replay.yaml replays a recording instead.

log:
  # debug | info | notice | warning | error
  level: info
  # Per-component overrides, by log category: camera, can.commands, daemon,
  # daemon.pipeline (any other is refused).
  categories:
    daemon: info

loop:
  # Fixed loop rate in Hz, 1 to 30.
  rate_hz: 10

# The site map built by `camploc map build`.
map: /var/lib/camploc/site.map

# The camera (docs/camera.md lists every key). Without this section:
# V4L2 on /dev/video0.
camera:
  driver: v4l2                 # v4l2 | libcamera | recording | pattern
  width_px: 640
  height_px: 240
  frame_rate_hz: 30
  output: bgr8
  # The intrinsics of the undistorted image; stage 2 needs them (when absent,
  # those of the map's geometric survey are used).
  intrinsics: {fx_px: 320, fy_px: 320, cx_px: 320, cy_px: 120}
  v4l2:
    device: /dev/video0        # or a /dev/v4l/by-id name, stable across reboots
    pixel_format: auto
    buffers: 4
    reopen_initial_ms: 200     # after the camera is lost, retry after 200 ms ...
    reopen_max_ms: 5000        # ... doubling up to 5 s

# The CAN transport (hal/can_config.h). Without this section: SocketCAN on can0.
can:
  transport: socketcan         # socketcan | candump | memory
  interface: can0
  fd: false

# Addresses and priorities on the bus (docs/can-protocol.md).
protocol:
  source_address: 128          # camploc (0x80)
  controller_address: 39       # commands accepted only from 0x27; 255 accepts any
  priority_pose: 2
  priority_safety: 3
  priority_health: 6

localizer:
  classifier: hmm              # hmm | ml | bayes (stage 1)
  detect_outliers: true        # "no place explains the image" from the map's thresholds
  stage2: true                 # geometric stage in places with a geometric model
  stage2_budget_ms: 60         # one stage-2 run stops at this budget with its best answer
  stage2_worker: true          # stage 2 on a worker thread: the loop never waits for it
                               # (lock-step replay: overlapped with the next frame, same output)
  stage2_max_features: 500     # SIFT keypoints of a query image
  stage2_feature_downscale: 0.5  # SIFT on the frame resized by this: 0.5 costs half of 1.0 (docs/daemon.md)
  stage2_min_agreeing_views: 2 # with stage2_resection false: verified views agreeing on the
                               # heading for a continuous pose
  stage2_resection: true       # continuous pose by resection on points triangulated between
                               # survey views (camera level at the survey's height); false:
                               # from the bearings of the agreeing views (docs/geometric.md)
  tracker: true                # the pose between stage-2 fixes (docs/daemon.md, docs/tracking.md)
  tracker_max_sigma_m: 3.0     # no tracked pose past this position sigma
  tracker_acceleration_sigma: 0.5      # m/s^2, the motion model's noise
  tracker_yaw_acceleration_sigma: 0.5  # rad/s^2
  tracker_fix_sigma_scale: 2.0 # each stage-2 fix's sigma times this in the tracker
  tracker_kidnap_distance_m: 30 # stage 1 naming a place this far from the track (twice) challenges it
  tracker_challenger_fixes: 1  # stage 2's continuous poses of that place that then drop the track
  tracker_challenger_cell_answers: 1           # ... or its cell answers, camera only (0 never)
  tracker_challenger_cell_answers_odometry: 0  # ... while odometry carries the track (0 never)
  tracker_search_after_s: 0.5  # s without a fix before stage 2 also looks where stage 1 says
  tracker_odometry_speed_sigma: 0.4       # m/s, one wheel-speed sample's weight (odometry:)
  tracker_odometry_yaw_rate_sigma: 0.05   # rad/s, one yaw-rate sample's weight
  tracker_lateral_speed_sigma: 0.1        # m/s, slip across the heading
  place_hysteresis_m: 0.2      # how far past its place's edge the tracked position goes before the place changes
  # The mode machine (daemon/mode_machine.h).
  confident_above: 0.8         # best-place posterior that counts as confident
  unconfident_below: 0.5       # below this counts towards "lost"; <= confident_above
  ticks_to_confirm: 2          # confident ticks to leave localizing / lost
  ticks_to_lose: 5             # unconfident ticks to declare lost

# Optional real-time settings; a refusal (EPERM without the limits) is logged
# and the daemon carries on.
realtime:
  fifo_priority: 0             # 1..99: SCHED_FIFO for the loop thread; 0: leave it
  cpus: []                     # CPU affinity, e.g. [1]; empty: leave it
  lock_memory: false           # mlockall after the map is loaded

# Return-to-camp guidance (docs/guidance.md). With a goal, GuidanceStatus and
# GuidanceWaypoint go out from the first tick; a set-goal or clear-goal
# command from the vehicle controller replaces it, and it survives a map
# reload (SIGHUP) unless this section changed (then the new goal applies). The goal is checked against the map's site at start-up:
# a place or tag the site lacks, or one that is restricted, stops the daemon
# with exit code 2 and a message naming this file, the line and the key.
#guidance:
#  goal: fuel                  # a tag (fuel, unload, garage, ...), place:NAME or place:ID

# The drive system's odometry on the same bus (docs/daemon.md, Odometry):
# wheel speed and yaw rate for the pose tracker between stage-2 fixes.
# Without this section the tracker runs on the camera alone. Read at start.
#odometry:
#  protocol: j1939             # j1939 (CCVS1 65265 + VDC2 61449) | nmea2000 (128259 + 127251) | none
#  source_address: 11          # of the drive system's messages; absent: any
#  invert_yaw_rate: false      # true: the sender's yaw rate has the other sign than its standard's
#  stale_after_s: 0.2          # no message for this long: stale, the tracker goes on without it
#  max_speed_mps: 10           # faster is refused as out of range
#  max_yaw_rate: 2.0           # rad/s; faster is refused as out of range
#  stuck_after_s: 0.4          # one raw value this long (a still wheel's 0 apart): stuck, refused
