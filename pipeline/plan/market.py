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
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

EPS = 1e-9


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
                    bids[r] = (c, tour)
                    self._record("bid", task=label, robot=r, price=c)
            if not bids:
                self._record("unassigned", task=label, reason="no robot can reach it")
                return False
            r = min(bids, key=lambda k: (bids[k][0], k))
            self.tours[r] = self.improve(r, bids[r][1])
            self.accounts[r].revenue += bids[r][0]
            self._record("award", task=label, robot=r, price=bids[r][0])
            return True
        left, right = task_slots
        single = {}
        for r in alive:
            for s in (left, right):
                c, tour = self.insertion(r, [s])
                single[r, s] = (c, tour)
                if np.isfinite(c):
                    self._record("bid", task=self.slots[s].label, robot=r, price=c)
        pairs = [
            (single[a, left][0] + single[b, right][0], a, b)
            for a in alive
            for b in alive
            if a != b and np.isfinite(single[a, left][0]) and np.isfinite(single[b, right][0])
        ]
        if not pairs:
            self._record("unassigned", task=label, reason="no two robots can reach both viewpoints")
            return False
        _, a, b = min(pairs)
        for r, s in ((a, left), (b, right)):
            self.tours[r] = self.improve(r, single[r, s][1])
            self.accounts[r].revenue += single[r, s][0]
            self._record("award", task=self.slots[s].label, robot=r, price=single[r, s][0])
        return True

    # ------------------------------------------------------------ trading

    def _saving(self, r: str, remove: list[int]) -> tuple[float, list[int]]:
        rest = [s for s in self.tours[r] if s not in remove]
        return self.cost(r) - self.path_cost(r, rest), rest

    def _best_sale(self, seller: str, segment: list[int]):
        saving, rest = self._saving(seller, segment)
        best = None
        for buyer in self.robots:
            if buyer == seller or not all(self.may_hold(buyer, s) for s in segment):
                continue
            c, tour = self.insertion(buyer, segment)
            if np.isfinite(c) and (best is None or c < best[1]):
                best = (buyer, c, tour)
        return saving, rest, best

    def _sell(self, seller: str, segment: list[int], kind: str) -> bool:
        saving, rest, best = self._best_sale(seller, segment)
        labels = [self.slots[s].label for s in segment]
        if best is None or best[1] >= saving - EPS:
            return False
        buyer, c, tour = best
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
        base = self.cost(a) + self.cost(b)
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
                gain = base - new_a - new_b
                if gain > EPS and (best is None or gain > best[0]):
                    best = (gain, sa, sb, ta, tb, self.cost(a) - new_a, self.cost(b) - new_b)
        if best is None:
            return False
        gain, sa, sb, ta, tb, gain_a, gain_b = best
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
    """Greedy awards in task order, then trading. Returns costs before and after."""
    by_task: dict[str, list[int]] = {}
    for i, s in enumerate(market.slots):
        by_task.setdefault(s.task, []).append(i)
    for slots in by_task.values():
        market.award(slots)
    greedy = market.team_cost()
    deals = market.trade() if trade else 0
    return {"greedy": greedy, "market": market.team_cost(), "deals": deals}
