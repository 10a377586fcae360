"""The report's figures: top view, tours and deals, depth errors, cloud, trajectories, floor plan.

Each draws metrics it is given into a PNG; none computes a score.
"""

import logging
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pipeline import conventions as cv  # noqa: E402
from pipeline.io import (  # noqa: E402
    read_json,
    read_occupancy,
    read_ply_points,
)
from pipeline.vision.colour import depth_colours  # noqa: E402
from pipeline.vision.topview import draw_floorplan, footprint_corners  # noqa: E402

log = logging.getLogger(__name__)


def depth_to_colour(depth: np.ndarray, vmax: float | None = None) -> np.ndarray:
    """Colour-code a z-depth map (turbo, near = blue) from 0 to ``vmax``, invalid pixels black.

    ``vmax`` defaults to the 99th percentile of the valid depths.
    """
    valid = depth > 0
    vmax = vmax or (float(np.percentile(depth[valid], 99)) if valid.any() else 1.0)
    rgb = depth_colours(np.where(valid, depth, 0.0), 0.0, vmax)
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


def _robot_colours(plan: dict) -> dict:
    cmap = plt.get_cmap("tab10")
    return {r["id"]: cmap(i % 10) for i, r in enumerate(plan["robots"])}


def _slot_point(tasks: dict, label: str) -> list[float]:
    task, _, side = label.partition("/")
    points = tasks[task]["points"]
    return points[1] if side == "right" else points[0]


def _plan_axes(world: dict, title: str):
    xmin, ymin, xmax, ymax = world["bounds"]
    fig, ax = plt.subplots(figsize=(max(5.0, (xmax - xmin) / 1.3), max(3.5, (ymax - ymin) / 1.3)))
    for f in world["furniture"]:
        ax.fill(*footprint_corners(f["center"], f["size"], f["yaw"]).T, color="#d7ccc8", zorder=1)
    draw_floorplan(ax, world["floorplan"])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    return fig, ax


def _draw_tasks(ax, plan: dict) -> None:
    for t in plan["tasks"]:
        hidden = t.get("appeared_at", 0.0) > 0
        if t["kind"] == "station":
            (x0, y0), (x1, y1) = t["points"]
            ax.plot([x0, x1], [y0, y1], color="0.35", lw=2.5, zorder=3, solid_capstyle="butt")
        else:
            x, y = t["points"][0]
            ax.scatter(
                [x],
                [y],
                marker="*" if hidden else "o",
                s=90 if hidden else 30,
                color="gold" if hidden else "0.3",
                edgecolor="k",
                lw=0.5,
                zorder=5,
            )


def draw_tours(world: dict, plan: dict, path: Path) -> None:
    """The paths each robot drove, in its colour, over the GT plan; tasks, failures, starts."""
    fig, ax = _plan_axes(world, "robot paths (stars: tasks that appeared during the mission)")
    colours = _robot_colours(plan)
    _draw_tasks(ax, plan)
    knowledge = plan.get("knowledge") or {}
    for k, (x0, y0, x1, y1) in enumerate(knowledge.get("outline_walls", [])):
        ax.plot(
            [x0, x1],
            [y0, y1],
            color="tab:purple",
            lw=1,
            ls="--",
            zorder=3,
            label="the outline planned on" if k == 0 else None,
        )
    stops = [e["at"] for e in plan["events"] if e["kind"] == "blocked"]
    if stops:
        ax.scatter(
            *np.array(stops).T,
            marker="x",
            s=40,
            color="k",
            zorder=7,
            label=f"stopped by an obstacle ({len(stops)})",
        )
    for r in plan["robots"]:
        col = colours[r["id"]]
        for leg in plan["paths"].get(r["id"], []):
            leg = np.asarray(leg)
            ax.plot(leg[:, 0], leg[:, 1], color=col, lw=1.6, alpha=0.85, zorder=4)
        ax.scatter(
            [r["start"][0]],
            [r["start"][1]],
            marker="s",
            s=60,
            color=col,
            edgecolor="k",
            zorder=6,
            label=r["id"]
            + (f" (failed at {r['failed_at']:.0f} s)" if r["failed_at"] is not None else ""),
        )
        if r["failed_at"] is not None and plan["paths"].get(r["id"]):
            x, y = plan["paths"][r["id"]][-1][-1]
            ax.scatter([x], [y], marker="X", s=140, color=col, edgecolor="k", zorder=7)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata={"Software": None})
    plt.close(fig)


