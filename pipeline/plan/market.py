"""The free market of paper §3: an executive's greedy awards, then peer-to-peer trading.

Pure: a cost matrix and tasks in, tours, accounts and a log out.

Tasks are made of *slots*, each a place one robot must visit: a city is one
slot; a stereo station is two slots (its left and right viewpoints) that two
distinct robots must hold. Tours are open paths from each robot's position.

1. The operator executive awards each task in turn to the lowest bidder; a bid
   is the robot's marginal cost of inserting the task in its tour (for a
   station, the cheapest pair of distinct robots for its two viewpoints). The
   award price is the bid.
2. Robots then trade. A seller offers a slot it holds; every other robot that
   may hold it bids its marginal cost; the seller awards it to the lowest bid
   if that is below its own saving, and pays the buyer the midpoint of the two
   (both gain half the surplus). Besides single slots the market closes swaps
   (two robots exchange one slot each; the side payment equalises their gains)
   and bundles (two consecutive slots sold together) — the paper's
   "opportunistic optimisation". Trading stops when no mutually profitable
   deal is left.
3. After every award and deal each party re-sequences its own tour
   (or-opt and 2-opt), so bids and savings are those of well-ordered tours.

Prices are changes of the team's `Objective`: its total distance (the paper's),
its makespan, or a weighted sum of the two. Under the makespan a bid is what the
task adds to the longest robot's work, and among bids that add nothing the one
that adds the least distance wins; deals likewise close when they shorten the
makespan, or keep it and shorten the distance.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

EPS = 1e-9
OBJECTIVES = ("distance", "makespan", "weighted")


@dataclass(frozen=True)
class Objective:
    """What the team minimises, in metres.

    A robot's *work* is its path length plus ``visit_cost`` per visit: the time it
    spends at a task, as metres of driving (dwell × speed). The longest work over
    the speed is the makespan of tours that never wait for a partner.

    - ``distance``: the sum of the path lengths.
    - ``makespan``: the longest work; equal makespans go to the shorter sum.
    - ``weighted``: (1 − w) × sum of path lengths + w × longest work, w = ``makespan_weight``.
    """

    name: str = "distance"
    makespan_weight: float = 0.5  # weighted only
    visit_cost: float = 0.0

    def __post_init__(self):
        if self.name not in OBJECTIVES:
            raise ValueError(f"objective: expected one of {OBJECTIVES}, got {self.name!r}")
        if not 0.0 <= self.makespan_weight <= 1.0:
            raise ValueError(f"makespan_weight: expected 0..1, got {self.makespan_weight}")
        if self.visit_cost < 0:
            raise ValueError(f"visit_cost: expected >= 0, got {self.visit_cost}")

    @property
    def weight(self) -> float:
        """Weight of the longest work (0: distance, 1: makespan)."""
        return {"distance": 0.0, "makespan": 1.0}.get(self.name, self.makespan_weight)

    def value(self, lengths, visits) -> float:
        """The objective of tours with these path lengths and numbers of visits."""
        lengths = np.asarray(lengths, dtype=np.float64)
        work = lengths + self.visit_cost * np.asarray(visits, dtype=np.float64)
        w = self.weight
        return float((1.0 - w) * lengths.sum() + w * (work.max() if len(work) else 0.0))


def better(value_change: float, length_change: float) -> bool:
    """Whether a change lowers the objective, or keeps it and shortens the distance."""
    return value_change < -EPS or (value_change <= EPS and length_change < -EPS)


@dataclass(frozen=True)
class Slot:
    """A place one robot must visit: a city, or one viewpoint of a station."""

    task: str
    side: str | None  # None for a city, "left" / "right" for a station viewpoint
    node: int  # row of the cost matrix

    @property
    def label(self) -> str:
        """``task`` or ``task/side``."""
        return self.task if self.side is None else f"{self.task}/{self.side}"


@dataclass
class Account:
    """A robot's books."""

    revenue: float = 0.0
    payments: float = 0.0  # net paid to other robots in deals

    def as_dict(self, cost: float) -> dict:
        """Revenue, cost and profit of the robot."""
        return {
            "revenue": self.revenue - self.payments,
            "cost": cost,
            "profit": self.revenue - self.payments - cost,
        }


