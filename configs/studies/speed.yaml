# The faster default mission (issue 17): what configs/default.yaml gave up for speed, each
# put back alone, and the faster SGBM mode on top. docs/config.md, render.max_depth and
# dense.lr_max_diff, has the figures:
#   make study STUDY=speed
# The renders are shared by the variants that render alike, the calibrations by those
# that calibrate alike.
study: speed
missions: [configs/default.yaml]
variants:
  - {name: shipped}
  - {name: max_depth_4, render.max_depth: 4}
  - {name: lr_check, dense.lr_max_diff: 1.0, calibrate.refine_stereo.lr_max_diff: 1.0}
  - name: before
    render.max_depth: 4
    dense.lr_max_diff: 1.0
    calibrate.refine_stereo.lr_max_diff: 1.0
  - {name: sgbm3way, dense.mode: sgbm_3way}
