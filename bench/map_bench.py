"""Seconds of map integration and floor-plan extraction on a finished run (the default one).

Run as ``python -m bench.map_bench``; prints one JSON object. Copies the run's
plan, calibrations, dense clouds and images into a scratch directory (the run's own
outputs are left alone) and times ``colony integrate`` with its phases (graph
and optimisation, PnP and ICP map-to-map factors, fusion), then ``colony
floorplan``, ``--repeat`` times each.
"""

import argparse
import json
import os
import shutil
import statistics
import tempfile
import time
from pathlib import Path

from pipeline import config as config_mod
from pipeline import floorplan, integrate
from pipeline.io import read_json


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--config", default=str(config_mod.REPO_ROOT / "configs" / "default.yaml"))
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    cfg = config_mod.load(args.config)
    src = Path.cwd()
    if not (src / cfg.pairs_dir).is_dir():
        raise SystemExit(f"{cfg.pairs_dir}: no finished run; run `make run` first")
    rows = {"integrate": [], "visual": [], "icp": [], "optimise": [], "fuse": [], "floorplan": []}
    with tempfile.TemporaryDirectory() as tmp:
        dst = Path(tmp) / cfg.results_dir
        shutil.copytree(src / cfg.plan_dir, dst / "plan")
        for pdir in (src / cfg.pairs_dir).iterdir():
            for folder, names in (
                (dst / "pairs" / pdir.name, ("calib.json", "dense.json", "dense.ply")),
                (
                    Path(tmp) / cfg.renders_dir / pdir.name,
                    ("left.png", "right.png", "cameras.json"),
                ),
            ):
                folder.mkdir(parents=True, exist_ok=True)
                origin = (
                    pdir if folder.parent.name == "pairs" else src / cfg.renders_dir / pdir.name
                )
                for name in names:
                    if (origin / name).is_file():
                        shutil.copy(origin / name, folder / name)
        os.chdir(tmp)
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            integrate.run(cfg)
            rows["integrate"].append(time.perf_counter() - t0)
            info = read_json(cfg.map_dir / "integrate.json")
            rows["icp"].append(info.get("seconds_icp", 0.0))
            rows["visual"].append(info.get("seconds_visual", 0.0))
            rows["optimise"].append(info.get("seconds_optimise", 0.0))
            rows["fuse"].append(info.get("seconds_fuse", 0.0))
            t0 = time.perf_counter()
            floorplan.run(cfg)
            rows["floorplan"].append(time.perf_counter() - t0)
        os.chdir(src)
    out = {
        "run": cfg.run,
        "stations": len(info.get("stations_used", [])),
        "map_points": info.get("num_points"),
        "factors": info.get("factors"),
        "seconds_median": {k: statistics.median(v) for k, v in rows.items() if v},
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
