# Rig: quadruped robot, Ouster OS0-128 (1024x10) + Intel RealSense D435i colour stream over UVC.
# Read by galibrd (section `daemon`, plus `lidar`/`camera` for its sources); other sections may be
# read by the calibrator's own config loader. Units: SI unless the key says otherwise.
rig: quadruped_os0_d435i

lidar:
  model: OS0-128
  source: udp:0.0.0.0:7502            # default for --lidar
  metadata: ""                        # sensor metadata JSON (--metadata); required with udp
  rate_hz: 10
  max_points: 131072                  # 128 x 1024 (capacity reserved in every scan slot)

camera:
  model: D435i
  source: v4l2:/dev/video4            # default for --camera (pick the YUYV colour node)
  width: 1280
  height: 720
  fps: 30
  gray: true                          # slots hold 8-bit gray images
  # Pinhole intrinsics of the colour imager at 1280x720. Placeholder values of the D435i class:
  # replace them with the unit's factory calibration (rs-enumerate-devices -c).
  intrinsics:
    fx: 910.0
    fy: 910.0
    cx: 640.0
    cy: 360.0
    distortion_model: plumb_bob
    distortion: [0.0, 0.0, 0.0, 0.0, 0.0]

daemon:
  state_dir: /var/lib/galibr          # persisted calibration (--state-dir overrides)
  auto_start: true                    # start collecting at boot (else wait for a START command)
  can:
    backend: socketcan:can0           # --can overrides: socketcan:IFACE | gs_usb[:SERIAL] | log:FILE | udp:HOST:PORT
    bitrate: 500000                   # gs_usb only (socketcan: set with `ip link`)
    period_ms: 100                    # cyclic transmission of every GALIBR_* message
  threads:                            # policy fifo|other; priority 1..99 (fifo); nice (other); cpu -1 = any
    can:         {policy: fifo,  priority: 80, cpu: 1}
    lidar:       {policy: fifo,  priority: 70, cpu: 2}
    camera:      {policy: fifo,  priority: 65, cpu: 3}
    lidar_frontend: {policy: other, nice: 0, cpu: -1}   # odometry + ground, per scan (compute)
    calibration: {policy: other, nice: 5,     cpu: -1}
  memory:
    lock: true                        # mlockall(MCL_CURRENT|MCL_FUTURE) after allocating pools
  rings:
    scan_slots: 8                     # preallocated LidarScan slots (LiDAR receive thread -> LiDAR front end);
                                      # 0.8 s at 10 Hz: absorbs front-end bursts (a dropped scan is a gap in the odometry)
    frame_slots: 16                   # preallocated camera frame slots (absorb a GP-init run in the calibration thread)
    sample_slots: 16                  # LiDAR front-end results (front-end thread -> calibration)
    command_slots: 16                 # CAN commands (CAN thread -> calibration)
  health:
    lidar_timeout_ms: 300             # no scan for this long -> LidarAlive = 0
    camera_timeout_ms: 200
  time_sync:
    mode: estimate                    # estimate: map camera stamps to the LiDAR clock from host
                                      # arrival times (lower envelope); none: stamps already share a clock
    max_offset_jitter_ms: 5           # estimate: window-to-window change above this -> ClockOffsetBad
    max_abs_offset_ms: 20             # none: |camera - LiDAR| above this -> ClockOffsetBad