@dataclass
class Market:
    """Tours of ``robots`` over ``slots`` priced by the cost matrix ``D``.

    ``D[robot_node[r], slot.node]`` is the cost from robot r's position to a slot.
    """

    D: np.ndarray
    robots: list[str]
    robot_node: list[int]
    slots: list[Slot] = field(default_factory=list)
    tours: dict[str, list[int]] = field(default_factory=dict)
    accounts: dict[str, Account] = field(default_factory=dict)
    log: list[dict] = field(default_factory=list)
    time: float = 0.0
    alive: set[str] = field(default_factory=set)
    kinds: set[str] = field(default_factory=lambda: {"single", "swap", "bundle"})
    objective: Objective = field(default_factory=Objective)
    _work_cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        for r in self.robots:
            self.tours.setdefault(r, [])
            self.accounts.setdefault(r, Account())
        if not self.alive:
            self.alive = set(self.robots)

    # ------------------------------------------------------------ costs

    def _start(self, r: str) -> int:
        return self.robot_node[self.robots.index(r)]

    def path_cost(self, r: str, tour: list[int]) -> float:
        """Cost of robot r's open path through the slots ``tour``."""
        if not tour:
            return 0.0
        nodes = [self._start(r)] + [self.slots[s].node for s in tour]
        return float(self.D[nodes[:-1], nodes[1:]].sum())

    def cost(self, r: str) -> float:
        """Cost of robot r's current tour."""
        return self.path_cost(r, self.tours[r])

    def team_cost(self) -> float:
        """Sum of the tour costs."""
        return sum(self.cost(r) for r in self.robots)

    def work(self, r: str, tour: list[int] | None = None) -> float:
        """Robot r's path length plus its visits' `Objective.visit_cost`."""
        tour = self.tours[r] if tour is None else tour
        return self.path_cost(r, tour) + self.objective.visit_cost * len(tour)

    def team_value(self) -> float:
        """The objective of the current tours (the team cost, under distance)."""
        w = self.objective.weight
        if w == 0.0:
            return self.team_cost()
        return (1.0 - w) * self.team_cost() + w * self._longest({})

    def _current_work(self, r: str) -> float:
        """Robot r's work on its current tour, remembered while tour, start and costs stay."""
        key = (tuple(self.tours[r]), self._start(r))
        hit = self._work_cache.get(r)
        if hit is None or hit[0] != key or hit[1] is not self.D:
            hit = (key, self.D, self.work(r))
            self._work_cache[r] = hit
        return hit[2]

    def _longest(self, replaced: dict[str, list[int]]) -> float:
        return max(
            self.work(r, replaced[r]) if r in replaced else self._current_work(r)
            for r in self.robots
        )

    def value_change(
        self,
        length_change: float,
        after: dict[str, list[int]],
        before: dict[str, list[int]] | None = None,
    ) -> float:
        """Change of the objective when the tours ``before`` become ``after``.

        ``before`` and ``after`` replace some robots' current tours; ``length_change``
        is the change of their summed path length, which the caller has at hand.
        Under the distance objective it is the answer, exactly.
        """
        w = self.objective.weight
        if w == 0.0:
            return length_change
        before = before or {}
        longest = self._longest({**before, **after}) - self._longest(before)
        return (1.0 - w) * length_change + w * longest

    def may_hold(self, r: str, s: int, tour: list[int] | None = None) -> bool:
        """Whether robot r may take slot s: alive, and not holding the station's other viewpoint."""
        if r not in self.alive:
            return False
        tour = self.tours[r] if tour is None else tour
        slot = self.slots[s]
        if slot.side is None:
            return True
        return not any(self.slots[o].task == slot.task for o in tour)

    def insertion(self, r: str, segment: list[int], tour: list[int] | None = None):
        """Cheapest insertion of a segment of slots (either direction) into r's tour.

        Returns:
            (marginal cost, new tour).
        """
        tour = self.tours[r] if tour is None else tour
        start = self._start(r)
        nodes = [start] + [self.slots[s].node for s in tour]
        best = (np.inf, None)
        for seg in (segment, segment[::-1]) if len(segment) > 1 else (segment,):
            seg_nodes = [self.slots[s].node for s in seg]
            inner = float(self.D[seg_nodes[:-1], seg_nodes[1:]].sum()) if len(seg) > 1 else 0.0
            for i in range(len(tour) + 1):
                prev = nodes[i]
                delta = self.D[prev, seg_nodes[0]] + inner
                if i < len(tour):
                    nxt = nodes[i + 1]
                    if not np.isfinite(self.D[prev, nxt]):
                        continue  # a leg no route drives (the mission drops its task)
                    delta += self.D[seg_nodes[-1], nxt] - self.D[prev, nxt]
                if delta < best[0] - EPS:
                    best = (float(delta), tour[:i] + list(seg) + tour[i:])
        return best

    def improve(self, r: str, tour: list[int] | None = None) -> list[int]:
        """Re-sequence a tour with or-opt (segments of 1-3 slots, either way) and 2-opt."""
        tour = list(self.tours[r] if tour is None else tour)
        best = self.path_cost(r, tour)
        improved = True
        while improved:
            improved = False
            n = len(tour)
            for i in range(n):  # 2-opt: reverse tour[i:j]
                for j in range(i + 2, n + 1):
                    cand = tour[:i] + tour[i:j][::-1] + tour[j:]
                    c = self.path_cost(r, cand)
                    if c < best - EPS:
                        tour, best, improved = cand, c, True
            for length in (1, 2, 3):  # or-opt: move a segment elsewhere
                for i in range(len(tour) - length + 1):
                    seg, rest = tour[i : i + length], tour[:i] + tour[i + length :]
                    c_rest = self.path_cost(r, rest)
                    delta, cand = self.insertion(r, seg, rest)
                    if cand is not None and c_rest + delta < best - EPS:
                        tour, best, improved = cand, c_rest + delta, True
        return tour

    # ------------------------------------------------------------ executive

    def _record(self, kind: str, **fields) -> None:
        self.log.append({"t": self.time, "kind": kind, **fields})

    def award(self, task_slots: list[int]) -> bool:
        """The executive's greedy award of one task (one slot, or a station's two)."""
        label = self.slots[task_slots[0]].task
        alive = [r for r in self.robots if r in self.alive]
        if len(task_slots) == 1:
            s = task_slots[0]
            bids = {}
            for r in alive:
                if not self.may_hold(r, s):
                    continue
                c, tour = self.insertion(r, [s])
                if np.isfinite(c):
                    bids[r] = (self.value_change(c, {r: tour}), c, tour)
                    self._record("bid", task=label, robot=r, price=bids[r][0])
            if not bids:
                self._record("unassigned", task=label, reason="no robot can reach it")
                return False
            r = min(bids, key=lambda k: (bids[k][0], bids[k][1], k))
            self.tours[r] = self.improve(r, bids[r][2])
            self.accounts[r].revenue += bids[r][0]
            self._record("award", task=label, robot=r, price=bids[r][0])
            return True
        left, right = task_slots
        single = {}  # (robot, slot) -> (objective change, length change, tour)
        for r in alive:
            for s in (left, right):
                c, tour = self.insertion(r, [s])
                single[r, s] = (self.value_change(c, {r: tour}) if np.isfinite(c) else c, c, tour)
                if np.isfinite(c):
                    self._record("bid", task=self.slots[s].label, robot=r, price=single[r, s][0])
        pairs = []
        for a in alive:
            for b in alive:
                (_, ca, ta), (_, cb, tb) = single[a, left], single[b, right]
                if a != b and np.isfinite(ca) and np.isfinite(cb):
                    pairs.append((self.value_change(ca + cb, {a: ta, b: tb}), ca + cb, a, b))
        if not pairs:
            self._record("unassigned", task=label, reason="no two robots can reach both viewpoints")
            return False
        joint, _, a, b = min(pairs)
        prices = {a: single[a, left][0], b: single[b, right][0]}
        if self.objective.weight > 0.0:  # the pair's price is not the sum of its bids
            prices[b] = joint - prices[a]
        for r, s in ((a, left), (b, right)):
            self.tours[r] = self.improve(r, single[r, s][2])
            self.accounts[r].revenue += prices[r]
            self._record("award", task=self.slots[s].label, robot=r, price=prices[r])
        return True

    # ------------------------------------------------------------ trading

    def _best_sale(self, seller: str, segment: list[int]):
        """The seller's saving and the lowest bid for a segment of its tour.

        Returns:
            (saving, length saving, rest of the seller's tour,
            None or (buyer, bid, length bid, buyer's tour)), all in objective units
            but the length ones.
        """
        rest = [s for s in self.tours[seller] if s not in segment]
        length_saving = self.cost(seller) - self.path_cost(seller, rest)
        saving = -self.value_change(-length_saving, {seller: rest})
        best = None
        for buyer in self.robots:
            if buyer == seller or not all(self.may_hold(buyer, s) for s in segment):
                continue
            c, tour = self.insertion(buyer, segment)
            if not np.isfinite(c):
                continue
            bid = self.value_change(c, {buyer: tour}, before={seller: rest})
            if best is None or (bid, c) < (best[1], best[2]):
                best = (buyer, bid, c, tour)
        return saving, length_saving, rest, best

    def _sell(self, seller: str, segment: list[int], kind: str) -> bool:
        saving, length_saving, rest, best = self._best_sale(seller, segment)
        labels = [self.slots[s].label for s in segment]
        if best is None:
            return False
        buyer, c, length_c, tour = best
        # the bid below the reserve, or level with it and shorter (under distance the
        # second holds only with the first)
        if not (c < saving - EPS or (c <= saving + EPS and length_c < length_saving - EPS)):
            return False
        self._record("offer", deal=kind, seller=seller, tasks=labels, reserve=saving)
        self._record("bid", deal=kind, robot=buyer, tasks=labels, price=c)
        price = 0.5 * (c + saving)
        self.tours[seller] = self.improve(seller, rest)
        self.tours[buyer] = self.improve(buyer, tour)
        self.accounts[seller].payments += price
        self.accounts[buyer].payments -= price
        self._record(
            "deal",
            deal=kind,
            seller=seller,
            buyer=buyer,
            tasks=labels,
            price=price,
            seller_saving=saving,
            buyer_cost=c,
        )
        return True

    def _swap(self, a: str, b: str) -> bool:
        cost_a, cost_b = self.cost(a), self.cost(b)
        best = None
        for sa in self.tours[a]:
            rest_a = [s for s in self.tours[a] if s != sa]
            for sb in self.tours[b]:
                rest_b = [s for s in self.tours[b] if s != sb]
                if not (self.may_hold(a, sb, rest_a) and self.may_hold(b, sa, rest_b)):
                    continue
                ca, ta = self.insertion(a, [sb], rest_a)
                cb, tb = self.insertion(b, [sa], rest_b)
                new_a, new_b = self.path_cost(a, rest_a) + ca, self.path_cost(b, rest_b) + cb
                length_gain = cost_a + cost_b - new_a - new_b
                gain = -self.value_change(-length_gain, {a: ta, b: tb})
                if better(-gain, -length_gain) and (
                    best is None or (gain, length_gain) > (best[0], best[1])
                ):
                    gain_a = -self.value_change(new_a - cost_a, {a: ta})
                    # a's change first, then b's: the two shares add up to the gain
                    gain_b = cost_b - new_b if self.objective.weight == 0.0 else gain - gain_a
                    best = (gain, length_gain, sa, sb, ta, tb, gain_a, gain_b)
        if best is None:
            return False
        gain, _, sa, sb, ta, tb, gain_a, gain_b = best
        payment = 0.5 * (gain_a - gain_b)  # a pays b this much; both then gain gain / 2
        self.tours[a], self.tours[b] = self.improve(a, ta), self.improve(b, tb)
        self.accounts[a].payments += payment
        self.accounts[b].payments -= payment
        self._record(
            "deal",
            deal="swap",
            seller=a,
            buyer=b,
            tasks=[self.slots[sa].label, self.slots[sb].label],
            price=payment,
            gain=gain,
        )
        return True

    def trade(self, max_rounds: int = 100) -> int:
        """Peer-to-peer trading until no mutually profitable deal is left.

        Returns:
            The number of deals closed.
        """
        deals = 0
        for _round in range(max_rounds):
            closed = 0
            for seller in self.robots:
                if "single" in self.kinds:
                    for s in list(self.tours[seller]):
                        if s in self.tours[seller]:
                            closed += self._sell(seller, [s], "single")
                if "bundle" in self.kinds:
                    i = 0
                    while i + 1 < len(self.tours[seller]):
                        closed += self._sell(seller, self.tours[seller][i : i + 2], "bundle")
                        i += 1
            if "swap" in self.kinds:
                for i, a in enumerate(self.robots):
                    for b in self.robots[i + 1 :]:
                        if a in self.alive and b in self.alive:
                            closed += self._swap(a, b)
            deals += closed
            if not closed:
                break
        return deals

    # ------------------------------------------------------------ results

    def tour_labels(self) -> dict[str, list[str]]:
        """Tours as slot labels."""
        return {r: [self.slots[s].label for s in self.tours[r]] for r in self.robots}

    def accounts_dict(self, spent: dict[str, float] | None = None) -> dict[str, dict]:
        """Per robot: revenue, cost, profit.

        Args:
            spent: per robot, what it has paid to drive already (a mission that ran:
                the distance travelled, its tour now empty). None: the cost of the
                tours as planned, for a market that has not moved.
        """
        if spent is None:
            return {r: self.accounts[r].as_dict(self.cost(r)) for r in self.robots}
        return {r: self.accounts[r].as_dict(spent[r] + self.cost(r)) for r in self.robots}


def city_market(D: np.ndarray, robots: list[str], tasks: list[str]) -> Market:
    """A market over single-robot tasks: robots are nodes 0..R-1, task i is node R + i."""
    n = len(robots)
    slots = [Slot(t, None, n + i) for i, t in enumerate(tasks)]
    return Market(D=D, robots=list(robots), robot_node=list(range(n)), slots=slots)


def solve(market: Market, trade: bool = True) -> dict:
    """Greedy awards in task order, then trading.

    Returns:
        The team objective after the awards (``greedy``) and after trading
        (``market``), and the number of deals.
    """
    by_task: dict[str, list[int]] = {}
    for i, s in enumerate(market.slots):
        by_task.setdefault(s.task, []).append(i)
    for slots in by_task.values():
        market.award(slots)
    greedy = market.team_value()
    deals = market.trade() if trade else 0
    return {"greedy": greedy, "market": market.team_value(), "deals": deals}
