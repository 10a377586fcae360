"""Render stage: one station's left and right images and GT z-depth with Mitsuba.

Writes ``renders/<run>/<station>/left.png``, ``right.png``, ``cameras.json`` (the
intrinsics, the robots' prior poses and the bounds: what the estimators read), and the
ground truth apart: ``cameras_gt.json`` (the GT poses the cameras sit at),
``left_depth_gt.npy`` and ``right_depth_gt.npy`` (docs/DESIGN.md). Render is the
simulator: it reads the GT poses of ``stations_gt.json``.
"""

from pipeline.render.stage import (
    SIDES,
    cameras_record,
    load_station,
    run,
)

__all__ = [
    "SIDES",
    "cameras_record",
    "load_station",
    "run",
]
