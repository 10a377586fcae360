"""A finished run's pose graph weighed at the ground truth: which factors disagree with it.

Run as ``python -m bench.graph_at_truth RUN [--set KEY=VALUE ...] [--top N]`` in the
folder that holds ``results/RUN`` and ``renders/RUN``; prints one JSON object. The graph
is built and solved as the integrate stage does (`pipeline.integrate.stage.solve`, with
``integrate:`` overridden by the ``--set`` values, YAML), then every factor's whitened
error is taken at the solution and at the GT camera poses (`whitened_errors`; a robot's
start, which has no GT, at the solution). Per kind of factor: how many, their χ² at
both, and the degrees of freedom they have; the ``--top`` factors farthest from the
truth; the odometry factors' RMS whitened error per component in the robot's base frame
(roll, pitch, yaw, x, y, z; 1 where the noise model fits); and the ATE ratio as
``metrics/integrate.json`` gives it. A kind whose χ² at the truth is far above its
degrees of freedom is biased or over-confident; far below, too loose. The run itself is
not touched.

This is how docs/config.md's and docs/results.md's figures on the mount tilts and the
pair factors were measured.
"""

import argparse
import dataclasses
import json
import os

import gtsam
import numpy as np
import yaml

from pipeline import config as config_mod
from pipeline.evaluate.integrate import ate
from pipeline.integrate.factors import build_graph, mount
from pipeline.integrate.graph import whitened_errors
from pipeline.integrate.stage import solve
from pipeline.io import read_stations

#: the dimension of each factor kind's error
DOF = {"prior": 6, "odometry": 6, "pair": 6, "visual": 6, "icp": 6, "attitude": 2, "height": 1}


def weigh(run: str, overrides: dict, top: int) -> dict:
    """The graph of ``results/<run>`` weighed at its solution and at the truth."""
    cfg = config_mod.load(f"results/{run}/config/integrate.yaml")
    if overrides:
        cfg = dataclasses.replace(cfg, integrate=dataclasses.replace(cfg.integrate, **overrides))
    stations = {s["id"]: s for s in read_stations(cfg.plan_dir, truth=True)["stations"]}
    graph, keys, calibs, _ = build_graph(cfg)
    poses, _ = solve(cfg, graph, keys, calibs)
    names = {k: n for n, k in keys.items()}
    truth = dict(poses)
    for name, k in keys.items():
        sid, side = name.split("/")
        if sid in stations:
            truth[k] = np.asarray(stations[sid][side]["T_world_cam"], float)
    at_truth, at_solution = whitened_errors(graph, truth), whitened_errors(graph, poses)
    kinds = {}
    for kind in sorted({f.kind for f in graph.factors}):
        idx = [i for i, f in enumerate(graph.factors) if f.kind == kind]
        kinds[kind] = {
            "factors": len(idx),
            "dof": len(idx) * DOF.get(kind, 6),
            "chi2_truth": float(np.sum(at_truth[idx] ** 2)),
            "chi2_solution": float(np.sum(at_solution[idx] ** 2)),
        }
    order = np.argsort(-at_truth)[:top]
    worst = [
        {
            "kind": graph.factors[i].kind,
            "from": names.get(graph.factors[i].i),
            "to": names.get(graph.factors[i].j),
            "sigma_truth": float(at_truth[i]),
            "sigma_solution": float(at_solution[i]),
        }
        for i in order
    ]
    views = sorted(n for n in keys if n.split("/")[0] in stations)
    pos = lambda Ts: np.array([T[:3, 3] for T in Ts]).reshape(-1, 3)  # noqa: E731
    gt = pos([truth[keys[n]] for n in views])
    odo = pos(
        [np.asarray(stations[n.split("/")[0]][n.split("/")[1]]["T_world_cam_prior"]) for n in views]
    )
    e = ate(pos([poses[keys[n]] for n in views]), gt)["aligned_rmse_m"]
    o = ate(odo, gt)["aligned_rmse_m"]
    return {
        "run": run,
        "overrides": overrides,
        "kinds": kinds,
        "worst": worst,
        "odometry_rms_sigma_base_frame": _odometry_components(graph, truth, mount(cfg)),
        "ate_optimised_m": e,
        "ate_ratio": e / o if o else None,
    }


def _odometry_components(graph, truth, T_base_cam) -> dict | None:
    """RMS whitened error of the odometry factors at the truth, per base-frame component."""
    Ad = gtsam.Pose3(T_base_cam).AdjointMap()  # camera-frame twist to the base frame
    z = []
    for f in graph.factors:
        if f.kind != "odometry":
            continue
        between = gtsam.Pose3(truth[f.i]).between(gtsam.Pose3(truth[f.j]))
        err = Ad @ gtsam.Pose3.Logmap(gtsam.Pose3(f.T).between(between))
        z.append(err / np.sqrt(np.diag(Ad @ f.cov @ Ad.T)))
    if not z:
        return None
    rms = np.sqrt(np.mean(np.square(z), axis=0))
    return dict(zip(("roll", "pitch", "yaw", "x", "y", "z"), map(float, rms), strict=True))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--top", type=int, default=10)
    args = ap.parse_args(argv)
    overrides = {}
    for item in args.set:
        key, _, value = item.partition("=")
        overrides[key] = yaml.safe_load(value)
    os.environ.setdefault("OMP_NUM_THREADS", "2")
    print(json.dumps(weigh(args.run, overrides, args.top), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
