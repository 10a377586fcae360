"""View stage (paper §7: "realistically rendered views from arbitrary positions").

``colony view --config F --choose`` writes the viewpoints,
``results/<run>/viewpoints/viewpoints.json``: ``view.viewpoints`` lists them (``x``,
``y``, ``z``, ``yaw_deg``, ``pitch_deg``, an optional ``id``), or ``auto`` draws
``view.count`` of them, seeded, in the spaces of the building map the market plans on
(``world.json``) that hold a station, away from their walls, at a robot's and a
person's eye height in turn. ``colony view --config F`` then renders the map there,
never from where a robot stood: the stations' dense points at the optimised poses,
splatted into the new camera, and coloured from the captured view that looked from
nearest the new direction (`pipeline.view.splat`). It writes ``results/<run>/views/``:
``views.json`` (the share of pixels drawn per viewpoint) and per viewpoint
``<id>/render.png`` and ``<id>/depth.npy`` (z-depth, 0 = nothing).

The simulator renders the GT scene at the same viewpoints (``colony render
--viewpoints``) and ``colony evaluate --stage view`` compares them. Nothing here reads
ground truth.
"""

from pipeline.view.splat import resample, splat
from pipeline.view.stage import auto_viewpoints, choose, run

__all__ = ["auto_viewpoints", "choose", "resample", "run", "splat"]
