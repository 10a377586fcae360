"""Algorithms the stages share, below all of them.

Every stage may import these modules; they import only ``pipeline.conventions``,
``pipeline.config`` and one another, never a stage. One module per concern:

- `floor`: the floor plane seen from a camera (its homography between two views,
  the depth and region of its pixels, the windowed agreement of two views on it).
- `zncc`: windowed zero-mean normalised cross-correlation of two images.
- `epipolar`: two-view geometry of matches (Sampson distances, the essential matrix).
- `features`: SIFT keypoints and Lowe's ratio-test matching, the one SIFT code path.
- `matching`: mutual ratio-test matches from a distance matrix, within a gating region
  (the calibration's pose-prior region, the map-to-map factors' predicted positions).
- `rectify`: rectification of a calibrated pair and depth back in the left camera.
- `stereo`: semi-global matching of a rectified pair with its checks, and its search range.
- `colour`: the one colouring of depth (turbo).
- `figures`: what the stages' figures share (images enlarged for drawing on).
- `topview`: furniture footprints and floor-plan records drawn from above.
"""
