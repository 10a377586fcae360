"""Seconds per pair of each calibration method and of dense stereo, at the default resolution.

Run as ``python -m bench.pairs_bench``; prints one JSON object. Builds the
default world and plan in a scratch directory, renders its first stations at
the default resolution with few samples (the timing does not depend on the
noise), and times each calibration method on each pair: ours with and without
gating (its phases apart), OpenCV SIFT + RANSAC, and pycolmap's two-view
geometry; then the dense stage (ours: SGBM with the checks, and the floor test)
beside OpenCV SGBM with default parameters on the same rectified pair and range.
"""

import argparse
import dataclasses
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

from pipeline import calibrate, dense, plan, render, sparse, world
from pipeline import config as config_mod
from pipeline.calibrate import load_pair
from pipeline.calibrate.compare import run_method
from pipeline.dense.compare import opencv_default
from pipeline.io import read_json


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--config", default=str(config_mod.REPO_ROOT / "configs" / "default.yaml"))
    parser.add_argument("--pairs", type=int, default=3)
    parser.add_argument("--spp", type=int, default=16)
    args = parser.parse_args()
    base = config_mod.load(args.config)
    cfg = dataclasses.replace(base, render=dataclasses.replace(base.render, spp=args.spp))
    rows, dense_rows = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        world.run(cfg)
        plan.run(cfg)
        ids = [s["id"] for s in read_json(Path(tmp) / cfg.plan_dir / "stations.json")["stations"]]
        for sid in ids[: args.pairs]:
            render.run(cfg, sid)
            pair = load_pair(cfg, sid)
            # ours with gating is the calibrate stage itself (its phases, without figures)
            calibrate.run(cfg, sid)
            phases = read_json(cfg.pairs_dir / sid / "calib.json")["seconds"]
            row = rows.setdefault("gated", {"seconds": [], "phases": {}})
            row["seconds"].append(sum(v for k, v in phases.items() if k != "total"))
            for key, value in phases.items():
                if key != "total":
                    row["phases"].setdefault(key, []).append(value)
            for name in ("ungated", "opencv_sift", "pycolmap_sift"):
                t0 = time.perf_counter()
                res = run_method(name, cfg, pair)
                row = rows.setdefault(name, {"seconds": [], "phases": {}})
                row["seconds"].append(time.perf_counter() - t0)
                for key, value in res.extra.items():
                    if key.startswith("seconds_"):
                        row["phases"].setdefault(key[8:], []).append(value)
            sparse.run(cfg, sid)
            t0 = time.perf_counter()
            dense.run(cfg, sid)
            stage_s = time.perf_counter() - t0
            info = read_json(cfg.pairs_dir / sid / "dense.json")
            if info["status"] != "ok":
                continue
            _, cv_s = opencv_default(cfg, sid, info)
            rng = info["disparity_range_px"]
            d = dense_rows.setdefault("colony", {"seconds": [], "matching": [], "range": []})
            d["seconds"].append(stage_s)
            d["matching"].append(info["seconds_matching"])
            d["range"].append(rng["num"])
            dense_rows.setdefault("opencv_default", {"seconds": []})["seconds"].append(cv_s)
    out = {
        "width": cfg.camera.width,
        "height": cfg.camera.height,
        "pairs": min(args.pairs, len(ids)),
        "num_features": cfg.calibrate.num_features,
        "methods": {
            name: {
                "seconds_per_pair_median": statistics.median(r["seconds"]),
                "phases_median": {k: statistics.median(v) for k, v in r["phases"].items()},
            }
            for name, r in rows.items()
        },
        "dense": {
            name: {k: statistics.median(v) for k, v in r.items()} for name, r in dense_rows.items()
        },
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
