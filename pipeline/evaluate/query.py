"""A query's region against GT: its full-detail cloud beside the global map's points there.

Both are scored as the global map is (`pipeline.evaluate.integrate.map_metrics`):
accuracy is the share of the points within a tolerance of the GT mesh, completeness the
share of the reference within it of the points, on the same reference: the GT surface
the planned views saw, thinned to `REFERENCE_VOXEL_M`, over the region. The tolerances
go finer than the global map's (`TOLERANCES_M`), since detail is what a query is for.
"""

from __future__ import annotations

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.evaluate.integrate import map_metrics, observed_surface
from pipeline.evaluate.render import MeshDistance
from pipeline.io import read_ply_mesh, read_ply_points

TOLERANCES_M = (0.01, 0.02, 0.05, 0.10)
REFERENCE_VOXEL_M = 0.01


def query_metrics(cfg: Config, polygon: np.ndarray, cloud: np.ndarray) -> dict:
    """The query's cloud and the global map's points over ``polygon`` against GT."""
    V, F = read_ply_mesh(cfg.world_dir / "mesh.ply")
    distance = MeshDistance(V, F)
    reference = observed_surface(cfg, REFERENCE_VOXEL_M)
    reference = reference[cv.in_floor_polygon(reference, polygon)]
    global_pts, _ = read_ply_points(cfg.map_dir / "global.ply", colours=False)
    global_pts = global_pts[cv.in_floor_polygon(global_pts, polygon)]
    return {
        "region": polygon,
        "reference_voxel_m": REFERENCE_VOXEL_M,
        "query": map_metrics(cloud, distance, reference, TOLERANCES_M),
        "global_map": map_metrics(global_pts, distance, reference, TOLERANCES_M),
    }


def report_markdown(name: str, query: dict, metrics: dict) -> str:
    """The query's small report: its stations, and both clouds' scores side by side."""
    q, g = metrics["query"], metrics["global_map"]
    seen_by = ", ".join(f"{s} ({n} points)" for s, n in query["stations"].items())
    lines = [
        f"# Query {name}",
        "",
        f"Region (floor-plan polygon, m): {np.round(query['region'], 3).tolist()}",
        f"Stations that see it: {seen_by}",
        f"Points: {q['num_map_points']} at {query['voxel_m']:g} m (the global map's: "
        f"{g['num_map_points']}); GT reference points: {q['num_reference_points']}",
        "",
        "| tolerance | query accuracy | query completeness | query F1 | map accuracy | "
        "map completeness | map F1 |",
        "|---|---|---|---|---|---|---|",
    ]
    for a, b in zip(q["tolerances"], g["tolerances"], strict=True):
        lines.append(
            f"| {100 * a['tolerance_m']:g} cm | {a['accuracy']:.3f} | {a['completeness']:.3f} | "
            f"{a['f1']:.3f} | {b['accuracy']:.3f} | {b['completeness']:.3f} | {b['f1']:.3f} |"
        )
    return "\n".join(lines) + "\n"
