"""The stand-alone market: `colony auction --instance IN.json --out OUT.json`."""

import json
import subprocess
import sys

import numpy as np
import pytest

from pipeline.io import InputError
from pipeline.plan.auction import solve_instance


def _instance(n_robots=3, n_tasks=12, seed=0):
    rng = np.random.default_rng(seed)
    return {
        "robots": [
            {"id": f"r{i}", "start": rng.uniform(0, 20, 2).tolist()} for i in range(n_robots)
        ],
        "tasks": [
            {"id": f"t{i}", "position": rng.uniform(0, 20, 2).tolist()} for i in range(n_tasks)
        ],
        "metric": "euclidean",
    }


def _run(tmp_path, instance):
    src, out = tmp_path / "in.json", tmp_path / "out.json"
    src.write_text(json.dumps(instance))
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pipeline.cli",
            "auction",
            "--instance",
            str(src),
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    return proc, out


def test_cli_writes_tours_costs_references_and_log(tmp_path):
    proc, out = _run(tmp_path, _instance())
    assert proc.returncode == 0, proc.stderr
    res = json.loads(out.read_text())
    assert set(res) >= {"tours", "team_cost", "makespan", "references", "log"}
    held = sorted(t for tour in res["tours"].values() for t in tour)
    assert held == sorted(f"t{i}" for i in range(12))
    assert res["team_cost"] <= res["references"]["greedy"] + 1e-9
    assert res["team_cost"] <= 1.10 * res["references"]["near_optimal"]
    assert res["makespan"] == pytest.approx(max(res["tour_costs"].values()))
    assert any(e["kind"] == "award" for e in res["log"])


def test_the_makespan_objective_and_its_reference(tmp_path):
    inst = {**_instance(4, 12), "objective": "makespan", "speed": 0.5, "dwell": 4.0}
    proc, out = _run(tmp_path, inst)
    assert proc.returncode == 0, proc.stderr
    res = json.loads(out.read_text())
    assert res["objective"] == "makespan"
    # the objective is the longest work in metres: driving plus 2 m per visit
    work = {r: res["tour_costs"][r] + 2.0 * len(t) for r, t in res["tours"].items()}
    assert res["objective_value"] == pytest.approx(max(work.values()))
    assert res["makespan"] == pytest.approx(max(work.values()) / 0.5)
    assert res["team_cost"] == pytest.approx(sum(res["tour_costs"].values()))
    assert res["references"]["market_over_near_optimal"] <= 1.2


def test_grid_metric_uses_paths_around_walls(tmp_path):
    grid = np.zeros((40, 40), np.uint8)
    grid[:30, 20] = 1
    np.savez(
        tmp_path / "occ.npz", grid=grid, origin=np.array([0.0, 0.0]), resolution=np.float64(0.1)
    )
    inst = {
        "robots": [{"id": "r0", "start": [0.5, 0.5]}],
        "tasks": [{"id": "t0", "position": [3.5, 0.5]}],
        "metric": "grid",
        "grid": "occ.npz",
    }
    proc, out = _run(tmp_path, inst)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(out.read_text())["team_cost"] > 2 * 2.5  # up and over the wall


def test_a_task_no_robot_can_reach_is_an_error_naming_it(tmp_path):
    grid = np.zeros((40, 40), np.uint8)
    grid[:, 20] = 1  # a wall with no way round
    np.savez(
        tmp_path / "occ.npz", grid=grid, origin=np.array([0.0, 0.0]), resolution=np.float64(0.1)
    )
    inst = {
        "robots": [{"id": "r0", "start": [0.5, 0.5]}],
        "tasks": [{"id": "near", "position": [1.0, 1.0]}, {"id": "island", "position": [3.5, 0.5]}],
        "metric": "grid",
        "grid": "occ.npz",
    }
    proc, out = _run(tmp_path, inst)
    assert proc.returncode == 2
    assert "'island'" in proc.stderr and "cannot be reached" in proc.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda d: d.pop("robots"), "robots: expected a non-empty list"),
        (lambda d: d["tasks"][1].update(position=[1]), "tasks[1].position"),
        (lambda d: d.update(metric="manhattan"), "metric"),
        (lambda d: d["tasks"][2].update(id="t0"), "ids are not unique"),
        (lambda d: d.update(objective="time"), "objective"),
        (lambda d: d.update(objective="weighted", makespan_weight=2), "makespan_weight"),
        (lambda d: d.update(speed=0), "speed: expected a number > 0"),
        (lambda d: d.update(dwell=-1), "dwell: expected a number >= 0"),
    ],
)
def test_malformed_instances_are_named(edit, message):
    inst = _instance()
    edit(inst)
    with pytest.raises(InputError, match=message.replace("[", r"\[").replace("]", r"\]")):
        solve_instance(inst)
