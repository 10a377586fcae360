"""Export stage: a finished run's results in the formats this field's tools open.

``colony export --config F [--format colmap tum geojson]`` reads the optimised poses
(``map/poses.json``), the sparse maps (``pairs/<station>/sparse.npz``, ``sparse.ply``),
the captured images and their cameras (``renders/<run>/<station>/``), the plan
(``plan/plan.json``, ``stations.json``) and the floor plan, and writes
``results/<run>/export/``:

- ``colmap/``: a COLMAP model, ``sparse/0/{cameras,images,points3D,rigs,frames}.bin``
  written with pycolmap, and the images it names under ``images/`` (``s03/left.png``
  ...), the layout COLMAP's mapper leaves, which COLMAP's GUI and ``model_converter``,
  OpenMVS's ``InterfaceCOLMAP`` and nerfstudio's colmap data parser read. One PINHOLE
  camera per robot; one image per view of a station in the map, at its optimised pose;
  per station, the sparse stage's triangulated points in the world, each with its two
  observations. COLMAP puts a pixel's centre at +0.5 where colony (OpenCV) puts it at 0
  (`pipeline.conventions.COLMAP_PIXEL_SHIFT`).
- ``tum/``: per robot, ``<robot>_optimised.txt`` (the views' optimised poses) and
  ``<robot>_odometry.txt`` (the poses the robot believed, from dead reckoning), in TUM
  format (``timestamp tx ty tz qx qy qz qw``; the camera's pose in the world, the
  timestamp its capture's mission time in seconds, or for hand-placed stations the
  station's place in the robot's tour), as evo and the TUM tools read.
- ``floorplan.geojson``: the floor plan as a GeoJSON FeatureCollection (walls and doors
  LineStrings, rooms Polygons) in the world's x-y metres, not longitude and latitude.
- ``export.json``: per format its status (``ok`` or ``failed`` with the reason: a
  format whose input failed writes nothing) and what it holds.

Nothing here reads ground truth.
"""

from pipeline.export.stage import FORMATS, colmap_model, floorplan_geojson, run, tum_lines

__all__ = ["FORMATS", "colmap_model", "floorplan_geojson", "run", "tum_lines"]
