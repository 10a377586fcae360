# The paper's Figure 3 as a measurement: depth error against depth for baselines of
# 0.1, 0.2, 0.5, 1 and 2 m. In the default building, two robots stand side by side near
# one corner of a room and look across it to the far corner (about 6.6 m away), once per
# baseline, parallel (no vergence); everything else is the default mission's.
run: baselines
world:
  seed: 2026
  num_rooms: 4
  room_width: [4.5, 6.0]
  room_depth: [4.5, 6.0]
  posters_per_room: [4, 8]
camera:
  width: 640
  height: 480
  hfov_deg: 60
render:
  # the default mission's renderer: 16 samples per pixel denoised, one indirect bounce
  spp: 16
  denoiser: oidn
  max_depth: 3
plan:
  mode: manual
  stations:
    - id: b010
      left: {robot: r0, x: 9.558, y: 7.168, yaw_deg: -130.4}
      right: {robot: r1, x: 9.482, y: 7.232, yaw_deg: -130.4}
    - id: b020
      left: {robot: r0, x: 9.596, y: 7.135, yaw_deg: -130.4}
      right: {robot: r1, x: 9.444, y: 7.265, yaw_deg: -130.4}
    - id: b050
      left: {robot: r0, x: 9.710, y: 7.038, yaw_deg: -130.4}
      right: {robot: r1, x: 9.330, y: 7.362, yaw_deg: -130.4}
    - id: b100
      left: {robot: r0, x: 9.901, y: 6.876, yaw_deg: -130.4}
      right: {robot: r1, x: 9.139, y: 7.524, yaw_deg: -130.4}
    - id: b200
      left: {robot: r0, x: 10.282, y: 6.552, yaw_deg: -130.4}
      right: {robot: r1, x: 8.758, y: 7.848, yaw_deg: -130.4}
# and its stereo: no left-right check (configs/default.yaml)
calibrate:
  refine_stereo: {lr_max_diff: null}
dense:
  lr_max_diff: null
