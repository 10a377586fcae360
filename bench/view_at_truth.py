"""A finished run's views with each station at its GT pose: the renderer's own ceiling.

Run as ``python -m bench.view_at_truth RUN`` in the folder that holds ``results/RUN``
and ``renders/RUN`` (after the workflow's views); prints one JSON object. The view stage
runs again in a scratch folder on the run's own depth maps, calibrations and viewpoints,
with ``poses.json``'s views replaced by their GT poses, and is scored against the run's
GT renders (`pipeline.evaluate.view`), beside the run's own scores. It also scores each
station's captured left image against the GT scene rendered at its GT pose, with the
mission's renderer settings (``--noise STATION ...``): the rendering noise alone. The run
itself is not touched.

This is how docs/results.md's *Views* figures on what limits them were measured.
"""

import argparse
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from pipeline import config as config_mod
from pipeline import view
from pipeline.evaluate.view import view_metrics, view_scores
from pipeline.io import read_cameras, read_depth, read_image, read_json, write_json

KEYS = ("psnr_median", "ssim_median", "depth_error_median_m", "covered_share_median")


def at_truth(run: str, noise: list[str]) -> dict:
    """The run's view scores, with its stations at their GT poses, and the noise floor."""
    cfg = config_mod.load(f"results/{run}/config/effective.yaml")
    out = {"run": {k: read_json(cfg.metrics_dir / "view.json")[k] for k in KEYS}}
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        poses = read_json(cfg.map_dir / "poses.json")
        for name in poses["views"]:
            sid, side = name.split("/")
            poses["views"][name] = read_cameras(cfg.renders_dir / sid, truth=True)[side][
                "T_world_cam"
            ]
        (scratch / "map").mkdir()
        write_json(scratch / "map" / "poses.json", poses)
        write_json(scratch / "map" / "integrate.json", read_json(cfg.map_dir / "integrate.json"))
        truth = cfg.with_folders(map=scratch / "map", views=scratch / "views")
        view.run(truth)
        out["gt_poses"] = {k: view_metrics(truth)[k] for k in KEYS}
        if noise:
            from pipeline.render.stage import render_views

            cams = {sid: read_cameras(cfg.renders_dir / sid, truth=True) for sid in noise}
            points = {
                "camera": {k: cams[noise[0]]["left"][k] for k in ("K", "width", "height")},
                "views": [
                    {
                        "id": sid,
                        "x": c["left"]["T_world_cam"][0][3],
                        "y": c["left"]["T_world_cam"][1][3],
                    }
                    | {"T_world_cam": c["left"]["T_world_cam"]}
                    for sid, c in cams.items()
                ],
            }
            write_json(scratch / "points" / "viewpoints.json", points)
            rendered = render_views(cfg.with_folders(renders=scratch / "gt"), scratch / "points")
            out["noise"] = {}
            for sid in noise:
                gt_depth = read_depth(rendered / sid / "depth_gt.npy")
                captured = read_image(cfg.renders_dir / sid / "left.png")
                gt = read_image(rendered / sid / "gt.png")
                out["noise"][sid] = view_scores(captured, gt_depth, gt, gt_depth)
    return out


def main() -> None:
    """Command line: print the comparison as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="the run's name (results/RUN)")
    parser.add_argument("--noise", nargs="*", default=[], metavar="STATION")
    args = parser.parse_args()
    print(json.dumps(at_truth(args.run, args.noise), indent=1, default=float))


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "2")
    np.set_printoptions(precision=4)
    main()
