"""The report's interactive 3-D view of the global map over the GT mesh (plotly)."""

from __future__ import annotations

import numpy as np

from pipeline.io import read_ply_mesh, read_ply_points


def map_view_html(map_ply: str, mesh_ply: str, max_points: int = 40000) -> str:
    """An interactive 3-D view (plotly) of the global map beside the GT mesh, as an HTML div.

    The page loads ``assets/plotly.min.js`` (written beside it), so it works offline.
    """
    import plotly.io as pio

    pts, colours = read_ply_points(map_ply)
    if len(pts) > max_points:
        keep = np.random.default_rng(0).choice(len(pts), max_points, replace=False)
        pts, colours = pts[keep], colours[keep]
    V, F = read_ply_mesh(mesh_ply)
    rgb = [f"rgb({r},{g},{b})" for r, g, b in colours]
    mesh = {
        "type": "mesh3d",
        "x": V[:, 0],
        "y": V[:, 1],
        "z": V[:, 2],
        "i": F[:, 0],
        "j": F[:, 1],
        "k": F[:, 2],
        "color": "lightgrey",
        "opacity": 0.25,
        "name": "GT mesh",
        "showlegend": True,
    }
    cloud = {
        "type": "scatter3d",
        # to the millimetre: the page carries them as text (a 2-cm voxel map)
        **{a: np.round(pts[:, n], 3) for n, a in enumerate("xyz")},
        "mode": "markers",
        "marker": {"size": 1.5, "color": rgb},
        "name": "global map",
    }
    layout = {
        "scene": {
            "aspectmode": "data",
            "xaxis": {"title": {"text": "x (m)"}},
            "yaxis": {"title": {"text": "y (m)"}},
            "zaxis": {"title": {"text": "z (m)"}},
        },
        "margin": {"l": 0, "r": 0, "t": 0, "b": 0},
        "height": 600,
        "template": pio.templates["plotly"].to_plotly_json(),
    }
    # A plain figure dict, not validated: plotly's validators check each of the points'
    # colours one by one (1.5 s against 0.3 s for this view, at the mission's tail)
    fig = {"data": [mesh, cloud], "layout": layout}
    return pio.to_html(fig, include_plotlyjs=False, full_html=False, div_id="map3d", validate=False)
