"""Seconds per rendered image at the default resolution and spp, for one Mitsuba variant.

Run as ``python -m bench.render_bench --variant llvm_ad_rgb``; prints one JSON object.
Builds the default world in a scratch directory, then renders the left view of
the default config's first station (RGB pass and GT-depth pass timed apart).
"""

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from pipeline import config as config_mod
from pipeline import conventions as cv
from pipeline import plan, world
from pipeline.io import read_json, read_stations
from pipeline.render.mitsuba_backend import Renderer, scene_dict


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--variant", required=True, choices=["llvm_ad_rgb", "scalar_rgb"])
    parser.add_argument("--config", default=str(config_mod.REPO_ROOT / "configs" / "default.yaml"))
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    cfg = config_mod.load(args.config)
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        world.run(cfg)
        plan.run(cfg)
        stations = read_stations(Path(tmp) / cfg.plan_dir, truth=True)
        t0 = time.perf_counter()
        renderer = Renderer(
            scene_dict(read_json(cfg.world_dir / "world.json"), cfg.world_dir),
            args.variant,
            cfg.render.max_depth,
        )
        load_s = time.perf_counter() - t0
        cam = stations["camera"]
        K = np.array(cam["K"])
        T = np.array(stations["stations"][0]["left"]["T_world_cam"])
        hfov = float(np.degrees(cv.hfov_from_intrinsics(K, cam["width"])))
        rgb_s, depth_s = [], []
        for i in range(args.repeats):
            t1 = time.perf_counter()
            renderer.rgb(
                T, hfov, cam["width"], cam["height"], cfg.render.spp, cfg.render.near_clip, seed=i
            )
            t2 = time.perf_counter()
            renderer.z_depth(T, K, hfov, cam["width"], cam["height"], cfg.render.near_clip)
            depth_s.append(time.perf_counter() - t2)
            rgb_s.append(t2 - t1)
    print(
        json.dumps(
            {
                "variant": renderer.variant,
                "width": cam["width"],
                "height": cam["height"],
                "spp": cfg.render.spp,
                "max_depth": cfg.render.max_depth,
                "cores": os.cpu_count(),
                "scene_load_s": load_s,
                "rgb_s": rgb_s,
                "depth_s": depth_s,
                # the first image includes JIT compilation; later ones reuse the kernels
                "seconds_per_image": float(
                    np.median(
                        np.add(rgb_s, depth_s)[1:] if len(rgb_s) > 1 else rgb_s[0] + depth_s[0]
                    )
                ),
            }
        )
    )


if __name__ == "__main__":
    main()
