"""The market against brute force, its invariants, and grid travel costs."""

import numpy as np
import pytest

from pipeline.conventions import segment_cells
from pipeline.evaluate.plan import route_collisions
from pipeline.plan import market as mk
from pipeline.plan import references
from pipeline.vision.routes import GridCosts, euclidean_matrix


def _instance(seed, n_robots=3, n_tasks=7, size=10.0):
    rng = np.random.default_rng(seed)
    return euclidean_matrix(rng.uniform(0, size, (n_robots + n_tasks, 2)))


def _city_market(D, n_robots):
    n_tasks = D.shape[0] - n_robots
    return mk.city_market(D, [f"r{i}" for i in range(n_robots)], [f"t{i}" for i in range(n_tasks)])


OBJECTIVES = [mk.Objective(name, 0.3, visit_cost=1.5) for name in mk.OBJECTIVES]


def test_objective_values_by_hand():
    lengths, visits = [3.0, 5.0, 0.0], [1, 2, 0]  # work 3 + 1, 5 + 2, 0 at a visit cost of 1
    assert mk.Objective("distance", visit_cost=1.0).value(lengths, visits) == 8.0
    assert mk.Objective("makespan", visit_cost=1.0).value(lengths, visits) == 7.0
    weighted = mk.Objective("weighted", 0.25, visit_cost=1.0)
    assert weighted.value(lengths, visits) == pytest.approx(0.75 * 8.0 + 0.25 * 7.0)
    with pytest.raises(ValueError, match="objective"):
        mk.Objective("time")
    with pytest.raises(ValueError, match="makespan_weight"):
        mk.Objective("weighted", 1.5)


@pytest.mark.parametrize("objective", OBJECTIVES, ids=lambda o: o.name)
def test_exact_solver_agrees_with_enumeration(objective):
    for seed in range(3):
        for n_robots, n_tasks in ((2, 6), (3, 5)):
            D = _instance(seed, n_robots, n_tasks)
            assert references.optimal(D, n_robots, objective) == pytest.approx(
                references.brute_force_tours(D, n_robots, objective)
            )


@pytest.mark.parametrize("objective", OBJECTIVES, ids=lambda o: o.name)
def test_the_market_under_each_objective_is_near_its_optimum(objective):
    ratios = []
    for seed in range(12):
        D = _instance(seed)
        m = _city_market(D, 3)
        m.objective = objective
        res = mk.solve(m)
        assert res["market"] <= res["greedy"] + 1e-9  # deals never raise the objective
        ratios.append(res["market"] / references.optimal(D, 3, objective))
    assert min(ratios) >= 1.0 - 1e-9
    assert np.median(ratios) <= 1.05 and max(ratios) <= 1.20


def test_makespan_puts_robots_from_one_start_to_work():
    # four robots side by side, tasks spread far from them: under distance the
    # robot already out there bids lowest for every next task
    rng = np.random.default_rng(2)
    starts = np.array([[0.0, 0.0], [0.0, 0.5], [0.5, 0.0], [0.5, 0.5]])
    pts = np.vstack([starts, rng.uniform(10.0, 20.0, (12, 2))])
    D = euclidean_matrix(pts)
    plans = {}
    for name in ("distance", "makespan"):
        m = _city_market(D, 4)
        m.objective = mk.Objective(name, visit_cost=2.5)
        mk.solve(m)
        plans[name] = (m.team_cost(), max(m.work(r) for r in m.robots), m.tours)
    distance, makespan = plans["distance"], plans["makespan"]
    assert sum(1 for t in distance[2].values() if t) < 4
    assert all(makespan[2].values())
    assert makespan[1] < 0.75 * distance[1]  # the last robot is done much sooner
    assert distance[0] < makespan[0]  # and the team drives more for it


