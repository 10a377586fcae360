# Evaluation mission (issue 16): three rooms with crates and debris on their floors,
# mounts off true (3 mm, 0.3 deg), an uneven floor (0.3 deg), robots at the entrance.
run: corridor_102
world:
  seed: 102
  num_rooms: 3
  room_width: [4.5, 6.0]
  room_depth: [4.5, 6.0]
  posters_per_room: [4, 8]
  clutter_per_room: [1, 3]
  floor_tilt_std_deg: 0.3
camera:
  width: 640
  height: 480
  hfov_deg: 60
  mount_error: {height_std_m: 0.003, pitch_std_deg: 0.3, roll_std_deg: 0.3}
render:
  spp: 64
  seed: 2
plan:
  mode: auction
  seed: 2
  baseline: 1.0
  coverage: 0.9
  robots: [{id: r0}, {id: r1}, {id: r2}, {id: r3}]
