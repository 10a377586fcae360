"""Dense stereo on real pairs: the stand-alone defaults against OpenCV SGBM tuned alike.

Run as ``python -m bench.real_stereo`` (after ``make stereo-data``); prints one JSON object.

The three Middlebury scenes of `bench.realdata` are split: Cones and Aloe are the
tuning scenes, Motorcycle is held out. OpenCV's StereoSGBM gets its parameters
tuned here by coordinate descent on the tuning scenes (two rounds over block size,
penalties, uniqueness, speckle filter, left-right check, mode and pre-filter cap;
the score is the mean bad-2.0 of the tuning scenes). ``colony dense``'s
stand-alone defaults (`pipeline.dense.STANDALONE` over the schema's ``dense:``
defaults) were chosen the same way on the same scenes (``--search`` reruns that
search). OpenCV's matcher is tuned a second time with the stand-alone mode's
background filling after it, so the comparison also holds with the filling on both
sides. All are then scored on every scene. Bad-2.0 is the share of the pixels
with GT whose disparity is more than 2 px off, a missing disparity counting as bad,
as the Middlebury benchmark counts it. Each matcher searches 0 to the scene's
largest GT disparity plus 8 px, rounded up to 16.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time

import cv2
import numpy as np

from bench import realdata
from pipeline import config as config_mod
from pipeline.dense import STANDALONE
from pipeline.dense.stereo import dense_disparity, fill_background

TUNE = ("cones", "aloe")
HELD_OUT = ("motorcycle",)

OPENCV_MODES = {
    "sgbm": cv2.STEREO_SGBM_MODE_SGBM,
    "hh": cv2.STEREO_SGBM_MODE_HH,
    "sgbm_3way": cv2.STEREO_SGBM_MODE_SGBM_3WAY,
}
OPENCV_START = {
    "blockSize": 5,
    "penalties": (8, 32),
    "uniquenessRatio": 10,
    "speckle": (0, 0),
    "disp12MaxDiff": -1,
    "mode": "sgbm",
    "preFilterCap": 63,
}
OPENCV_SPACE = {
    "blockSize": [3, 5, 7, 9, 11],
    "penalties": [(4, 32), (8, 32), (8, 64), (16, 96)],  # P1, P2 per block pixel
    "uniquenessRatio": [0, 5, 10, 15],
    "speckle": [(0, 0), (100, 1), (100, 2), (200, 2)],  # window, range
    "disp12MaxDiff": [-1, 1, 2],
    "mode": list(OPENCV_MODES),
    "preFilterCap": [15, 31, 63],
}
OURS_SPACE = {
    "mode": ["sgbm_3way", "hh"],
    "block_size": [3, 5, 7],
    "uniqueness_ratio": [0, 5, 10, 15],
    "hole_rim_px": [(0, 0), (1, 0), (2, 1)],
    "edge_jump_px": [0.0, 2.0],
    "speckle_window": [0, 200, 600],
    "lr_max_diff": [1.0, 2.0],
}


def opencv_sgbm(p: dict, left, right, lo: int, n: int) -> np.ndarray:
    """Disparity (NaN = invalid) of OpenCV's StereoSGBM with parameters ``p``."""
    bs = p["blockSize"]
    p1, p2 = p["penalties"]
    window, rng = p["speckle"]
    m = cv2.StereoSGBM_create(
        minDisparity=lo,
        numDisparities=n,
        blockSize=bs,
        P1=p1 * bs * bs,
        P2=p2 * bs * bs,
        disp12MaxDiff=p["disp12MaxDiff"],
        preFilterCap=p["preFilterCap"],
        uniquenessRatio=p["uniquenessRatio"],
        speckleWindowSize=window,
        speckleRange=rng,
        mode=OPENCV_MODES[p["mode"]],
    )
    raw = m.compute(left, right)
    return np.where(raw >= lo * 16, raw.astype(np.float32) / 16.0, np.nan)


def ours(params, left, right, lo: int, n: int) -> np.ndarray:
    """Disparity of ``colony dense``'s matcher with ``params`` (a `DenseConfig`)."""
    return dense_disparity(left, right, lo, n, params)


def score(run, params, scenes: list[dict]) -> tuple[float, dict]:
    """Mean bad-2.0 over ``scenes`` and each scene's bad-2.0, bad-1.0, invalid share, seconds."""
    rows = {}
    for s in scenes:
        lo, n = realdata.search_range(s["disp"])
        t0 = time.perf_counter()
        d = run(params, s["left"], s["right"], lo, n)
        seconds = time.perf_counter() - t0
        rows[s["name"]] = {
            "bad_2": realdata.bad_pixels(d, s["disp"], 2.0),
            "bad_1": realdata.bad_pixels(d, s["disp"], 1.0),
            "invalid": float(np.mean(~np.isfinite(d)[np.isfinite(s["disp"])])),
            "seconds": seconds,
        }
    return float(np.mean([r["bad_2"] for r in rows.values()])), rows


