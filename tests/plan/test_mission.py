"""The mission: concurrent schedule with waiting, failures, discoveries, odometry priors."""

import math

import numpy as np
import pytest

from pipeline.plan import schedule
from pipeline.plan.market import Market, Slot
from pipeline.plan.mission import Mission, Oracle, TaskSpec, point_along
from pipeline.plan.odometry import OdometryNoise, dead_reckon, relative_error_std


def _cities(rng, n, lo=0.0, hi=20.0, prefix="t", hidden=None):
    return [
        TaskSpec(f"{prefix}{i}", "city", (tuple(rng.uniform(lo, hi, 2)),), hidden) for i in range(n)
    ]


def test_station_capture_waits_for_the_second_robot():
    D = np.array([[0, 9, 1, 0], [9, 0, 10, 10], [1, 10, 0, 1], [0, 10, 1, 0]], dtype=float)
    # r0 is 1 m from its viewpoint, r1 10 m from its own; both must be there
    m = Market(
        D=D,
        robots=["r0", "r1"],
        robot_node=[0, 1],
        slots=[Slot("s", "left", 2), Slot("s", "right", 3)],
    )
    m.tours = {"r0": [0], "r1": [1]}
    times = schedule.repair_deadlocks(m, {"r0": 0.0, "r1": 0.0}, speed=1.0, dwell=2.0)
    assert times["s"] == pytest.approx(10.0)  # r0 waits 9 s
    assert schedule.makespan(times, 2.0) == pytest.approx(12.0)


def test_a_waiting_cycle_is_repaired():
    pts = np.array([[0, 0], [10, 0], [1, 0], [2, 0], [9, 0], [8, 0]], dtype=float)
    D = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    slots = [
        Slot("a", "left", 2),
        Slot("a", "right", 3),
        Slot("b", "left", 4),
        Slot("b", "right", 5),
    ]
    m = Market(D=D, robots=["r0", "r1"], robot_node=[0, 1], slots=slots)
    m.tours = {"r0": [0, 3], "r1": [2, 1]}  # r0: a then b; r1: b then a -> each waits for the other
    assert schedule.earliest_times(m, {"r0": 0, "r1": 0}, 1.0, 0.0)[0] is None
    times = schedule.repair_deadlocks(m, {"r0": 0, "r1": 0}, 1.0, 0.0)
    assert set(times) == {"a", "b"}
    assert any(e["kind"] == "reorder" for e in m.log)


def test_after_a_failure_every_task_is_still_done():
    rng = np.random.default_rng(4)
    tasks = _cities(rng, 12)
    tasks += [
        TaskSpec("s0", "station", ((5.0, 5.0), (6.0, 5.0))),
        TaskSpec("s1", "station", ((15.0, 15.0), (16.0, 15.0))),
    ]
    starts = rng.uniform(0, 20, (3, 2))
    res = Mission(
        Oracle(), ["r0", "r1", "r2"], starts, tasks, {}, {"r1": 15.0}, speed=0.5, dwell=2.0
    ).run()
    assert {t.id for t in tasks} == set(res.done)
    assert "r1" not in res.market.alive
    failure = [e for e in res.events if e["kind"] == "failure"]
    assert failure and failure[0]["robot"] == "r1"
    for task, rec in res.done.items():
        if task.startswith("s"):
            assert rec["robots"]["left"] != rec["robots"]["right"]
        if rec["time"] > 15.0:
            assert "r1" not in rec["robots"].values()


def test_hidden_tasks_appear_at_the_doorway_and_are_assigned():
    rng = np.random.default_rng(1)
    door = np.array([9.5, 9.5, 10.5, 10.5])
    tasks = _cities(rng, 6, 0, 9) + [TaskSpec("door", "city", ((10.0, 10.0),))]
    tasks += _cities(rng, 3, 12, 18, prefix="h", hidden="roomX")
    mission = Mission(
        Oracle(), ["r0", "r1"], np.array([[0.0, 0.0], [1.0, 0.0]]), tasks, {"roomX": [door]}, {}
    )
    res = mission.run()
    disc = [e for e in res.events if e["kind"] == "discovery"]
    assert len(disc) == 1 and sorted(disc[0]["tasks"]) == ["h0", "h1", "h2"]
    assert {t.id for t in tasks} == set(res.done)  # the new tasks were auctioned and done
    assert all(res.done[h]["time"] > disc[0]["t"] for h in ("h0", "h1", "h2"))
    labels = [s["label"] for s in res.snapshots]
    assert any(label.startswith("before renegotiation") for label in labels)


