"""Seconds per rendered image at the default resolution and spp, for one Mitsuba variant.

Run as ``python -m bench.render_bench --variant llvm_ad_rgb``; prints one JSON object.
Builds the default world in a scratch directory, then renders the left view of
the default config's first station (RGB pass and GT-depth pass timed apart), as the
config renders it (its spp, sampler and ``render.denoiser``).

``--reference-spp N`` also renders that view with N plain samples and reports how far
the config's image is from it, and how far a plain image of the config's spp is: the
grey-level RMS of the 8-bit sRGB images (``grey_rms``).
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
from pipeline.render.mitsuba_backend import Renderer, linear_to_srgb8, scene_dict


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--variant", required=True, choices=["llvm_ad_rgb", "scalar_rgb"])
    parser.add_argument("--config", default=str(config_mod.REPO_ROOT / "configs" / "default.yaml"))
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--reference-spp", type=int, default=0)
    args = parser.parse_args()
    cfg = config_mod.load(args.config)
    rc = cfg.render
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        world.run(cfg)
        plan.run(cfg)
        stations = read_stations(Path(tmp) / cfg.plan_dir, truth=True)
        t0 = time.perf_counter()
        scene = scene_dict(read_json(cfg.world_dir / "world.json"), cfg.world_dir)
        renderer = Renderer(scene, args.variant, rc.max_depth, rc.sampler, denoiser=rc.denoiser)
        load_s = time.perf_counter() - t0
        cam = stations["camera"]
        K = np.array(cam["K"])
        T = np.array(stations["stations"][0]["left"]["T_world_cam"])
        hfov = float(np.degrees(cv.hfov_from_intrinsics(K, cam["width"])))
        view = (T, hfov, cam["width"], cam["height"])
        rgb_s, depth_s = [], []
        for i in range(args.repeats):
            t1 = time.perf_counter()
            image = renderer.rgb(*view, rc.spp, rc.near_clip, seed=i)
            t2 = time.perf_counter()
            renderer.z_depth(T, K, hfov, cam["width"], cam["height"], rc.near_clip)
            depth_s.append(time.perf_counter() - t2)
            rgb_s.append(t2 - t1)
        grey_rms = {}
        if args.reference_spp:
            plain = Renderer(scene, args.variant, rc.max_depth, rc.sampler)

            def grey(img):
                return linear_to_srgb8(img, rc.exposure).astype(float).mean(axis=2)

            reference = grey(plain.rgb(*view, args.reference_spp, rc.near_clip, seed=1000))
            for name, img in (
                ("as_configured", image),
                ("plain_same_spp", plain.rgb(*view, rc.spp, rc.near_clip, seed=0)),
            ):
                grey_rms[name] = float(np.sqrt(np.mean((grey(img) - reference) ** 2)))
    print(
        json.dumps(
            {
                "variant": renderer.variant,
                "width": cam["width"],
                "height": cam["height"],
                "spp": rc.spp,
                "denoiser": rc.denoiser,
                "max_depth": rc.max_depth,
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
                # from a render of --reference-spp plain samples (8-bit grey levels)
                "reference_spp": args.reference_spp or None,
                "grey_rms": grey_rms or None,
            }
        )
    )


if __name__ == "__main__":
    main()