class _CheckedMarket(mk.Market):
    """A market that checks every closed deal against the objective."""

    def _checked(self, deal, *args):
        before = (self.team_value(), self.team_cost())
        closed = deal(*args)
        if closed:
            after = (self.team_value(), self.team_cost())
            assert mk.better(after[0] - before[0], after[1] - before[1]), (before, after)
        return closed

    def _sell(self, *args):
        return self._checked(super()._sell, *args)

    def _swap(self, *args):
        return self._checked(super()._swap, *args)


@pytest.mark.parametrize("objective", OBJECTIVES, ids=lambda o: o.name)
def test_every_deal_lowers_the_objective_or_keeps_it_and_shortens_the_distance(objective):
    deals = 0
    for seed in range(11, 15):
        m = _CheckedMarket(
            D=_instance(seed, 4, 30, size=30.0),
            robots=[f"r{i}" for i in range(4)],
            robot_node=list(range(4)),
            slots=[mk.Slot(f"t{i}", None, 4 + i) for i in range(30)],
            objective=objective,
        )
        deals += mk.solve(m)["deals"]
    assert deals > 0


def _matrix(n, arcs):
    D = np.full((n, n), 50.0)
    np.fill_diagonal(D, 0.0)
    for (i, j), d in arcs.items():
        D[i, j] = D[j, i] = d
    return D


def test_a_station_goes_to_the_pair_of_least_joint_makespan_at_that_price():
    # robots A, B, C (nodes 0-2); the station's left viewpoint is node 3, right node 4
    D = _matrix(5, {(0, 3): 7, (0, 4): 20, (1, 3): 5, (1, 4): 1, (2, 3): 20, (2, 4): 5, (3, 4): 1})
    slots = [mk.Slot("s", "left", 3), mk.Slot("s", "right", 4)]
    m = mk.Market(D=D, robots=["A", "B", "C"], robot_node=[0, 1, 2], slots=slots)
    m.objective = mk.Objective("makespan")
    assert m.award([0, 1])
    # B left and C right: the longest work is 5 (A left and B right: 7, though their
    # single bids, 7 + 1, sum to less than B's and C's, 5 + 5)
    assert m.tours == {"A": [], "B": [0], "C": [1]}
    prices = [e["price"] for e in m.log if e["kind"] == "award"]
    assert sum(prices) == pytest.approx(5.0)  # what the pair added to the makespan


def test_under_the_makespan_a_task_that_adds_nothing_goes_to_the_shortest_detour():
    # A (node 0) already holds a task 10 m out; B and C are 3 m and 2 m from the new one
    D = _matrix(5, {(0, 3): 10, (1, 4): 3, (2, 4): 2})
    slots = [mk.Slot("far", None, 3), mk.Slot("new", None, 4)]
    m = mk.Market(D=D, robots=["A", "B", "C"], robot_node=[0, 1, 2], slots=slots)
    m.objective = mk.Objective("makespan")
    m.tours["A"] = [0]
    assert m.award([1])
    assert m.tours["C"] == [1]
    assert [e["price"] for e in m.log if e["kind"] == "award"] == [0.0]


def test_under_the_makespan_a_sale_that_keeps_it_and_shortens_the_distance_closes():
    D = _matrix(5, {(0, 3): 10, (1, 4): 4, (2, 4): 1})
    slots = [mk.Slot("far", None, 3), mk.Slot("t", None, 4)]
    m = mk.Market(D=D, robots=["A", "B", "C"], robot_node=[0, 1, 2], slots=slots)
    m.objective = mk.Objective("makespan")
    m.tours.update(A=[0], B=[1])
    assert m.trade() == 1
    assert m.tours == {"A": [0], "B": [], "C": [1]}
    deal = next(e for e in m.log if e["kind"] == "deal")
    assert deal["seller_saving"] == deal["buyer_cost"] == deal["price"] == 0.0


