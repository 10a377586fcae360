"""The report's interactive 3-D view of the global map over the GT mesh (plotly)."""

from __future__ import annotations

import numpy as np

from pipeline.io import read_ply_mesh, read_ply_points


def map_view_html(map_ply: str, mesh_ply: str, max_points: int = 40000) -> str:
    """An interactive 3-D view (plotly) of the global map beside the GT mesh, as an HTML div.

    The page loads ``assets/plotly.min.js`` (written beside it), so it works offline.
    """
    import plotly.graph_objects as go
    import plotly.io as pio

    pts, colours = read_ply_points(map_ply)
    if len(pts) > max_points:
        keep = np.random.default_rng(0).choice(len(pts), max_points, replace=False)
        pts, colours = pts[keep], colours[keep]
    V, F = read_ply_mesh(mesh_ply)
    rgb = [f"rgb({r},{g},{b})" for r, g, b in colours]
    fig = go.Figure(
        [
            go.Mesh3d(
                x=V[:, 0],
                y=V[:, 1],
                z=V[:, 2],
                i=F[:, 0],
                j=F[:, 1],
                k=F[:, 2],
                color="lightgrey",
                opacity=0.25,
                name="GT mesh",
                showlegend=True,
            ),
            go.Scatter3d(
                x=pts[:, 0],
                y=pts[:, 1],
                z=pts[:, 2],
                mode="markers",
                marker={"size": 1.5, "color": rgb},
                name="global map",
            ),
        ]
    )
    fig.update_layout(
        scene={
            "aspectmode": "data",
            "xaxis_title": "x (m)",
            "yaxis_title": "y (m)",
            "zaxis_title": "z (m)",
        },
        margin={"l": 0, "r": 0, "t": 0, "b": 0},
        height=600,
    )
    return pio.to_html(fig, include_plotlyjs=False, full_html=False, div_id="map3d")
