# Rig: KITTI raw (2011_09_26), Velodyne HDL-64E + left colour camera (image_02), for replays and
# the offline command. Intrinsics: P_rect_02 of calib_cam_to_cam.txt (rectified image 1242x375).
rig: kitti

lidar:
  model: HDL-64E
  source: ""                          # replays give --lidar explicitly
  metadata: ""
  rate_hz: 10
  max_points: 131072

camera:
  model: kitti_image_02
  source: ""
  width: 1242
  height: 375
  fps: 10
  gray: true
  intrinsics:
    fx: 721.5377
    fy: 721.5377
    cx: 609.5593
    cy: 172.854
    distortion_model: plumb_bob
    distortion: []

daemon:
  state_dir: ./galibr-state
  auto_start: true
  can:
    backend: log:galibr-can.log
    bitrate: 500000
    period_ms: 100
  threads:
    can:         {policy: fifo,  priority: 80, cpu: -1}
    lidar:       {policy: fifo,  priority: 70, cpu: -1}
    camera:      {policy: fifo,  priority: 65, cpu: -1}
    lidar_frontend: {policy: other, nice: 0, cpu: -1}
    calibration: {policy: other, nice: 5,     cpu: -1}
  memory:
    lock: false
  rings:
    scan_slots: 8
    frame_slots: 16
    sample_slots: 16
    command_slots: 16
  health:
    lidar_timeout_ms: 300
    camera_timeout_ms: 300
  time_sync:
    mode: none                        # recorded sequences carry one clock
    max_offset_jitter_ms: 5
    max_abs_offset_ms: 20