def test_a_swap_splits_its_gain_evenly():
    # A at (0, 0) holds t1 at (8, 3); B at (10, 0) holds t2 at (1, 0): each is nearer the other's
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [8.0, 3.0], [1.0, 0.0]])
    slots = [mk.Slot("t1", None, 2), mk.Slot("t2", None, 3)]
    m = mk.Market(D=euclidean_matrix(pts), robots=["A", "B"], robot_node=[0, 1], slots=slots)
    m.tours.update(A=[0], B=[1])
    assert m._swap("A", "B")
    gain_a = np.hypot(8.0, 3.0) - 1.0  # A's saving
    gain_b = 9.0 - np.hypot(2.0, 3.0)  # B's saving
    deal = next(e for e in m.log if e["kind"] == "deal")
    assert deal["gain"] == pytest.approx(gain_a + gain_b)
    assert deal["price"] == pytest.approx(0.5 * (gain_a - gain_b))  # A pays B
    assert m.tours == {"A": [1], "B": [0]}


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


@pytest.mark.parametrize("objective", OBJECTIVES[1:], ids=lambda o: o.name)
def test_ortools_baseline_is_near_the_optimum_under_a_makespan_objective(objective):
    for seed in range(3):
        D = _instance(seed, 3, 6)
        exact = references.optimal(D, 3, objective)
        near = references.near_optimal(D, 3, 0.3, objective)
        assert exact - 1e-9 <= near <= 1.03 * exact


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


def test_segment_cells_are_every_cell_crossed_with_its_length():
    origin = np.zeros(2)
    cells, lengths = segment_cells([0.05, 0.05], [0.35, 0.05], origin, 0.1)
    assert cells.tolist() == [[0, 0], [1, 0], [2, 0], [3, 0]]
    assert lengths == pytest.approx([0.05, 0.1, 0.1, 0.05])
    # a shallow slope: up one row between x = 1 and x = 2 (it crosses y = 1 at x = 1.5)
    cells, lengths = segment_cells([0.05, 0.05], [0.25, 0.15], origin, 0.1)
    assert cells.tolist() == [[0, 0], [1, 0], [1, 1], [2, 1]]
    assert lengths.sum() == pytest.approx(np.hypot(0.2, 0.1))
    # through a corner of four cells: the two it only touches are in, with no length
    cells, lengths = segment_cells([0.5, 0.5], [1.5, 1.5], origin, 1.0)
    assert sorted(map(tuple, cells.tolist())) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    assert dict(zip(map(tuple, cells.tolist()), lengths, strict=True))[(1, 0)] == 0.0
    # a corner missed by round-off only, either side, is touched all the same (a leg
    # of branched_105 at 45 degrees, cut short by a stop: 1e-12 m one way, collision,
    # the other way, none)
    for off in (1e-12, -1e-12):
        cells, _ = segment_cells([0.5, 0.5], [1.5 + off, 1.5], origin, 1.0)
        assert sorted(set(map(tuple, cells.tolist()))) == [(0, 0), (0, 1), (1, 0), (1, 1)]


def test_a_route_through_an_obstacle_is_measured_and_one_around_it_is_clear():
    grid = np.zeros((20, 30), np.uint8)
    grid[0:15, 10] = 1  # a wall one cell thick at x = 1.0-1.1 m, up to y = 1.5 m
    occupancy = {"grid": grid, "origin": np.zeros(2), "resolution": 0.1}
    through = [[0.55, 0.55], [1.55, 0.55]]
    around = [[0.55, 0.55], [0.55, 1.75], [1.55, 1.75], [1.55, 0.55]]
    res = route_collisions({"r0": [through], "r1": [around]}, occupancy)
    assert res["legs"] == 2 and res["legs_colliding"] == 1 and not res["collision_free"]
    assert res["colliding_m"] == pytest.approx(0.1)  # one cell crossed
    assert res["collisions"] == [{"robot": "r0", "leg": 0, "xy": pytest.approx([1.05, 0.55])}]
    off_grid = route_collisions({"r0": [[[0.55, 0.55], [-0.5, 0.55]]]}, occupancy)
    assert off_grid["legs_colliding"] == 1
    assert route_collisions({"r1": [around]}, occupancy)["collision_free"]
