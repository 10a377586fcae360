# The default mission: four rooms along a corridor, four robots, 640x480 renders.
run: default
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
  spp: 64
plan:
  mode: manual
  stations:
    - id: s00
      left: {robot: r0, x: 1.8, y: 3.0, yaw_deg: 88}
      right: {robot: r1, x: 2.8, y: 3.0, yaw_deg: 92}
    - id: s01
      left: {robot: r1, x: 8.0, y: 3.2, yaw_deg: 87}
      right: {robot: r0, x: 9.0, y: 3.2, yaw_deg: 93}
    - id: s02
      left: {robot: r2, x: 3.0, y: -1.0, yaw_deg: -92}
      right: {robot: r3, x: 2.0, y: -1.0, yaw_deg: -88}
    - id: s03
      left: {robot: r3, x: 8.5, y: -1.2, yaw_deg: -93}
      right: {robot: r2, x: 7.5, y: -1.2, yaw_deg: -87}
    - id: s04
      left: {robot: r2, x: 6.5, y: -3.0, yaw_deg: -2}
      right: {robot: r3, x: 6.5, y: -4.0, yaw_deg: 2}
    - id: s05
      left: {robot: r1, x: 3.8, y: 3.9, yaw_deg: 177}
      right: {robot: r0, x: 3.8, y: 4.9, yaw_deg: 183}