def draw_exploration(explore: dict, path: Path) -> None:
    """The map's wall completeness and the floor plan's wall F1 against distance, by round."""
    rounds = explore["rounds"]
    d = [r["driven_m"] for r in rounds]
    fig, ax = plt.subplots(figsize=(6, 3.2))
    ax.plot(d, [r["wall_completeness_10cm"] for r in rounds], "-o", label="wall completeness")
    f1 = [(x, r["wall_f1_10cm"]) for x, r in zip(d, rounds, strict=True) if r["wall_f1_10cm"]]
    if f1:
        ax.plot(*zip(*f1, strict=True), "-s", label="floor plan wall F1")
    for x, r in zip(d, rounds, strict=True):
        ax.annotate(
            f"round {r['round']}",
            (x, r["wall_completeness_10cm"]),
            fontsize=7,
            xytext=(3, -10),
            textcoords="offset points",
        )
    ax.set_xlabel("distance driven by the team (m)")
    ax.set_ylabel("at 10 cm")
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(f"exploration on {explore['knowledge']}: {explore['num_rounds']} round(s)")
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata={"Software": None})
    plt.close(fig)


def draw_snapshot(world: dict, plan: dict, snap: dict, path: Path) -> None:
    """Planned tours at one moment, as straight lines from each robot through its tasks."""
    fig, ax = _plan_axes(world, snap["label"])
    colours = _robot_colours(plan)
    tasks = {t["id"]: t for t in plan["tasks"]}
    _draw_tasks(ax, plan)
    for r, tour in snap["tours"].items():
        if r not in snap["alive"]:
            continue
        pts = np.array([snap["positions"][r]] + [_slot_point(tasks, label) for label in tour])
        ax.plot(
            pts[:, 0],
            pts[:, 1],
            "-o",
            ms=3,
            color=colours[r],
            lw=1.4,
            zorder=4,
            label=f"{r}: {len(tour)} tasks",
        )
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90, metadata={"Software": None})
    plt.close(fig)


def draw_deal_timeline(plan: dict, path: Path) -> None:
    """Deals by mission time and price, one marker per kind; events as vertical lines."""
    fig, ax = plt.subplots(figsize=(8, 3))
    markers = {"single": "o", "swap": "s", "bundle": "^"}
    for kind, marker in markers.items():
        pts = [(d["t"], d["price"]) for d in plan["deal_timeline"] if d["deal"] == kind]
        if pts:
            ax.scatter(*np.array(pts).T, marker=marker, label=f"{kind} ({len(pts)})", alpha=0.8)
    for e in plan["events"]:
        if e["kind"] == "blocked":  # many, and drawn on the paths: a thin line each
            ax.axvline(e["t"], color="0.6", ls=":", lw=0.8)
            continue
        ax.axvline(
            e["t"], color="tab:red" if e["kind"] == "failure" else "tab:green", ls="--", lw=1
        )
        ax.text(
            e["t"],
            ax.get_ylim()[1],
            f" {e['kind']} {e.get('robot', '')}",
            fontsize=7,
            va="top",
            rotation=90,
        )
    ax.set_xlabel("mission time (s)")
    ax.set_ylabel("price (m of travel)")
    ax.set_title("deals closed (t = 0: trading after the executive's awards)")
    if plan["deal_timeline"]:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata={"Software": None})
    plt.close(fig)


