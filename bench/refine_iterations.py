"""The calibration's dense refinement iteration by iteration, against GT (a diagnostic).

Run as ``python -m bench.refine_iterations RUN STATION ... [--iterations N]`` in the
folder that holds ``results/RUN`` and ``renders/RUN``; prints one JSON object. Each
station is calibrated again in a scratch folder with the run's configuration, and the
pose the refinement starts from (the features' estimate) is refined again with 1 to N
iterations (`pipeline.calibrate.refine.refine_dense`; the calibration itself stops at
``calibrate.dense_refine_iterations`` or when the pose stops moving). Each pose's
rotation and direction errors against the GT relative pose, and the pixels the last
iteration used. The run itself is not touched.

This is how docs/results.md's figures on the refinement, iteration by iteration, were
measured (the hard mission, the explored default building, corridor_106, the default and
tune missions).
"""

import argparse
import inspect
import json
import tempfile
from pathlib import Path

import numpy as np

import pipeline.calibrate.core as core
from pipeline import config as config_mod
from pipeline import conventions as cv
from pipeline.calibrate import pose, refine
from pipeline.calibrate.stage import run as calibrate_run
from pipeline.evaluate.calibrate import pose_errors
from pipeline.io import read_cameras


def _errors(T: np.ndarray, T_gt: np.ndarray) -> dict:
    e = pose_errors(T, T_gt)
    return {k: round(e[k], 4) for k in ("rotation_error_deg", "direction_error_deg")}


def iterations(run: str, stations: list[str], most: int) -> dict:
    """Per station: the features' pose errors and the refined pose's after 1..``most`` rounds."""
    cfg = config_mod.load(f"results/{run}/config/effective.yaml")
    captured = {}
    refine_dense = refine.refine_dense

    def capture(*args):  # the calibration's own call, recorded
        captured["args"] = args
        return refine_dense(*args)

    out = {}
    core.refine.refine_dense = capture  # core calls it through the module
    try:
        for sid in stations:
            captured.clear()
            with tempfile.TemporaryDirectory() as scratch:
                calibrate_run(cfg.with_folders(pairs=Path(scratch)), sid)
            if "args" not in captured:
                out[sid] = {"refined": None, "reason": "the calibration did not refine"}
                continue
            call = inspect.signature(refine_dense).bind(*captured["args"])
            params, baseline, mount = (call.arguments[k] for k in ("params", "baseline", "mount"))
            cams = read_cameras(cfg.renders_dir / sid, truth=True)
            T_gt = cv.relative_pose(
                *(np.array(cams[side]["T_world_cam"]) for side in ("left", "right"))
            )
            rows = []
            for n in range(1, most + 1):
                call.arguments["iterations"] = n
                p, rec = refine_dense(*call.args, **call.kwargs)
                rows.append(
                    {
                        "iterations": n,
                        "ran": rec["iterations"],
                        "pixels": rec["pixels"],
                        **_errors(pose.rig_pose(p, baseline, mount), T_gt),
                    }
                )
            out[sid] = {
                "features": _errors(pose.rig_pose(params, baseline, mount), T_gt),
                "inliers": len(call.arguments["m_left"]),
                "refined": rows,
            }
    finally:
        core.refine.refine_dense = refine_dense
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="the finished run, results/RUN")
    parser.add_argument("stations", nargs="+")
    parser.add_argument("--iterations", type=int, default=6, help="most rounds tried")
    args = parser.parse_args()
    print(json.dumps(iterations(args.run, args.stations, args.iterations), indent=1))


if __name__ == "__main__":
    main()
