"""Measure stage (paper §4: "measure distances to or sizes of objects of interest").

``colony measure --config F`` finds the objects standing in the map (furniture: points
above the floor, apart from the floor plan's walls; `pipeline.measure.objects`) and
writes ``results/<run>/measure/objects.json``: per object its centre, width, depth and
height along the building's axes, its footprint and its points.

By hand, it measures and prints JSON:

- ``--view s03/left --pixels U1,V1 U2,V2``: the distance between two pixels' points in
  that view's dense depth map (the left camera's), with its std from the stereo
  matching (`pipeline.vision.measuring`; ``measure.disparity_sigma_px``), and the points
  in the world where the view is in the map;
- ``--points X1,Y1,Z1 X2,Y2,Z2``: the distance between the map's points nearest two
  world points (within 0.1 m), with its std from the map's own noise there.

Nothing here reads ground truth; ``colony evaluate --stage measure`` scores it.
"""

from pipeline.measure.objects import find_objects
from pipeline.measure.stage import measure_pixels, measure_points, run

__all__ = ["find_objects", "measure_pixels", "measure_points", "run"]
