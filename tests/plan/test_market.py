"""The market against brute force, its invariants, and grid travel costs."""

import numpy as np
import pytest

from pipeline.plan import market as mk
from pipeline.plan import references
from pipeline.plan.costs import GridCosts, euclidean_matrix


def _instance(seed, n_robots=3, n_tasks=7, size=10.0):
    rng = np.random.default_rng(seed)
    return euclidean_matrix(rng.uniform(0, size, (n_robots + n_tasks, 2)))


def _city_market(D, n_robots):
    n_tasks = D.shape[0] - n_robots
    return mk.city_market(D, [f"r{i}" for i in range(n_robots)], [f"t{i}" for i in range(n_tasks)])


def test_exact_solver_agrees_with_enumeration():
    for seed in range(3):
        D = _instance(seed, 2, 6)
        assert references.optimal(D, 2) == pytest.approx(references.brute_force_tours(D, 2))


def test_market_never_worse_than_greedy_and_near_optimal_on_average():
    ratios = []
    for seed in range(16):
        D = _instance(seed)
        m = _city_market(D, 3)
        res = mk.solve(m)
        assert res["market"] <= res["greedy"] + 1e-9
        assert res["market"] == pytest.approx(m.team_cost())
        ratios.append(res["market"] / references.optimal(D, 3))
    assert min(ratios) >= 1.0 - 1e-9  # nobody beats the optimum
    assert np.mean(ratios) <= 1.10


def test_every_task_is_held_by_exactly_one_robot():
    D = _instance(5, 4, 10)
    m = _city_market(D, 4)
    mk.solve(m)
    held = [s for tour in m.tours.values() for s in tour]
    assert sorted(held) == list(range(len(m.slots)))


def test_trading_closes_profitable_deals_and_books_balance():
    D = _instance(11, 4, 30, size=30.0)
    m = _city_market(D, 4)
    res = mk.solve(m)
    deals = [e for e in m.log if e["kind"] == "deal"]
    assert res["deals"] == len(deals)
    for e in deals:
        if e["deal"] in ("single", "bundle"):
            assert e["buyer_cost"] < e["price"] < e["seller_saving"]
        else:
            assert e["gain"] > 0
    # payments between robots cancel out: team revenue is what the executive paid
    paid = sum(e["price"] for e in m.log if e["kind"] == "award")
    books = m.accounts_dict()
    assert sum(a["revenue"] for a in books.values()) == pytest.approx(paid)
    assert sum(a["cost"] for a in books.values()) == pytest.approx(m.team_cost())


def test_station_viewpoints_go_to_distinct_robots():
    rng = np.random.default_rng(3)
    n_robots, n_stations = 3, 5
    pts = rng.uniform(0, 10, (n_robots + 2 * n_stations, 2))
    D = euclidean_matrix(pts)
    slots = []
    for k in range(n_stations):
        slots.append(mk.Slot(f"s{k}", "left", n_robots + 2 * k))
        slots.append(mk.Slot(f"s{k}", "right", n_robots + 2 * k + 1))
    m = mk.Market(D=D, robots=["r0", "r1", "r2"], robot_node=[0, 1, 2], slots=slots)
    res = mk.solve(m)
    assert res["market"] <= res["greedy"] + 1e-9
    holder = {s: r for r, tour in m.tours.items() for s in tour}
    assert len(holder) == 2 * n_stations
    for k in range(n_stations):
        assert holder[2 * k] != holder[2 * k + 1]


def test_an_unreachable_task_is_left_unassigned_and_logged():
    D = _instance(2, 2, 3)
    D[:, 4] = D[4, :] = np.inf
    D[4, 4] = 0
    m = _city_market(D, 2)
    mk.solve(m)
    assert all(2 not in tour for tour in m.tours.values())  # slot of node 4
    assert any(e["kind"] == "unassigned" and e["task"] == "t2" for e in m.log)


def test_same_input_same_plan():
    a, b = _city_market(_instance(9), 3), _city_market(_instance(9), 3)
    mk.solve(a)
    mk.solve(b)
    assert a.tours == b.tours and a.log == b.log


def test_ortools_baseline_matches_the_optimum_on_small_instances():
    for seed in range(3):
        D = _instance(seed, 2, 7)
        assert references.near_optimal(D, 2, 0.3) == pytest.approx(
            references.optimal(D, 2), rel=1e-3
        )


def test_grid_costs_go_around_walls_without_cutting_corners():
    grid = np.zeros((20, 30), np.uint8)
    grid[0:15, 10] = 1  # a wall from the bottom edge up to y = 1.5 m at x = 1.0 m
    costs = GridCosts(grid, np.array([0.0, 0.0]), 0.1)
    pts = np.array([[0.55, 0.55], [1.55, 0.55], [1.05, 0.55]])
    D = costs.matrix(pts)
    # around the top of the wall: up to y = 1.55, over, and down again
    assert D[0, 1] > 2 * (1.55 - 0.55)
    assert D[0, 1] == pytest.approx(D[1, 0])
    assert np.isinf(D[0, 2]) and np.isinf(D[2, 2])  # on the wall: unreachable
    path = costs.path(pts[0], pts[1])
    assert (path[:, 1] >= 1.5).any()
    step = np.linalg.norm(np.diff(path, axis=0), axis=1)
    assert step.sum() == pytest.approx(D[0, 1])
    # an open floor: a straight diagonal costs sqrt(2) per cell
    open_costs = GridCosts(np.zeros((10, 10), np.uint8), np.array([0.0, 0.0]), 0.1)
    d = open_costs.matrix(np.array([[0.05, 0.05], [0.55, 0.55]]))
    assert d[0, 1] == pytest.approx(5 * np.sqrt(2) * 0.1)
