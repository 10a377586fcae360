"""Report stage: ``reports/<run>/index.html`` from the metrics files.

Every number on the page comes from ``results/<run>/metrics/*.json`` or a
Snakemake ``benchmark:`` file; this module only draws and lays out. Figures and
copied images go to ``reports/<run>/assets/``, so the folder works offline.
"""

from __future__ import annotations

import csv
import importlib.metadata
import logging
import math
import platform
import shutil
from pathlib import Path

import jinja2
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pipeline import conventions as cv  # noqa: E402
from pipeline.config import Config  # noqa: E402
from pipeline.io import InputError, read_depth, read_json, staged_outputs, write_image  # noqa: E402
from pipeline.world.groundtruth import draw_floorplan  # noqa: E402
from pipeline.world.layout import footprint_corners  # noqa: E402

log = logging.getLogger(__name__)

TEMPLATES = Path(__file__).parent / "templates"
PACKAGES = (
    "mitsuba",
    "drjit",
    "numpy",
    "opencv-contrib-python-headless",
    "open3d",
    "pycolmap",
    "gtsam",
    "kornia",
    "torch",
    "snakemake",
    "shapely",
    "scipy",
)


def _versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def read_benchmarks(bench_dir: Path) -> list[dict]:
    """Rows of Snakemake ``benchmark:`` TSV files: job, seconds, max RSS (MB)."""
    rows = []
    for path in sorted(bench_dir.rglob("*.tsv")):
        with open(path) as f:
            records = list(csv.DictReader(f, delimiter="\t"))
        if not records:
            continue
        rec = records[-1]
        job = str(path.relative_to(bench_dir).with_suffix(""))

        def _num(key, rec=rec):
            try:
                return float(rec.get(key, "nan"))
            except ValueError:
                return float("nan")

        rows.append({"job": job, "seconds": _num("s"), "max_rss_mb": _num("max_rss")})
    return rows


def depth_to_colour(depth: np.ndarray, vmax: float | None = None) -> np.ndarray:
    """Colour-code a z-depth map (turbo, near = blue), invalid pixels black."""
    valid = depth > 0
    vmax = vmax or (float(np.percentile(depth[valid], 99)) if valid.any() else 1.0)
    rgb = (plt.get_cmap("turbo")(np.clip(depth / vmax, 0, 1))[..., :3] * 255).astype(np.uint8)
    rgb[~valid] = 0
    return rgb


def draw_top_view(world: dict, stations: list[dict], camera: dict, path: Path) -> None:
    """GT floor plan, furniture, and every station's two viewpoints with their fields of view."""
    xmin, ymin, xmax, ymax = world["bounds"]
    fig, ax = plt.subplots(figsize=(max(5.0, (xmax - xmin) / 1.3), max(3.5, (ymax - ymin) / 1.3)))
    for f in world["furniture"]:
        corners = footprint_corners(f["center"], f["size"], f["yaw"])
        ax.fill(*corners.T, color="#bcaaa4", zorder=1)
    draw_floorplan(ax, world["floorplan"])
    hfov = cv.hfov_from_intrinsics(np.array(camera["K"]), camera["width"])
    colours = plt.get_cmap("tab10")
    for i, st in enumerate(stations):
        col = colours(i % 10)
        pts = []
        for side in ("left", "right"):
            x, y, yaw = st["poses"][side]
            pts.append((x, y))
            r = 1.5
            for a in (yaw - hfov / 2, yaw + hfov / 2):
                ax.plot(
                    [x, x + r * math.cos(a)], [y, y + r * math.sin(a)], color=col, lw=0.7, zorder=3
                )
            ax.arrow(
                x, y, 0.4 * math.cos(yaw), 0.4 * math.sin(yaw), head_width=0.12, color=col, zorder=4
            )
        (x0, y0), (x1, y1) = pts
        ax.plot([x0, x1], [y0, y1], color=col, lw=2, zorder=4)
        ax.text(x0, y0 - 0.35, st["id"], color=col, fontsize=8, ha="center", zorder=5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("GT floor plan and stations (pair baseline, heading, field of view)")
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


def _metrics(cfg: Config, stage: str) -> dict:
    path = cfg.metrics_dir / f"{stage}.json"
    if not path.is_file():
        raise InputError(f"{path}: metrics not found; run `colony evaluate --stage {stage}` first")
    return read_json(path)


def run(cfg: Config) -> Path:
    """Render the HTML report of ``cfg.run``."""
    world = _metrics(cfg, "world")
    render = _metrics(cfg, "render")
    out_dir = cfg.report_dir
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES), autoescape=True, undefined=jinja2.StrictUndefined
    )
    env.filters["fmt"] = lambda v, spec=".3g": "–" if v is None else format(v, spec)
    env.filters["mm"] = lambda v: "–" if v is None else format(1000.0 * v, ".2f")
    with staged_outputs(out_dir, replace_dir=True) as tmp:
        assets = tmp / "assets"
        assets.mkdir()
        draw_top_view(world, render["stations"], render["camera"], assets / "topview.png")
        shutil.copy(world["preview"], assets / "world_preview.png")
        gallery = []
        for st in render["stations"]:
            entry = {"station": st, "images": {}}
            for side in ("left", "right"):
                view = st[side]
                rgb_name = f"{st['id']}_{side}.png"
                depth_name = f"{st['id']}_{side}_depth.png"
                shutil.copy(view["image"], assets / rgb_name)
                write_image(assets / depth_name, depth_to_colour(read_depth(view["depth"])))
                entry["images"][side] = {
                    "rgb": f"assets/{rgb_name}",
                    "depth": f"assets/{depth_name}",
                }
            gallery.append(entry)
        html = env.get_template("index.html.j2").render(
            run=cfg.run,
            config_text=Path(cfg.path).read_text(),
            config_path=cfg.path,
            versions=_versions(),
            world=world,
            render=render,
            gallery=gallery,
            benchmarks=read_benchmarks(cfg.benchmarks_dir),
            metrics_dir=str(cfg.metrics_dir),
        )
        (tmp / "index.html").write_text(html)
    log.info("report: %s", out_dir / "index.html")
    return out_dir / "index.html"
