# The tuning mission for robots and buildings off the ideal (issue 16): tune.yaml's design
# in another building (world seed 7102, crates and debris on the floors, an uneven floor),
# robots mounted off true and starting at the entrance. The settings that only matter
# where mounts or floors are off are chosen here, never on configs/worlds/.
run: tune_rough
world:
  seed: 7102
  num_rooms: 4
  room_width: [4.5, 6.0]
  room_depth: [4.5, 6.0]
  posters_per_room: [4, 8]
  clutter_per_room: [1, 3]
  floor_tilt_std_deg: 0.3
camera:
  width: 640
  height: 480
  hfov_deg: 60
  mount_error: {height_std_m: 0.003, pitch_std_deg: 0.4, roll_std_deg: 0.4}
render:
  spp: 64
  seed: 4
plan:
  mode: auction
  seed: 4
  baseline: 1.0
  coverage: 0.9
  robots: [{id: r0}, {id: r1}, {id: r2}, {id: r3}]
