"""The report's driver: read the metrics, draw the figures, lay out the pages."""

import importlib.metadata
import logging
import platform
import shutil
from pathlib import Path

import jinja2
import matplotlib

matplotlib.use("Agg")

from pipeline.config import Config  # noqa: E402
from pipeline.io import (  # noqa: E402
    InputError,
    read_depth,
    read_json,
    staged_outputs,
    write_image,
)
from pipeline.report.figures import (  # noqa: E402
    depth_to_colour,
    draw_baseline_sweep,
    draw_cloud,
    draw_deal_timeline,
    draw_dense_error,
    draw_depth_error,
    draw_exploration,
    draw_floorplan_overlay,
    draw_snapshot,
    draw_top_view,
    draw_tours,
    draw_trajectories,
    draw_traversable,
)
from pipeline.report.mapview import map_view_html  # noqa: E402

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


def write_station_pages(env, out: Path, run: str, gallery, pairs, calibrate, render, integrate):
    """``stations/<id>.html`` for every station; returns the rows of the index's table."""
    views = {v["view"]: v for v in integrate["trajectory"]["per_view"]}
    by_render = {s["id"]: s for s in render["stations"]}
    images = {e["station"]["id"]: e["images"] for e in gallery}
    labels = {k: m["label"] for k, m in calibrate["methods"].items()}
    rows = []
    for p in pairs:
        sid = p["station"]["id"]

        pose_error = (
            {
                "left": views[f"{sid}/left"]["optimised_error_m"],
                "right": views[f"{sid}/right"]["optimised_error_m"],
                "left_prior": views[f"{sid}/left"]["odometry_error_m"],
                "right_prior": views[f"{sid}/right"]["odometry_error_m"],
            }
            if f"{sid}/left" in views
            else None
        )
        rows.append(
            {
                "id": sid,
                "robots": by_render[sid]["robots"],
                "render": by_render[sid],
                "images": images[sid],
                "figures": p["figures"],
                "calibration": p["station"],
                "calib": p["station"]["methods"]["colony"],
                "sparse": p["sparse"],
                "dense": p["dense"],
                "pose_error": pose_error,
            }
        )
    (out / "stations").mkdir()
    template = env.get_template("station.html.j2")
    for k, st in enumerate(rows):
        html = template.render(
            run=run,
            st=st,
            method_labels=labels,
            prev=rows[k - 1]["id"] if k else None,
            next=rows[k + 1]["id"] if k + 1 < len(rows) else None,
        )
        (out / "stations" / f"{st['id']}.html").write_text(html)
    return rows


def _metrics(cfg: Config, stage: str) -> dict:
    path = cfg.metrics_dir / f"{stage}.json"
    if not path.is_file():
        raise InputError(f"{path}: metrics not found; run `colony evaluate --stage {stage}` first")
    return read_json(path)


