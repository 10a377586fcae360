# The paper's §7 study: "there are many choices of parameters for rectification and
# stereo – for example, size of matching window or interpolation mode – and extensive
# experiments are needed to determine the optimal choices in a typical environment".
# Each setting changes one choice from the defaults ("defaults" changes none), over the
# evaluation missions of configs/worlds/. `make study STUDY=stereo` writes
# reports/stereo/index.html: every score against each choice, its spread over the
# buildings, the best setting per score.
#
# Tune on the tuning missions, then check on these: the same settings over them are
#   make study STUDY=stereo STUDY_ARGS='--config study=stereo_tune \
#     missions=[configs/default.yaml,configs/tune.yaml,configs/tune_rough.yaml]'
#
# The renders and calibrations are shared by every setting of a building but
# plan.baseline's (the calibration's dense refinement has its own matcher,
# calibrate.refine_stereo), so a dense setting costs its dense stage and what follows.
study: stereo
missions: [configs/worlds]
variants:
  - {name: defaults}
  - {name: window3, dense.block_size: 3}
  - {name: window5, dense.block_size: 5}
  - {name: window9, dense.block_size: 9}
  - {name: nearest, dense.interpolation: nearest}
  - {name: cubic, dense.interpolation: cubic}
  - {name: lanczos4, dense.interpolation: lanczos4}
  - {name: soft, dense.p1: 196, dense.p2: 784}  # half the automatic penalties at window 7
  - {name: stiff, dense.p1: 784, dense.p2: 3136}  # twice them
  - {name: sgbm5dir, dense.mode: sgbm}
  - {name: sgbm3way, dense.mode: sgbm_3way}
  - {name: alpha0, dense.rectify_alpha: 0.0}
  - {name: alpha1, dense.rectify_alpha: 1.0}
  - {name: baseline075, plan.baseline: 0.75}
  - {name: baseline150, plan.baseline: 1.5}
