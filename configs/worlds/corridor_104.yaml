# Evaluation mission (issue 16): a robot lost during the mission (its tasks re-bid),
# mounts off true, an uneven floor.
run: corridor_104
world:
  seed: 104
  num_rooms: 3
  room_width: [4.5, 6.0]
  room_depth: [4.5, 6.0]
  posters_per_room: [4, 8]
  floor_tilt_std_deg: 0.2
camera:
  width: 640
  height: 480
  hfov_deg: 60
  mount_error: {height_std_m: 0.003, pitch_std_deg: 0.3, roll_std_deg: 0.3}
render:
  spp: 64
  seed: 4
plan:
  mode: auction
  seed: 4
  baseline: 1.0
  coverage: 0.9
  robots: [{id: r0}, {id: r1}, {id: r2}, {id: r3}, {id: r4}]
failures:
  robots:
    - {robot: r4, time: 30.0}