def _save_error_plot(fig, ax, ylabel: str, path: Path) -> None:
    """Log-scale error axes against GT depth, legend, grid; saved and closed."""
    ax.set_yscale("log")
    ax.set_xlabel("GT depth Z (m)")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def draw_depth_error(sparse: dict, path: Path) -> None:
    """Sparse depth error against GT depth, per-bin medians, and the stereo theory curve."""
    fig, ax = plt.subplots(figsize=(7, 4))
    sc = sparse["scatter"]
    ax.scatter(sc["z_gt"], sc["abs_error"], s=3, alpha=0.3, color="#888", label="points")
    bins = sparse["bins"]
    if bins:
        z = [b["z_m"] for b in bins]
        ax.plot(
            z,
            [b["median_abs_error_m"] for b in bins],
            "o-",
            color="#c0392b",
            label="median |error| per 0.5 m bin",
        )
        zz = np.linspace(0.0, max(z) + 0.25, 100)
        theory = (
            0.674
            * zz**2
            * sparse["disparity_sigma_px"]
            / (sparse["baseline_median_m"] * sparse["focal_px"])
        )
        ax.plot(
            zz,
            theory,
            "--",
            color="#2e86c1",
            label=f"theory: median of |N(0, Z²σd/(Bf))|, σd = {sparse['disparity_sigma_px']} px, "
            f"B = {sparse['baseline_median_m']:.2f} m",
        )
    _save_error_plot(fig, ax, "|Z - Z_GT| (m)", path)


