"""``make bench``: run every benchmark, write ``reports/bench/*.json`` and a Markdown table."""

import json
import subprocess
import sys
from pathlib import Path

OUT = Path("reports/bench")


def render_bench() -> list[dict]:
    rows = []
    for variant in ("llvm_ad_rgb", "scalar_rgb"):
        proc = subprocess.run(
            [sys.executable, "-m", "bench.render_bench", "--variant", variant],
            capture_output=True,
            text=True,
        )
        if proc.returncode != 0:
            rows.append({"variant": variant, "error": proc.stderr.strip().splitlines()[-1:]})
            continue
        rows.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    return rows


def run_json(module: str) -> dict:
    """The last stdout line of ``python -m module`` as JSON, or its error."""
    proc = subprocess.run([sys.executable, "-m", module], capture_output=True, text=True)
    if proc.returncode != 0:
        return {"error": proc.stderr.strip().splitlines()[-1:]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def pairs_table(res: dict) -> str:
    if "error" in res:
        return f"pairs benchmark failed: {res['error']}\n"
    lines = [
        f"Calibration, {res['width']}x{res['height']}, median over {res['pairs']} pairs "
        f"({res['num_features']} interest points per image for ours)",
        "",
        "| method | s / pair | phases (s) |",
        "|---|---|---|",
    ]
    for name, m in res["methods"].items():
        phases = ", ".join(f"{k} {v:.2f}" for k, v in m["phases_median"].items())
        lines.append(f"| {name} | {m['seconds_per_pair_median']:.2f} | {phases} |")
    lines += [
        "",
        "Dense stereo, median seconds per pair",
        "",
        "| matcher | s / pair | detail |",
        "|---|---|---|",
    ]
    for name, d in res.get("dense", {}).items():
        detail = (
            f"SGBM {d['matching']:.2f} s over {d['range']:.0f} disparities; the rest is "
            "rectification, floor test, depth and cloud"
            if "matching" in d
            else "SGBM only, same rectified pair and range"
        )
        lines.append(f"| {name} | {d['seconds']:.2f} | {detail} |")
    return "\n".join(lines) + "\n"


def map_table(res: dict) -> str:
    if "error" in res:
        return f"map benchmark failed: {res['error']}\n"
    s = res["seconds_median"]
    return (
        f"Integration and floor plan of the `{res['run']}` run ({res['stations']} stations, "
        f"factors {res['factors']}, {res['map_points']} map points), median seconds\n\n"
        "| step | s |\n|---|---|\n"
        f"| integrate (all) | {s['integrate']:.2f} |\n"
        f"| of which PnP map-to-map (SIFT maps and matching) | {s['visual']:.2f} |\n"
        f"| of which ICP map-to-map | {s['icp']:.2f} |\n"
        f"| of which graph building and optimisation | {s['optimise']:.2f} |\n"
        f"| of which fusing the global map | {s['fuse']:.2f} |\n"
        f"| floorplan | {s['floorplan']:.2f} |\n"
    )


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    from bench import market_bench

    market, objectives = market_bench.run(), market_bench.objectives()
    (OUT / "market.json").write_text(
        json.dumps({"schema": 1, "market": market, "objectives": objectives}, indent=1) + "\n"
    )
    market_md = market_bench.table(market) + "\n" + market_bench.objectives_table(objectives)
    (OUT / "market.md").write_text(market_md)
    print(market_md)
    calib = run_json("bench.pairs_bench")
    (OUT / "pairs.json").write_text(json.dumps({"schema": 1, "pairs": calib}, indent=1) + "\n")
    (OUT / "pairs.md").write_text(pairs_table(calib))
    print(pairs_table(calib))
    from bench import real_stereo

    real = run_json("bench.real_stereo")
    (OUT / "real_stereo.json").write_text(json.dumps({"schema": 1, "real": real}, indent=1) + "\n")
    real_md = real_stereo.table(real) if "error" not in real else f"failed: {real['error']}\n"
    (OUT / "real_stereo.md").write_text(real_md)
    print(real_md)
    from bench import stage_times

    stages = run_json("bench.stage_times")  # reads the previous stages.json before this one
    (OUT / "stages.json").write_text(json.dumps({"schema": 1, "stages": stages}, indent=1) + "\n")
    stages_md = (
        stage_times.table(stages) if "error" not in stages else f"failed: {stages['error']}\n"
    )
    (OUT / "stages.md").write_text(stages_md)
    print(stages_md)
    mapping = run_json("bench.map_bench")
    (OUT / "map.json").write_text(json.dumps({"schema": 1, "map": mapping}, indent=1) + "\n")
    (OUT / "map.md").write_text(map_table(mapping))
    print(map_table(mapping))
    rows = render_bench()
    (OUT / "render.json").write_text(json.dumps({"schema": 1, "render": rows}, indent=1) + "\n")
    lines = [
        "| variant | image | spp | s / image (RGB + depth) | first image (JIT) | scene load s |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['variant']} | failed: {r['error']} | | | | |")
            continue
        lines.append(
            f"| {r['variant']} | {r['width']}x{r['height']} | {r['spp']} "
            f"| {r['seconds_per_image']:.2f} "
            f"| {r['rgb_s'][0] + r['depth_s'][0]:.2f} | {r['scene_load_s']:.2f} |"
        )
    table = "\n".join(lines) + "\n"
    (OUT / "render.md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
