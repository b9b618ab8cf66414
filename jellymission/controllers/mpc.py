"""The `mpc` controller: the heading rule improved by rollout through the learned period map.

At each period's choice (quarter 0) every plan of the next `free` periods' strokes is rolled out
through the period map, each followed by the heading rule for the rest of `horizon` periods, and the
first stroke of the cheapest plan is swum. The rule's own plan is one of the candidates, so in the
map's world the controller never does worse than the rule by the cost it minimises (rollout policy
improvement, Bertsekas). What it buys is foresight of the turn the fluid keeps going, which the rule
approximates with theta - n Omega and the offline critics did not learn. In quarters 1-3 it holds
the period's stroke: there the choice does not move the bell (no load in quarter 2, regulation in
1 and 3).

The cost: how far along the planner's path the plan gets, summed over its period ends, less `corridor`
times its distance from the path; the rule in the plans' tails steers to the path point `pilot_radius`
ahead, as the navigator's pilot moves on. Leaving the path is what the corridor prices, and coming
within `berth` of what the swimmer has seen is priced `shy` times the shortfall.
Costs on the pilot alone (the periods to reach it, the summed distance to it) lost to this one on the
tuning layouts: they cannot tell a near pilot abeam, a corner to round, from a point to reach
(docs/history.md).

The shipped map sees neither walls nor obstacles: the path, replanned at every decision, keeps the
swimmer off them, as the pilot does for the rule. A map fitted with walls is told, for each plan's
bell at each period's start, the nearest seen boundary point (Decision.nearest); on the tuning split
that made the rollouts better near walls but the controller no faster (docs/history.md, "A period
map that reads the wall").
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..files import read_format
from ..scales import D0
from ..swimmer.actions import Action
from ..swimmer.state import COL, _wrap, axis_angle
from .base import Controller
from .heading import WINDOW, turn
from .period_map import FORMAT, PeriodMap, features, from_payload, history, periods, wall_features
from .polyline import Polyline, gap_to_segment
from .settings import Search


class MPCController(Controller):
    follows_path = True

    def __init__(self, model: PeriodMap, search: Search = Search(), name: str = "mpc", base=None):
        self.model, self.search, self.name = model, search, name
        self.berth_to_boundary = search.berth_to_boundary  # then the episode hands it the wall's distance
        # base: a route policy whose strokes fill the plans' tails in place of the rule (None: the rule)
        self.base = base
        self.plans = np.array(list(itertools.product(range(4), repeat=search.free)), dtype=int).reshape(
            4 ** search.free, search.free)

    def act(self, rows: np.ndarray, target: np.ndarray, path: np.ndarray | None = None, clearance=None,
            nearest=None) -> int:
        rows = np.asarray(rows, dtype=float)
        quarter = int(rows[-1, COL["quarter"]] + 1) % 4  # of the decision to make
        if quarter != 0:
            return int(rows[-quarter, COL["action"]])
        table = periods(rows)
        motion, past = history(table, len(table), self.model.config.history)
        centre = rows[-1, [COL["centre_x"], COL["centre_y"]]]
        return self.choose(motion, past, float(axis_angle(rows[-1:])[0]), centre, np.asarray(target, float), path,
                           clearance, nearest)

    def choose(self, motion: np.ndarray, past: np.ndarray, psi: float, centre: np.ndarray, target: np.ndarray,
               path: np.ndarray | None = None, clearance=None, nearest=None) -> int:
        """The first stroke of the best plan from a period end: past motion and strokes (history()), the axis
        angle, the centre, the pilot, the planner's path, the distance to what has been seen and the
        nearest seen boundary point (functions of points, or None)."""
        return int(self.choose_many(motion[None], np.asarray(past)[None], np.array([psi]), centre[None],
                                    target[None], path, clearance, nearest)[0])

    def choose_many(self, motion: np.ndarray, past: np.ndarray, psi: np.ndarray, centre: np.ndarray,
                    target: np.ndarray, path: np.ndarray | None = None, clearance=None, nearest=None,
                    along: np.ndarray | None = None) -> np.ndarray:
        """choose() for B bells on one path at once (motion (B, H, 3), past (B, H), psi (B,), centre and
        pilot (B, 2)): their first strokes (B,). One batch through the map, for labelling many states;
        `along`: the bells' arc lengths on a path that does not start at them (the model world's courses)."""
        plans = np.vstack([np.full((1, self.search.free), -1), self.plans])  # row 0: the rule throughout
        cost, first = self.rollout(motion, past, psi, centre, target, plans, path, clearance, nearest, along)
        # A massless bell at rest stays at rest under A3. From rest, a plan that drifts a period and then turns
        # is priced from every period as it was from the one before, and near a wall (where turning now is
        # priced by the berth) it won for ever: the explore family's tuning cave 10000 drifted 65 T at its
        # start, its pilot behind it. The rule, row 0, never drifts. `rest` says how slow is at rest.
        resting = np.hypot(motion[:, -1, 1], motion[:, -1, 2]) < self.search.rest
        cost = np.where(resting[:, None] & (first == int(Action.DRIFT)), np.inf, cost)
        best = np.argmin(cost[:, 1:], axis=1) + 1
        rows = np.arange(len(cost))
        take = cost[rows, best] < cost[:, 0] - self.search.margin
        return np.where(take, first[rows, best], first[:, 0]).astype(int)

    def rollout(self, motion, past, psi, centre, target, plans, path=None, clearance=None,
                nearest=None, along=None) -> tuple[np.ndarray, np.ndarray]:
        """Cost and first stroke (B, P) of each of P plans from each of B starts (motion (B, H, 3), past (B, H),
        psi (B,), centre and pilot (B, 2)); -1 in a plan means the rule's stroke. A map with walls is told
        the nearest seen boundary point at each period's start (none: open water)."""
        search = self.search
        centre, target = np.asarray(centre, float), np.asarray(target, float)
        if path is None or len(path) < 2:
            # no path (a caller that gives only the pilot, or one cell): the line to it, one bell's only
            if len(centre) > 1:
                raise ValueError("rollout: bells without a path have one line each; roll them out one at a time")
            path = np.array([centre[0], target[0]])
        bells, p = len(centre), len(plans)
        n = bells * p  # row b * P + j: plan j from start b
        plans = np.tile(plans, (bells, 1))
        motion = np.repeat(np.asarray(motion, float), p, axis=0)
        past = np.repeat(np.asarray(past, int), p, axis=0)
        angle = np.repeat(np.asarray(psi, float), p)
        position = np.repeat(centre, p, axis=0)
        goal = np.repeat(target, p, axis=0)
        cost = np.zeros(n)
        arrived = np.zeros(n, dtype=bool)
        route = Polyline(path)
        # a mission's path starts at the bell, so its projection is sought near the start only
        along = np.repeat(route.project(centre, high=2 * D0)[0] if along is None else np.asarray(along, float), p)
        first = None
        for k in range(search.horizon):
            if self.base is None:
                to = goal - position
                # the rule's predicted error: Omega over the last period is its turn over four decisions
                error = _wrap(np.arctan2(to[:, 1], to[:, 0]) - angle) - search.lookahead * motion[:, -1, 0] / WINDOW
                action = turn(error, search.threshold_deg)
            else:
                action = self.base.strokes_on(motion, past, angle, position, along, route, clearance)
            if k < plans.shape[1]:
                action = np.where(plans[:, k] >= 0, plans[:, k], action)
            if first is None:
                first = action.copy()
            wall = wall_features(position, angle, nearest, self.model.config.sectors) if self.model.walls else None
            step = self.model.predict(features(motion, np.column_stack([past, action]), wall))
            c, s = np.cos(angle), np.sin(angle)
            before = position
            position = position + step[:, 1:2] * np.column_stack([c, s]) + step[:, 2:3] * np.column_stack([-s, c])
            angle = angle + step[:, 0]
            motion = np.concatenate([motion[:, 1:], step[:, None]], axis=1)
            past = np.column_stack([past[:, 1:], action])
            # the projection moves on by no more than the plan swam: off the path, the nearest point of a
            # window ahead is no progress
            travel = np.hypot(step[:, 1], step[:, 2])
            ahead, off = route.project(position, along - D0, along + travel)
            along = np.minimum(ahead, along + travel)
            # passing within reach of the path's end during the period is arrival (the navigator checks every
            # decision, four a period): full marks from then on, and where the plan would swim after it
            # (past the target, out to the box edge) is not priced
            pricing = ~arrived
            arrived |= gap_to_segment(route.points[-1], before, position) <= search.reach
            cost -= np.where(arrived, route.start[-1], along - search.corridor * off)
            if clearance is not None:
                cost += np.where(pricing, search.shy * np.maximum(search.berth - clearance(position), 0.0), 0.0)
            goal = route.at(along + search.pilot_radius)
        return cost.reshape(bells, p), first.reshape(bells, p)


def load_mpc(path: str | Path, name: str | None = None) -> MPCController:
    return mpc_from_payload(read_format(Path(path), FORMAT, "period-map"), path, name or Path(path).stem)


def mpc_from_payload(payload: dict, where: str | Path, name: str = "mpc") -> MPCController:
    """The mpc controller a map payload holds (a map file's, or the one a route policy hands over to);
    `where` names it in the error a bad search record gives."""
    model, search = from_payload(payload)
    try:
        settings = Search.from_record(search, "search")
    except ConfigError as e:
        raise ConfigError(f"policy: {where}: {e}") from None
    return MPCController(model, settings, name)


def save_mpc(path: str | Path, model: PeriodMap, search: Search = Search()) -> Path:
    return model.save(path, search.model_dump())
