# Evaluation mission (issue 16): a hall divided by partitions into three areas, desks,
# shelves and cabinets standing free in it, its heights and walls drawn from ranges,
# cameras mounted off true (3 mm, 0.3 deg) on a floor tilting 0.3 deg.
run: hall_107
world:
  seed: 107
  layout: hall
  num_rooms: 3
  room_width: [4.5, 6.0]
  room_depth: [4.5, 6.0]
  posters_per_room: [4, 8]
  ceiling_height: [2.4, 3.2]
  door_height: [2.0, 2.3]
  wall_thickness: [0.1, 0.25]
  floor_tilt_std_deg: 0.3
camera:
  width: 640
  height: 480
  hfov_deg: 60
  mount_error: {height_std_m: 0.003, pitch_std_deg: 0.3, roll_std_deg: 0.3}
render:
  spp: 64
  seed: 7
plan:
  mode: auction
  seed: 7
  baseline: 1.0
  coverage: 0.9
  robots: [{id: r0}, {id: r1}, {id: r2}, {id: r3}]