def coordinate_descent(run, make, start: dict, space: dict, scenes, rounds: int = 2):
    """Each parameter in turn set to its best value with the others fixed, ``rounds`` times.

    Returns:
        (best parameter dict, its mean bad-2.0, number of evaluations).
    """
    best = dict(start)
    best_score, _ = score(run, make(best), scenes)
    evaluations = 1
    for _ in range(rounds):
        for key, values in space.items():
            for v in values:
                if v == best[key]:
                    continue
                trial = {**best, key: v}
                s, _ = score(run, make(trial), scenes)
                evaluations += 1
                if s < best_score - 1e-9:
                    best, best_score = trial, s
    return best, best_score, evaluations


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument(
        "--search", action="store_true", help="also search colony's stand-alone defaults"
    )
    args = parser.parse_args()
    scenes = {name: realdata.load(name) for name in (*TUNE, *HELD_OUT)}
    tune = [scenes[n] for n in TUNE]
    every = list(scenes.values())
    out: dict = {"tuning_scenes": list(TUNE), "held_out": list(HELD_OUT)}
    t0 = time.perf_counter()
    best, best_score, n_eval = coordinate_descent(
        opencv_sgbm, dict, OPENCV_START, OPENCV_SPACE, tune
    )
    out["opencv_tuned"] = {
        "params": {k: list(v) if isinstance(v, tuple) else v for k, v in best.items()},
        "tuning_score": best_score,
        "evaluations": n_eval,
        "search_seconds": time.perf_counter() - t0,
        "scenes": score(opencv_sgbm, best, every)[1],
    }
    out["opencv_default"] = {"scenes": score(_opencv_default, None, every)[1]}
    mission = config_mod.from_dict({"run": "bench"}).dense
    standalone = config_mod.from_dict({"run": "bench", "dense": STANDALONE}).dense
    out["colony_standalone"] = {"params": STANDALONE, "scenes": score(ours, standalone, every)[1]}
    # OpenCV tuned again with the stand-alone mode's filling after it, in the loop: what
    # our matcher adds beyond the filling
    best_f, best_f_score, n_f = coordinate_descent(
        _filled(opencv_sgbm), dict, OPENCV_START, OPENCV_SPACE, tune
    )
    out["opencv_tuned_filled"] = {
        "params": {k: list(v) if isinstance(v, tuple) else v for k, v in best_f.items()},
        "tuning_score": best_f_score,
        "evaluations": n_f,
        "scenes": score(_filled(opencv_sgbm), best_f, every)[1],
    }
    if args.search:

        def make(p):
            return dataclasses.replace(
                mission, fill="background", stretch=(), wide_block_size=0, **p
            )

        start = {k: getattr(mission, k) for k in OURS_SPACE}
        start["hole_rim_px"] = tuple(start["hole_rim_px"])
        found, found_score, n = coordinate_descent(ours, make, start, OURS_SPACE, tune)
        out["colony_search"] = {
            "params": {k: list(v) if isinstance(v, tuple) else v for k, v in found.items()},
            "tuning_score": found_score,
            "evaluations": n,
        }
    for name in HELD_OUT:
        our_bad = out["colony_standalone"]["scenes"][name]["bad_2"]
        for key in ("opencv_tuned", "opencv_tuned_filled"):
            cv_bad = out[key]["scenes"][name]["bad_2"]
            out.setdefault(f"held_out_gain_over_{key}", {})[name] = 1.0 - our_bad / cv_bad
    print(json.dumps(out))


def _filled(run):
    """``run`` followed by `fill_background`, the stand-alone mode's filling."""

    def filled(params, left, right, lo, n):
        return fill_background(run(params, left, right, lo, n).astype(np.float32))

    return filled


def _opencv_default(_p, left, right, lo, n):
    """OpenCV StereoSGBM with nothing but the search range set."""
    raw = cv2.StereoSGBM_create(minDisparity=lo, numDisparities=n).compute(left, right)
    return np.where(raw >= lo * 16, raw.astype(np.float32) / 16.0, np.nan)


def table(res: dict) -> str:
    """Markdown table of a `main` result."""
    names = [*res["tuning_scenes"], *res["held_out"]]
    head = " | ".join(
        f"{n} ({'tuning' if n in res['tuning_scenes'] else 'held out'})" for n in names
    )
    lines = [
        "Real Middlebury pairs, bad-2.0 (share of GT pixels more than 2 px off, missing = bad)",
        "",
        f"| matcher | {head} |",
        "|---|" + "---|" * len(names),
    ]
    for key, label in (
        ("colony_standalone", "colony dense, stand-alone defaults"),
        ("opencv_tuned", "OpenCV SGBM, tuned on the tuning scenes"),
        ("opencv_default", "OpenCV SGBM, default parameters"),
        ("opencv_tuned_filled", "OpenCV SGBM + the same filling, tuned together"),
    ):
        cells = " | ".join(
            f"{100 * res[key]['scenes'][n]['bad_2']:.1f} % "
            f"({100 * res[key]['scenes'][n]['invalid']:.0f} % missing, "
            f"{res[key]['scenes'][n]['seconds']:.1f} s)"
            for n in names
        )
        lines.append(f"| {label} | {cells} |")
    lines += ["", f"OpenCV SGBM tuned: {json.dumps(res['opencv_tuned']['params'])}"]
    lines += [f"OpenCV SGBM tuned with filling: {json.dumps(res['opencv_tuned_filled']['params'])}"]
    for name, gain in res["held_out_gain_over_opencv_tuned"].items():
        filled = res["held_out_gain_over_opencv_tuned_filled"][name]
        lines.append(
            f"Held-out {name}: colony's bad-2.0 is {100 * gain:.0f} % below tuned SGBM's, "
            f"{100 * filled:.0f} % below tuned SGBM's with the same filling."
        )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
