# The tuning mission: the default mission's design in another building (world seed 7101),
# with another render-noise draw and another market seed. Dense and calibration
# settings are chosen here and then checked on the default mission, which they were
# not chosen on (issue 16 replaces this with sets of tuning and evaluation worlds).
run: tune
world:
  seed: 7101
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
  seed: 1
plan:
  mode: auction
  seed: 3
  baseline: 1.0
  coverage: 0.9
  robots:
    - {id: r0, x: 0.5, y: 0.6}
    - {id: r1, x: 0.5, y: 1.4}
    - {id: r2, x: 9.5, y: 0.6}
    - {id: r3, x: 9.5, y: 1.4}
