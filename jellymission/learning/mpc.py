"""The `mpc` controller: the heading rule improved by rollout through the learned period map.

At each period's choice (quarter 0) every plan of the next `free` periods' strokes is rolled out
through the period map, each followed by the heading rule for the rest of `horizon` periods, and the
first stroke of the plan that keeps the pilot nearest (the sum of its distances at the period ends)
is swum. The rule's own plan is one of the candidates, so in the map's world the controller never
does worse than the rule by that measure (rollout policy improvement, Bertsekas); what it buys is
foresight of the turn the fluid keeps going, which the rule approximates with theta - n Omega and
the offline critics did not learn. In quarters 1-3 it holds the period's stroke: there the choice
does not move the bell (no load in quarter 2, regulation in 1 and 3).

The map sees neither walls nor obstacles: the pilot keeps the swimmer off them, as it does for the
rule. The pilot moves on as the swimmer swims, so the plan is remade at every choice.
"""

from __future__ import annotations

import itertools
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..planning.heading import LOOKAHEAD, THRESHOLD_DEG, WINDOW, _turn
from ..swimmer.state import COL, _wrap, axis_angle
from .period_map import PeriodMap, features, history, load, periods


@dataclass(frozen=True)
class Search:
    horizon: int = 24  # periods rolled out: long enough to turn round (a U-turn takes some 24 T) and reach the pilot
    free: int = 2  # periods whose strokes are searched exhaustively (4^free plans); the rule after
    # A plan's cost: "arrival", the number of periods before it comes within `reach` of the pilot, plus,
    # for one that does not within the horizon, its last distance over the A0 speed (0.476 d0/T: 0.0476
    # a period); "distance", the sum of its distances to the pilot at the period ends, over that speed.
    objective: str = "arrival"
    reach: float = 0.1
    speed: float = 0.0476
    margin: float = 0.0  # domain units x periods a plan must beat the rule's own by to be taken
    threshold_deg: float = THRESHOLD_DEG  # the rule's, in the plans' tails and as the fallback
    lookahead: float = LOOKAHEAD

    def __post_init__(self) -> None:
        if not (1 <= self.horizon <= 40 and 0 <= self.free <= min(self.horizon, 5)):
            raise ConfigError(f"policy.search: need 1 <= horizon <= 40 and 0 <= free <= min(horizon, 5), "
                              f"got horizon {self.horizon}, free {self.free}")
        if self.objective not in ("arrival", "distance"):
            raise ConfigError(f"policy.search.objective: must be arrival or distance, got {self.objective!r}")


class MPCController:
    def __init__(self, model: PeriodMap, search: Search = Search(), name: str = "mpc"):
        self.model, self.search, self.name = model, search, name
        self.plans = np.array(list(itertools.product(range(4), repeat=search.free)), dtype=int).reshape(4 ** search.free, search.free)

    def reset(self) -> None:
        """Nothing to clear: every choice is planned from the rows alone."""

    def act(self, rows: np.ndarray, target: np.ndarray) -> int:
        rows = np.asarray(rows, dtype=float)
        quarter = int(rows[-1, COL["quarter"]] + 1) % 4  # of the decision to make
        if quarter != 0:
            return int(rows[-quarter, COL["action"]])
        table = periods(rows)
        motion, past = history(table, len(table), self.model.config.history)
        centre = rows[-1, [COL["centre_x"], COL["centre_y"]]]
        return self.choose(motion, past, float(axis_angle(rows[-1:])[0]), centre, np.asarray(target, float))

    def choose(self, motion: np.ndarray, past: np.ndarray, psi: float, centre: np.ndarray, target: np.ndarray) -> int:
        """The first stroke of the best plan from a period end: past motion and strokes (history()), the axis
        angle and the centre."""
        plans = np.vstack([np.full((1, self.search.free), -1), self.plans])  # row 0: the rule throughout
        cost, first = self.rollout(motion, past, psi, centre, target, plans)
        best = int(np.argmin(cost[1:])) + 1
        return int(first[best] if cost[best] < cost[0] - self.search.margin else first[0])

    def rollout(self, motion, past, psi, centre, target, plans) -> tuple[np.ndarray, np.ndarray]:
        """Cost (sum of pilot distances at the period ends) and first stroke of each plan; -1 in a plan
        means the rule's stroke."""
        n = len(plans)
        motion = np.repeat(motion[None], n, axis=0)
        past = np.repeat(np.asarray(past, int)[None], n, axis=0)
        angle = np.full(n, psi)
        position = np.repeat(centre[None], n, axis=0)
        cost = np.zeros(n)
        arrived = np.zeros(n, dtype=bool)
        first = None
        for k in range(self.search.horizon):
            to = target - position
            # the rule's predicted error: Omega over the last period is its turn over four decisions
            error = _wrap(np.arctan2(to[:, 1], to[:, 0]) - angle) - self.search.lookahead * motion[:, -1, 0] / WINDOW
            action = _turn(error, self.search.threshold_deg)
            if k < plans.shape[1]:
                action = np.where(plans[:, k] >= 0, plans[:, k], action)
            if first is None:
                first = action.copy()
            step = self.model.predict(features(motion, np.column_stack([past, action])))
            c, s = np.cos(angle), np.sin(angle)
            position = position + step[:, 1:2] * np.column_stack([c, s]) + step[:, 2:3] * np.column_stack([-s, c])
            angle = angle + step[:, 0]
            motion = np.concatenate([motion[:, 1:], step[:, None]], axis=1)
            past = np.column_stack([past[:, 1:], action])
            distance = np.hypot(*(target - position).T)
            if self.search.objective == "distance":
                cost += distance / self.search.speed
            else:
                cost += ~arrived
                arrived |= distance <= self.search.reach
        if self.search.objective == "arrival":
            cost += np.where(arrived, 0.0, distance / self.search.speed)
        return cost, first


def load_mpc(path: str | Path, name: str | None = None) -> MPCController:
    model, search = load(path)
    return MPCController(model, Search(**search), name or Path(path).stem)


def save_mpc(path: str | Path, model: PeriodMap, search: Search = Search()) -> Path:
    return model.save(path, asdict(search))

