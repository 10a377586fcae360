# OpenCV's SGBM mode alone: the default 8-direction `hh` against the parallel 3-way
# variant, which the stereo study found 4 to 5 times faster at matching for more depth
# error (docs/results.md, "The paper's stereo study"). Measured on configs/tune.yaml:
#   make study STUDY=sgbm_mode STUDY_ARGS='--config missions=[configs/tune.yaml]'
# As shipped, over the three tuning missions; the renders and calibrations are shared.
study: sgbm_mode
missions: [configs/default.yaml, configs/tune.yaml, configs/tune_rough.yaml]
variants:
  - {name: hh}
  - {name: sgbm3way, dense.mode: sgbm_3way}
