# The left-right check alone, on and off, in the dense stage and the calibration's
# refinement (configs/default.yaml turns it off for speed; docs/config.md,
# dense.lr_max_diff). Run on configs/tune.yaml:
#   make study STUDY=lr_check STUDY_ARGS='--config missions=[configs/tune.yaml]'
# As shipped, over the three tuning missions; the renders are shared.
study: lr_check
missions: [configs/default.yaml, configs/tune.yaml, configs/tune_rough.yaml]
variants:
  - {name: check, dense.lr_max_diff: 1.0, calibrate.refine_stereo.lr_max_diff: 1.0}
  - {name: no_check, dense.lr_max_diff: null, calibrate.refine_stereo.lr_max_diff: null}