def test_same_inputs_same_mission():
    def once():
        rng = np.random.default_rng(7)
        tasks = _cities(rng, 10)
        return Mission(Oracle(), ["r0", "r1"], np.zeros((2, 2)), tasks, {}, {"r0": 20.0}).run()

    a, b = once(), once()
    assert a.done == b.done and a.market.log == b.market.log


def test_point_along_a_polyline():
    path = np.array([[0, 0], [2, 0], [2, 2]], dtype=float)
    np.testing.assert_allclose(point_along(path, 0.75), [2, 1])


def test_odometry_without_noise_is_exact_and_noise_grows_with_distance():
    legs = [
        (np.array([[0, 0], [5, 0], [5, 5]], float), math.pi / 2),
        (np.array([[5, 5], [0, 5]], float), math.pi),
    ]
    zero = OdometryNoise(0.0, 0.0, 0.0)
    out = dead_reckon((0.0, 0.0, 0.0), legs, zero, np.random.default_rng(0), draws=4)
    np.testing.assert_allclose(out[0].ends[0], [5, 5, math.pi / 2], atol=1e-12)
    np.testing.assert_allclose(out[1].ends[0][:2], [0, 5], atol=1e-12)
    assert abs(math.remainder(out[1].ends[0][2] - math.pi, 2 * math.pi)) < 1e-12
    # the odometer of a noiseless robot counts the true legs: 10 m and a quarter turn, then
    # 5 m after turning to face west (a quarter turn) and no turn at the end
    assert [leg.distance for leg in out] == pytest.approx([10.0, 5.0])
    assert [leg.turned for leg in out] == pytest.approx([math.pi / 2, math.pi / 2])
    noisy = dead_reckon(
        (0.0, 0.0, 0.0), legs, OdometryNoise(0.02, 0.01, 0.02), np.random.default_rng(0), 500
    )
    err = [
        np.linalg.norm(b.ends[:, :2] - t, axis=1).mean()
        for b, t in zip(noisy, ([5, 5], [0, 5]), strict=True)
    ]
    assert 0 < err[0] < err[1]  # drift accumulates along the path


def test_relative_error_std_of_independent_robots():
    rng = np.random.default_rng(0)
    left, right = np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    bl = left + rng.normal(0, [0.05, 0.05, 0.01], (20000, 3))
    br = right + rng.normal(0, [0.05, 0.05, 0.01], (20000, 3))
    yaw_std, t_std = relative_error_std(left, right, bl, br)
    assert yaw_std == pytest.approx(math.sqrt(2) * 0.01, rel=0.05)
    # sqrt(2 * 0.05^2 + (1 m * 0.01 rad)^2 / 2) per axis, averaged over the two axes
    assert t_std == pytest.approx(math.sqrt(2 * 0.05**2 + 0.01**2 / 2), rel=0.05)


def test_a_makespan_mission_ends_sooner_with_every_robot_working():
    rng = np.random.default_rng(3)
    tasks = _cities(rng, 10, 8.0, 20.0)
    tasks += [TaskSpec("s0", "station", ((12.0, 12.0), (13.0, 12.0)))]
    starts = np.array([[0.0, 0.0], [0.0, 0.6], [0.6, 0.0], [0.6, 0.6]])
    robots = ["r0", "r1", "r2", "r3"]
    res = {
        name: Mission(Oracle(), robots, starts, tasks, {}, {}, objective=name).run()
        for name in ("distance", "makespan")
    }
    assert {t.id for t in tasks} == set(res["makespan"].done)
    assert res["makespan"].market.objective.visit_cost == pytest.approx(5.0 * 0.5)
    assert min(res["makespan"].travelled.values()) > 0
    assert min(res["distance"].travelled.values()) == 0  # someone stays at the start
    assert res["makespan"].makespan < res["distance"].makespan
