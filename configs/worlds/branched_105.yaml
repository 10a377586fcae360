# Evaluation mission (issue 16): a branched building (a side corridor off the main one,
# rooms off both, some with two doors), low ceilings and small rooms, clutter, a floor
# tilting half a degree.
run: branched_105
world:
  seed: 105
  layout: branched
  num_rooms: 4
  room_width: [3.5, 4.5]
  room_depth: [3.5, 4.5]
  posters_per_room: [3, 6]
  ceiling_height: [2.4, 2.6]
  clutter_per_room: [1, 2]
  floor_tilt_std_deg: 0.5
camera:
  width: 640
  height: 480
  hfov_deg: 60
  mount_error: {height_std_m: 0.003, pitch_std_deg: 0.3, roll_std_deg: 0.3}
render:
  spp: 64
  seed: 5
plan:
  mode: auction
  seed: 5
  baseline: 1.0
  coverage: 0.9
  robots: [{id: r0}, {id: r1}, {id: r2}, {id: r3}]
