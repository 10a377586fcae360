# Tiny mission for the test suite: two rooms, two stations, 160x120 images, 4 spp.
run: tiny
world:
  seed: 7
  num_rooms: 2
  room_width: [3.5, 4.0]
  room_depth: [3.5, 4.0]
  furniture_per_room: [2, 3]
  posters_per_room: [2, 3]
  texture_size: 256
  lights_per_room: 1
camera:
  width: 160
  height: 120
render:
  spp: 4
  max_depth: 4
plan:
  mode: manual
  stations:
    - id: s00
      left: {robot: r0, x: 1.4, y: 2.9, yaw_deg: 85}
      right: {robot: r1, x: 2.4, y: 2.9, yaw_deg: 95}
    - id: s01
      left: {robot: r1, x: 2.6, y: -1.0, yaw_deg: -100}
      right: {robot: r0, x: 1.6, y: -1.0, yaw_deg: -80}
