"""Plan stage: where the robots observe from.

``plan.mode: manual`` takes the stations listed in the config. Each viewpoint gets
its ground-truth camera pose and the robot's belief of it (GT plus seeded noise);
each station gets the prior bounds ``dtheta_max`` and ``dT_max`` (paper §4.1.2).
Writes ``results/<run>/plan/stations.json`` (what the robots know: prior poses and
bounds), ``stations_gt.json`` (where they really stand) and ``plan.json``.
"""

from pipeline.plan.stage import (
    manual_stations,
    prior_bounds,
    run,
)

__all__ = [
    "manual_stations",
    "prior_bounds",
    "run",
]
