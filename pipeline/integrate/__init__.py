"""Integrate stage (paper §7): one map from the pair maps, through a GTSAM pose graph.

``colony integrate --config F`` reads the plan (stations, tours, paths, starts),
every station's ``calib.json`` and dense cloud, and writes ``results/<run>/map/``:

- ``posegraph.g2o``: the graph's between factors and the optimised poses (g2o ids
  in ``poses.json``);
- ``poses.json``: ``{"schema": 1, "views": {"<station>/left": 4x4 T_world_cam, ...}}``,
  optimised, views of failed stations absent (docs/DESIGN.md), plus the robots' starts
  and the g2o ids;
- ``global.ply``: every pair cloud moved into the world by its optimised left pose,
  merged and voxel-downsampled with normals and colours, and per point ``station``:
  the index in ``stations_in_map`` of the station whose cloud saw it (the floor plan's
  sight lines start at its left camera);
- ``integrate.json``: status, reason, factors, ICP edges, graph error before and
  after, the factors the robust optimiser rejected, the robots' estimated mounts,
  the stations in the map, timings.

Variables are the camera poses of both viewpoints of every calibrated station,
and (auction missions) each robot's start. Factors:

- a tight prior on each robot's start, where its dead reckoning begins;
- odometry between a robot's consecutive viewpoints (skipping failed stations'),
  the relative motion its dead reckoning believes, with the plan's noise model
  (``plan.odometry``) grown with the distance and the angle its odometer counted
  over every leg between them (``plan.json``'s ``odometry`` log), seen through the
  robot's own camera mount where mounts may tilt (its pitch and roll from its views'
  floors, `pipeline.integrate.mounts.robot_tilts`: a tilted mount biases every one of
  the robot's odometry factors alike);
  missions with hand-placed stations have no odometry chain, and each viewpoint
  gets an absolute prior with ``plan.prior_xy_std`` and ``plan.prior_yaw_std_deg``
  instead, which is how their priors were drawn;
- a pair factor from each calibrated station's ``T_left_right``; where the mounts'
  heights may be off, scaled to the robots' heights the pairs' floors and the odometry
  give (`pipeline.integrate.mounts`); where its scale is the prior's (the floor did
  not line up), loosened along the baseline by the prior's bound; such a pair's cloud
  and SIFT map locate no other station, and its cloud joins the map at the baseline the
  optimised graph gives it (``pair_scales_from_graph``);
- where the cameras may tilt off their mounts, an attitude factor on each camera: the
  world's up as its pair's fitted floor shows it; and on a robot's drive a height factor
  on each camera, its robot's estimated height with the height std (odometry loosened
  for tilt would otherwise let the heights random-walk: up to 6.6 cm on hall_107);
- map-to-map factors from ICP between stations whose clouds overlap under the
  poses optimised without them.

``colony integrate --g2o IN.g2o --out OUT.g2o`` optimises any 2-D or 3-D g2o pose
graph with the same robust machinery.
"""

from pipeline.integrate.factors import (
    build_graph,
    mount,
    odometry_covariance,
    pair_covariance,
    planar_covariance,
)
from pipeline.integrate.maps import fuse, map_to_map_factors, without_floor
from pipeline.integrate.stage import PLANNING_ONLY, run, run_standalone

__all__ = [
    "PLANNING_ONLY",
    "build_graph",
    "fuse",
    "map_to_map_factors",
    "mount",
    "odometry_covariance",
    "pair_covariance",
    "planar_covariance",
    "run",
    "run_standalone",
    "without_floor",
]
