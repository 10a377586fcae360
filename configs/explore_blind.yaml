# The default mission explored blind (plan.knowledge: none): the robots know the building
# only within 1 m of their starts. Each round's stations stand on the floor the team knows
# and look across its frontier, where that floor meets what no map has shown yet
# (pipeline/plan/frontier.py); after each round the map is integrated, its traversability
# grid adds the floor it saw, and the new frontier becomes the next round's stations
# (plan.explore), until a round adds less than 2 % of the free floor known or the sixth
# round is done. All else as configs/default.yaml.
run: explore_blind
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
  knowledge: none
  explore: {rounds: 6}
# no left-right check (a second match, right to left) in the dense stage nor in the
# calibration's refinement: SGBM's uniqueness and speckle filters, the edge and the hole-rim
# checks drop nearly all it drops, for 37-42 % of the matching time (docs/config.md,
# dense.lr_max_diff)
calibrate:
  refine_stereo: {lr_max_diff: null, max_num_disparities: 1024}
dense:
  lr_max_diff: null
  # A frontier station looks across open space with nearly parallel views: its far points
  # (about -70 px past the views' meeting point 8 m out) and the floor 0.7 m ahead at the
  # bottom of its images (about 720 px) span more than the 800 px the default searches
  max_num_disparities: 1024
  # No plane sweep: a frontier station looks through doorways, and the sweep gives the
  # pixels only the left camera sees past a jamb (the jamb outside the left view or past
  # the disparity range) a wrong plane, a fronto-parallel sheet across the opening
  # (docs/results.md, *Exploring blind*)
  plane_sweep: false
floorplan:
  # Mismatched stereo at a doorway's jambs leaves a few points hanging in the opening,
  # 10 to 20 to a 5 cm cell, which at the default 2 shut the doors to the robots
  # (docs/results.md, *Exploring blind*)
  obstacle_min_points: 20
