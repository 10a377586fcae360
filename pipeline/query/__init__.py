"""Query stage: a region of the floor plan reconstructed at full detail.

The paper's §7: "an operator-designated region ... from an approximate floor plan is
used to guide retrieval and reconstruction".
``colony query --config F --region X0,Y0,X1,Y1`` (a floor-plan rectangle, or three or
more ``X,Y`` corners of a polygon) finds the stations whose depth maps see the region
(any of their points stands over it, at any height), fuses every
one of their dense clouds there, at the optimised poses and the map's pair scales,
at ``--voxel`` (5 mm; the global map's is ``integrate.fuse_voxel_m``), and writes
``results/<run>/query/<name>/``: ``cloud.ply`` and ``query.json`` (the region, the
stations and their points). The command then scores the cloud and the global map's
points in the same region against GT (`pipeline.evaluate.query`): ``metrics.json`` and
``report.md``.

The reconstruction reads no ground truth; only the scoring does.
"""

from pipeline.query.stage import run

__all__ = ["run"]
