# The tiny building explored in two rounds on the operator's outline (plan.knowledge:
# outline, plan.explore): the test suite's end-to-end run of the exploration (160x120
# images, 4 spp). Round 0's stations see half the outline's walls; round 1 plans
# stations for those its map has not seen.
run: tiny_explore
world:
  seed: 7
  num_rooms: 2
  room_width: [3.5, 4.0]
  room_depth: [3.5, 4.0]
  furniture_per_room: [2, 3]
  posters_per_room: [2, 3]
  texture_size: 256
  lights_per_room: 1
camera:
  width: 160
  height: 120
render:
  spp: 4
  max_depth: 4
plan:
  mode: auction
  knowledge: outline
  coverage: 0.5
  explore: {rounds: 2}
  robots:
    - {id: r0, x: 0.5, y: 1.0}
    - {id: r1, x: 3.0, y: 1.0}
calibrate:
  # At 160x120 and 4 spp the dense refinement seldom finds its 300 matched, textured
  # windows, and failing those pairs would leave the tiny missions without dense maps to
  # test: their poses are the features' alone.
  require_refined_pose: false
# What this small mission (160x120 images, 4 spp) is judged by in its report's scorecard,
# in place of the default mission's targets; the end-to-end tests hold it to them.
targets:
  calibrate_calibrated_share: 0.65
  calibrate_rotation_deg: 0.5
  calibrate_direction_deg: 1.0
  calibrate_scale_pct: 2.0
  dense_completeness: 0.6
  dense_rms_over_theory_max: 15.0
  dense_rms_over_theory_median: 5.0
  integrate_ate_ratio: 0.9
  integrate_map_f1: 0.6
  runtime_min: 5.0
  floorplan_wall_f1: 0.5
  # The tiny world's floor plan finds none of its rooms (0 of 3, 2026-12-16): not judged
  # here; the evaluation missions judge rooms (issue 16).
  floorplan_rooms_found: null
  floorplan_room_iou: null
  # The tiny world's map finds few of its pieces of furniture (configs/tiny.yaml: 1 of 6,
  # 2026-12-24): not judged here; the default mission judges them (issue 18).
  measure_found_share: null
  measure_size_error_m: null
  # Views of a 160x120, 4-spp map are far from the 640x480 targets: not judged here; the
  # end-to-end tests hold them to floors of their own, the default mission to the targets.
  view_covered_share: null
  view_psnr_db: null
  view_ssim: null
  view_depth_error_m: null
