# Evaluation mission (issue 16): the default design (exact mounts, flat floor) in a
# building it was not tuned on: what the errors above cost, by comparison.
run: corridor_106
world:
  seed: 106
  num_rooms: 3
  room_width: [4.5, 6.0]
  room_depth: [4.5, 6.0]
  posters_per_room: [4, 8]
camera:
  width: 640
  height: 480
  hfov_deg: 60
render:
  spp: 64
  seed: 6
plan:
  mode: auction
  seed: 6
  baseline: 1.0
  coverage: 0.9
  robots: [{id: r0}, {id: r1}, {id: r2}, {id: r3}]
