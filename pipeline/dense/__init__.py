"""Dense stage (paper §4.3): cooperative stereo of one calibrated pair.

``colony dense --config F --station ID`` reads the station's images,
``calib.json`` and the sparse points, and writes ``results/<run>/pairs/<ID>/``:

- ``depth.npy``: float32 z-depth in the *left, unrectified* camera (m, 0 = invalid);
- ``mask.png``: where ``depth.npy`` is valid: 255 from stereo, 128 from the floor-plane test;
- ``dense.ply``: the valid pixels as coloured points with normals (Open3D), left camera frame;
- ``dense.json``: status, reason, rectification (alpha, focal, baseline, kept share),
  the disparity search range and where it came from, valid share, timings;
- ``dense_preview.png``: colour-coded depth beside the mask (the paper's Figure 7).

The pair is rectified from the *estimated* ``T_left_right``; the disparity
search range comes from the sparse points projected into that rectification,
widened by ``dense.disparity_margin``. Pairs whose calibration or sparse stage
failed, whose epipole lies in or near the image, whose rectification turns a
camera too far, or whose range is wider than ``dense.max_num_disparities``
get ``status: failed`` with the reason.

``colony dense --left L --right R --min-disparity A --num-disparities N --out DIR``
runs the same matcher on any already rectified pair and writes ``DIR/disparity.npy``
(float32 px, NaN = invalid) and ``DIR/matched.png`` (255 where the disparity was matched
and passed the checks, 0 where it was filled). Without ``--config`` it takes the
`STANDALONE` defaults, which fill what the checks rejected.
"""

from pipeline.dense.stage import (
    FLOOR_AGREEMENT_PX,
    FLOOR_MASK_VALUE,
    STANDALONE,
    below_floor,
    dense_cloud,
    depth_preview,
    floor_disparities,
    run,
    run_standalone,
)

__all__ = [
    "FLOOR_AGREEMENT_PX",
    "FLOOR_MASK_VALUE",
    "STANDALONE",
    "below_floor",
    "dense_cloud",
    "depth_preview",
    "floor_disparities",
    "run",
    "run_standalone",
]
