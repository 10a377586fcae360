"""The dense stage rerun on a finished run's calibrations, with other dense settings.

Run as ``python -m bench.dense_rerun RUN [--set KEY=VALUE ...] [--stations ID ...] [--gt-pose]``
in the folder that holds ``results/RUN`` and ``renders/RUN``; prints one JSON
object. Each station's calibration and sparse map are copied into a scratch
folder, the dense stage runs there with ``dense:`` overridden by the ``--set``
values (YAML), and the stereo-surface metrics of ``metrics/dense.json`` are
computed on what it wrote (`pipeline.evaluate.dense`, against the run's GT).
The run itself is not touched. ``--gt-pose`` gives every calibrated pair its
ground-truth relative pose instead (a diagnostic: what the dense stage makes of a
perfect calibration, so how much of its error is the calibration's).

This is how the dense settings in docs/config.md were chosen on the tuning
mission and how docs/results.md compares them on the same calibrations: the
calibrations, and so every pair's rectification, stay fixed.
"""

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from pipeline import config as config_mod
from pipeline import conventions as cv
from pipeline.dense.stage import run as dense_run
from pipeline.evaluate.dense import dense_metrics, station_metrics
from pipeline.io import read_cameras, read_json, write_json

#: what the dense stage reads from a station's pair folder
PAIR_INPUTS = ("calib.json", "sparse.json", "sparse.npz", "compare_dense.json", "compare_dense.npz")
#: the summary's keys, from ``metrics/dense.json``
KEYS = (
    "completeness",
    "completeness_median",
    "completeness_min",
    "rms_over_theory_trimmed_max",
    "rms_over_theory_trimmed_median",
    "rms_over_theory_max",
    "num_judged_bins",
    "floor_within_5pct_median",
    "floor_plane_share_median",
)


def _give_gt_pose(cfg, sid: str) -> None:
    """Replace a calibrated pair's relative pose by the ground truth's."""
    path = cfg.pairs_dir / sid / "calib.json"
    calib = read_json(path)
    if calib["status"] != "ok":
        return
    cams = read_cameras(cfg.renders_dir / sid, truth=True)
    T_l, T_r = (np.array(cams[side]["T_world_cam"]) for side in ("left", "right"))
    calib["T_left_right"] = cv.relative_pose(T_l, T_r).tolist()
    write_json(path, calib)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="the finished run, results/RUN")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--stations", nargs="*", help="these stations only (default: all)")
    parser.add_argument("--gt-pose", action="store_true", help="calibrated pairs get the GT pose")
    args = parser.parse_args()
    results = Path("results") / args.run
    effective = results / "config" / "effective.yaml"
    if not effective.is_file():
        raise SystemExit(f"{effective}: not found (run the mission first)")
    data = yaml.safe_load(effective.read_text())
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep or key not in data["dense"]:
            raise SystemExit(f"--set {item!r}: expected KEY=VALUE with KEY one of dense's keys")
        data["dense"][key] = yaml.safe_load(value)
    base = config_mod.from_dict(data, str(effective))
    everyone = sorted(p.name for p in (results / "pairs").iterdir() if p.is_dir())
    stations = args.stations or everyone
    with tempfile.TemporaryDirectory() as tmp:
        pairs = Path(tmp) / "pairs"
        cfg = base.with_folders(
            renders=Path("renders") / args.run,
            world=results / "world",
            plan=results / "plan",
            pairs=pairs,
        )
        per_station, seconds = {}, []
        for sid in stations:
            (pairs / sid).mkdir(parents=True)
            for name in PAIR_INPUTS:
                if (results / "pairs" / sid / name).exists():
                    shutil.copy(results / "pairs" / sid / name, pairs / sid / name)
            if args.gt_pose:
                _give_gt_pose(cfg, sid)
            t0 = time.perf_counter()
            dense_run(cfg, sid)
            seconds.append(time.perf_counter() - t0)
            m, _ = station_metrics(cfg, sid)
            ours = m.get("colony") or {}
            per_station[sid] = {
                "status": m["status"],
                "completeness": ours.get("completeness"),
                "gross_share": ours.get("gross_share"),
                "pixels_plane_sweep": read_json(pairs / sid / "dense.json").get(
                    "pixels_plane_sweep"
                ),
            }
        out = {"run": args.run, "dense": data["dense"], "gt_pose": args.gt_pose}
        out["stations"] = per_station
        if set(stations) == set(everyone):
            m = dense_metrics(cfg)
            ours = m["matchers"]["colony"]
            out["mission"] = {k: m.get(k) for k in KEYS}
            out["mission"]["completeness_min_station"] = ours["completeness_min_station"]
            out["mission"]["gross_share_median_pair"] = ours["gross_share"]
            out["bins"] = [
                {k: b[k] for k in ("z_m", "count", "rms_over_theory_trimmed", "gross_share")}
                for b in ours["bins"]
                if b["judged"]
            ]
        out["seconds_per_station"] = sorted(seconds)[len(seconds) // 2] if seconds else None
    print(json.dumps(out, indent=1, default=float))


if __name__ == "__main__":
    main()