def draw_dense_error(dense: dict, path: Path) -> None:
    """Pooled RMS and median depth error against Z for both matchers, beside the theory."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for key, colour, label in (
        ("colony", "#c0392b", "colony"),
        ("opencv_default", "#7f8c8d", "OpenCV SGBM defaults"),
    ):
        bins = dense["matchers"][key]["bins"]
        if not bins:
            continue
        z = [b["z_m"] for b in bins]
        ax.plot(z, [b["rms_error_m"] for b in bins], "o-", color=colour, label=f"{label}: RMS")
        ax.plot(
            z,
            [b["rms_error_trimmed_m"] for b in bins],
            "^--",
            color=colour,
            alpha=0.7,
            label=f"{label}: RMS without the worst {100 * dense['trim_share']:.0f} %",
        )
        ax.plot(
            z, [b["median_abs_error_m"] for b in bins], "s:", color=colour, label=f"{label}: median"
        )
    bins = dense["matchers"]["colony"]["bins"]
    if bins:
        ax.plot(
            [b["z_m"] for b in bins],
            [b["theory_m"] for b in bins],
            "k--",
            label=f"theory Z²σd/(Bf), σd = {dense['reference_sigma_d_px']} px, "
            f"B = {dense['baseline_median_m']:.2f} m",
        )
    _save_error_plot(fig, ax, "depth error on stereo surfaces (m)", path)


def draw_baseline_sweep(dense: dict, path: Path) -> bool:
    """The paper's Figure 3 measured: RMS depth error against Z per baseline, with theory.

    Returns False (and draws nothing) when the run has fewer than two baselines.
    """
    rows = [b for b in dense["baselines"] if b["bins"]]
    if len(rows) < 2:
        return False
    sd = dense["reference_sigma_d_px"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(rows)))
    for colour, row in zip(colours, rows, strict=True):
        z = [b["z_m"] for b in row["bins"]]
        ax.plot(
            z,
            [b["rms_error_m"] for b in row["bins"]],
            "o-",
            color=colour,
            label=f"B = {row['baseline_m']:g} m: measured RMS",
        )
        zz = np.linspace(0.5, max(z) + 0.5, 100)
        ax.plot(zz, zz**2 * sd / (row["baseline_m"] * dense["focal_median_px"]), "--", color=colour)
    ax.plot([], [], "k--", label=f"theory Z²σd/(Bf), σd = {sd} px")
    _save_error_plot(fig, ax, "RMS depth error (m)", path)
    return True


def draw_cloud(ply_path: str, path: Path, max_points: int = 30000) -> None:
    """A 3-D view of a pair's dense cloud (the paper's Figure 8), in the left camera frame."""
    pts, colours = read_ply_points(ply_path)
    if len(pts) > max_points:
        keep = np.random.default_rng(0).choice(len(pts), max_points, replace=False)
        pts, colours = pts[keep], colours[keep]
    fig = plt.figure(figsize=(7, 5))
    ax = fig.add_subplot(projection="3d")
    # camera frame (x right, y down, z forward) shown with z forward and up = -y
    ax.scatter(pts[:, 0], pts[:, 2], -pts[:, 1], c=colours / 255.0, s=0.5, depthshade=False)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z, forward (m)")
    ax.set_zlabel("up (m)")
    ax.view_init(elev=25, azim=-60)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def draw_trajectories(world: dict, integrate: dict, path: Path) -> None:
    """Camera positions over the GT plan: GT, odometry priors and optimised, each error drawn."""
    fig, ax = _plan_axes(world, "Camera positions: GT, odometry prior, optimised")
    views = integrate["trajectory"]["per_view"]
    if views:
        gt = np.array([v["gt"] for v in views])
        ax.scatter(gt[:, 0], gt[:, 1], marker="x", color="k", s=18, zorder=5, label="GT")
        t = integrate["trajectory"]
        for key, label, colour in (
            ("odometry", "odometry prior", "#e66101"),
            ("optimised", "optimised", "#1f78b4"),
        ):
            est = np.array([v[key] for v in views])
            for a, b in zip(gt, est, strict=True):
                ax.plot([a[0], b[0]], [a[1], b[1]], color=colour, lw=0.8, zorder=3)
            ate = t[key]["aligned_rmse_m"]
            ax.scatter(
                est[:, 0],
                est[:, 1],
                color=colour,
                s=10,
                zorder=4,
                label=f"{label} (ATE {ate:.3f} m)",
            )
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def draw_floorplan_overlay(world: dict, floorplan: dict, path: Path) -> None:
    """The estimated floor plan (walls red, doors orange, rooms blue) over the GT plan (grey)."""
    fig, ax = _plan_axes(world, "Floor plan: estimated (red) over GT (grey)")
    est = read_json(floorplan["floorplan"])
    for r in est["rooms"]:
        poly = np.asarray(r["polygon"])
        ax.fill(poly[:, 0], poly[:, 1], color="#90caf9", alpha=0.35, zorder=1)
        ax.text(*poly.mean(axis=0), r["id"], fontsize=7, ha="center", color="#1565c0")
    for x1, y1, x2, y2 in est["walls"]:
        ax.plot([x1, x2], [y1, y2], color="#d32f2f", lw=1.6, zorder=6)
    for x1, y1, x2, y2 in est["doors"]:
        ax.plot([x1, x2], [y1, y2], color="#ef6c00", lw=2.5, ls="--", zorder=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def draw_traversable(floorplan: dict, world_dir: Path, path: Path) -> None:
    """The map's traversability grid over the GT occupancy, cell by cell of the GT grid.

    Green: free in both; red: the map says free, the GT occupied; light grey: GT free,
    the map does not know or calls it occupied; dark: GT occupied.
    """
    gt = read_occupancy(world_dir / "occupancy.npz")
    drive = read_occupancy(floorplan["traversable"]["grid"])
    free = (cv.resampled(drive, gt, outside=cv.UNKNOWN) == cv.FREE)[..., None]
    gt_free = (gt["grid"] == cv.FREE)[..., None]
    img = np.where(
        gt_free,
        np.where(free, [129, 199, 132], [225, 225, 225]),
        np.where(free, [229, 57, 53], [66, 66, 66]),
    ).astype(np.uint8)
    h, w = gt["grid"].shape
    x0, y0 = gt["origin"]
    r = gt["resolution"]
    fig, ax = plt.subplots(figsize=(max(4.0, w * r / 1.5), max(3.0, h * r / 1.5)))
    ax.imshow(img, origin="lower", extent=(x0, x0 + w * r, y0, y0 + h * r), interpolation="nearest")
    ax.set_aspect("equal")
    ax.set_title("Where a robot may drive: the map's grid over the GT occupancy", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
