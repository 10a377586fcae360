# The hard case for cooperative calibration: small repeating wall and floor tiles (every
# 0.75 m), few unique posters, 2 m baselines with strong vergence, and twice the default
# odometry drift, so the robots' priors are loose. Ungated matching latches onto the
# repeated tiles; gating by the pose priors must reject them.
run: hard
world:
  seed: 11
  num_rooms: 2
  room_width: [4.5, 5.5]
  room_depth: [4.5, 5.5]
  posters_per_room: [0, 1]
  texture_size: 256
  texture_extent: 0.75
camera:
  width: 640
  height: 480
  hfov_deg: 60
render:
  spp: 16
plan:
  mode: auction
  seed: 1
  baseline: 2.0
  coverage: 0.8
  max_stations: 10
  odometry:
    trans_std: 0.02
    yaw_std_per_m_deg: 0.2
    yaw_std_per_rad_deg: 0.4
  robots:
    - {id: r0, x: 0.5, y: 0.6}
    - {id: r1, x: 0.5, y: 1.4}
    - {id: r2, x: 5.0, y: 0.6}
    - {id: r3, x: 5.0, y: 1.4}
