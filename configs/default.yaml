# The default mission: four rooms along a corridor, four robots that auction the stereo
# stations covering 90 % of the wall length, 640x480 renders.
run: default
world:
  seed: 2026
  num_rooms: 4
  room_width: [4.5, 6.0]
  room_depth: [4.5, 6.0]
  posters_per_room: [4, 8]
camera:
  width: 640
  height: 480
  hfov_deg: 60
render:
  # 16 samples per pixel denoised by OIDN: a quarter of the path tracing of 64 plain
  # samples, and nearer the converged image (docs/config.md, render.denoiser)
  spp: 16
  denoiser: oidn
  # one indirect bounce fewer than the schema's 4: a fifth less time rendering, every score
  # within a few thousandths (docs/config.md, render.max_depth)
  max_depth: 3
plan:
  mode: auction
  seed: 0
  baseline: 1.0
  coverage: 0.9
  robots:
    - {id: r0, x: 0.5, y: 0.6}
    - {id: r1, x: 0.5, y: 1.4}
    - {id: r2, x: 10.0, y: 0.6}
    - {id: r3, x: 10.0, y: 1.4}
# no left-right check (a second match, right to left) in the dense stage nor in the
# calibration's refinement: SGBM's uniqueness and speckle filters, the edge and the hole-rim
# checks drop nearly all it drops, for 37-42 % of the matching time (docs/config.md,
# dense.lr_max_diff)
calibrate:
  refine_stereo: {lr_max_diff: null}
dense:
  lr_max_diff: null
targets:
  # issue 17's: the mission through the report in 6 minutes on 2 cores (docs/results.md,
  # Runtime of the default mission)
  runtime_min: 6.0
