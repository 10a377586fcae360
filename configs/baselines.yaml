# The paper's Figure 3 as a measurement: depth error against depth for baselines of
# 0.1, 0.2, 0.5, 1 and 2 m. Two robots stand side by side at the west end of a 3 m wide
# corridor and look along it (about 16 m to the far wall), once per baseline, in the same
# building; everything else is the default mission's.
run: baselines
world:
  seed: 2026
  num_rooms: 6
  room_width: [4.5, 6.0]
  room_depth: [4.5, 6.0]
  corridor_width: 3.0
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
    - id: b010
      left: {robot: r0, x: 0.6, y: 1.55, yaw_deg: 0}
      right: {robot: r1, x: 0.6, y: 1.45, yaw_deg: 0}
    - id: b020
      left: {robot: r0, x: 0.6, y: 1.6, yaw_deg: 0}
      right: {robot: r1, x: 0.6, y: 1.4, yaw_deg: 0}
    - id: b050
      left: {robot: r0, x: 0.6, y: 1.75, yaw_deg: 0}
      right: {robot: r1, x: 0.6, y: 1.25, yaw_deg: 0}
    - id: b100
      left: {robot: r0, x: 0.6, y: 2.0, yaw_deg: 0}
      right: {robot: r1, x: 0.6, y: 1.0, yaw_deg: 0}
    - id: b200
      left: {robot: r0, x: 0.6, y: 2.5, yaw_deg: 0}
      right: {robot: r1, x: 0.6, y: 0.5, yaw_deg: 0}
