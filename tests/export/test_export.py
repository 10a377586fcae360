"""The exports' formats on hand-made inputs (a whole run's: tests/test_workflow.py)."""

import numpy as np
import pytest
from shapely.geometry import shape

from pipeline import config as config_mod
from pipeline import export
from pipeline.io import InputError, read_json, write_json


def test_a_tum_line_is_the_pose_with_a_scalar_last_quaternion():
    # a camera at (1, 2, 0.4) looking along world +x: OpenCV's z forward, x right (-y), y down
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    T[:3, 3] = [1.0, 2.0, 0.4]
    header, line = export.tum_lines([(3.5, T)])
    assert header == "# timestamp tx ty tz qx qy qz qw"
    values = np.array(line.split(), float)
    assert np.allclose(values, [3.5, 1.0, 2.0, 0.4, -0.5, 0.5, -0.5, 0.5])
    # sorted by time
    lines = export.tum_lines([(2.0, T), (1.0, np.eye(4))])
    assert [float(x.split()[0]) for x in lines[1:]] == [1.0, 2.0]


def test_the_floor_plan_geojson_holds_its_walls_doors_and_rooms():
    plan = {
        "walls": [[0, 0, 4, 0], [4, 0, 4, 3]],
        "doors": [[1, 0, 2, 0]],
        "rooms": [{"id": "room0", "polygon": [[0, 0], [0, 3], [4, 3], [4, 0]]}],  # clockwise
    }
    collection = export.floorplan_geojson(plan)
    assert collection["type"] == "FeatureCollection"
    by_kind = {}
    for feature in collection["features"]:
        by_kind.setdefault(feature["properties"]["kind"], []).append(shape(feature["geometry"]))
    assert [g.length for g in by_kind["wall"]] == [4.0, 3.0]
    assert [g.length for g in by_kind["door"]] == [1.0]
    (room,) = by_kind["room"]
    assert room.area == 12.0 and room.exterior.is_closed
    assert room.exterior.is_ccw  # RFC 7946's right-hand rule


def test_a_run_without_a_map_exports_nothing_but_says_why(in_tmp):
    cfg = config_mod.from_dict({"run": "nomap"})
    write_json(cfg.map_dir / "integrate.json", {"status": "failed", "reason": "no station"})
    write_json(cfg.floorplan_dir / "floorplan.json", {"status": "skipped", "reason": "no map"})
    out = export.run(cfg)
    record = read_json(out / "export.json")["formats"]
    assert {f: r["status"] for f, r in record.items()} == dict.fromkeys(export.FORMATS, "failed")
    assert record["colmap"]["reason"] == "integrate failed: no station"
    assert record["geojson"]["reason"] == "floorplan skipped: no map"
    assert sorted(p.name for p in out.iterdir()) == ["export.json"]
    with pytest.raises(InputError, match="unknown"):
        export.run(cfg, ("ply",))