def run(cfg: Config, effective: str | Path | None = None) -> Path:
    """Render the HTML report of ``cfg.run``."""
    world = _metrics(cfg, "world")
    plan = _metrics(cfg, "plan")
    render = _metrics(cfg, "render")
    calibrate = _metrics(cfg, "calibrate")
    sparse = _metrics(cfg, "sparse")
    dense = _metrics(cfg, "dense")
    integrate = _metrics(cfg, "integrate")
    floorplan = _metrics(cfg, "floorplan")
    measure = _metrics(cfg, "measure")
    views = _metrics(cfg, "view")
    # absent from a metrics folder evaluated before the exploration's metrics existed
    explore_path = cfg.metrics_dir / "explore.json"
    explore = read_json(explore_path) if explore_path.is_file() else None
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
        draw_tours(world, plan, assets / "tours.png")
        if explore and explore.get("status") == "ok":
            draw_exploration(explore, assets / "explore.png")
        draw_deal_timeline(plan, assets / "deals.png")
        renegotiation = []
        snaps = plan["snapshots"]
        for i, snap in enumerate(snaps):
            if snap["label"].startswith("before renegotiation") and i + 1 < len(snaps):
                pair = []
                for k, s in enumerate((snap, snaps[i + 1])):
                    name = f"snapshot_{i}_{k}.png"
                    draw_snapshot(world, plan, s, assets / name)
                    pair.append({"src": f"assets/{name}", "label": s["label"]})
                renegotiation.append(pair)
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
        pairs = []
        sparse_by_id = {s["id"]: s for s in sparse["stations"]}
        for st in calibrate["stations"]:
            figs = {}
            for key, src in (*st["figures"].items(), ("sparse", sparse_by_id[st["id"]]["figure"])):
                name = f"{st['id']}_{key}.png"
                shutil.copy(src, assets / name)
                figs[key] = f"assets/{name}"
            pairs.append({"station": st, "sparse": sparse_by_id[st["id"]], "figures": figs})
        stereo = integrate["status"] != "skipped"  # False: a planning-only mission
        if stereo:
            draw_depth_error(sparse, assets / "sparse_depth_error.png")
        dense_by_id = {s["id"]: s for s in dense["stations"]}
        for p in pairs:
            d = dense_by_id[p["station"]["id"]]
            p["dense"] = d
            name = f"{d['id']}_dense.png"
            shutil.copy(d["preview"], assets / name)
            p["figures"]["dense"] = f"assets/{name}"
        if stereo:
            draw_dense_error(dense, assets / "dense_depth_error.png")
        sweep = stereo and draw_baseline_sweep(dense, assets / "baseline_sweep.png")
        cloud_station = max(
            (s for s in dense["stations"] if s["status"] == "ok"),
            key=lambda s: s["colony"]["completeness"] or 0,
            default=None,
        )
        if cloud_station:
            draw_cloud(cloud_station["cloud"], assets / "dense_cloud.png")
        if stereo:
            draw_trajectories(world, integrate, assets / "trajectories.png")
            draw_floorplan_overlay(world, floorplan, assets / "floorplan_overlay.png")
            shutil.copy(floorplan["svg"], assets / "floorplan.svg")
            if "traversable" in floorplan:  # metrics from before the grid have none
                draw_traversable(floorplan, cfg.world_dir, assets / "traversable.png")
        for v in views.get("views", []):  # the map's view beside the GT scene's
            (assets / "views").mkdir(exist_ok=True)
            shutil.copy(v["render"], assets / "views" / f"{v['id']}_render.png")
            shutil.copy(v["gt"], assets / "views" / f"{v['id']}_gt.png")
        map_view = None
        if stereo and integrate["map"]["num_map_points"]:
            import plotly.offline

            (assets / "plotly.min.js").write_text(plotly.offline.get_plotlyjs())
            map_view = map_view_html(
                str(cfg.map_dir / "global.ply"), str(cfg.world_dir / "mesh.ply")
            )
        summary = _metrics(cfg, "summary")
        station_pages = (
            write_station_pages(env, tmp, cfg.run, gallery, pairs, calibrate, render, integrate)
            if stereo
            else []
        )
        html = env.get_template("index.html.j2").render(
            station_pages=station_pages,
            stereo=stereo,
            scorecard=summary["scorecard"],
            casualties=summary["casualties"],
            run=cfg.run,
            config_text=Path(effective or cfg.path).read_text(),
            config_path=str(effective or cfg.path),
            versions=_versions(),
            world=world,
            plan=plan,
            renegotiation=renegotiation,
            render=render,
            calibrate=calibrate,
            sparse=sparse,
            dense=dense,
            cloud_station=cloud_station,
            sweep=sweep,
            integrate=integrate,
            map_view=map_view,
            floorplan=floorplan,
            measure=measure,
            view=views,
            explore=explore,
            benchmarks=summary["benchmarks"],
            metrics_dir=str(cfg.metrics_dir),
        )
        (tmp / "index.html").write_text(html)
    log.info("report: %s", out_dir / "index.html")
    return out_dir / "index.html"
