# The colony survives its casualties (paper: task execution does not depend on any single
# robot). Two rooms off a corridor, four robots, none lost; the failure study
# (configs/studies/failures.yaml, `make sweep`) loses 0 to 3 of them 20 s in, in three
# buildings. The robot r3 also has a failing camera: noise, a little blur, dead pixels
# and an exposure that drifts up during the mission.
run: failures
world:
  seed: 2026
  num_rooms: 2
  room_width: [4.5, 6.0]
  room_depth: [4.5, 6.0]
  posters_per_room: [4, 8]
camera:
  width: 320
  height: 240
  hfov_deg: 60
render:
  spp: 32
plan:
  mode: auction
  seed: 0
  baseline: 1.0
  coverage: 0.9
  robots:
    - {id: r0, x: 0.5, y: 0.6}
    - {id: r1, x: 0.5, y: 1.4}
    - {id: r2, x: 4.0, y: 0.6}
    - {id: r3, x: 4.0, y: 1.4}
failures:
  cameras:
    - {robot: r3, noise_std: 4.0, blur_sigma_px: 0.7, dead_pixels: 0.001, exposure_drift: 0.3}
