"""The `route` state and the policy that acts on it: one stroke a period, from the bell's recent periods
and the planner's route ahead, both in the bell's own frame.

What it sees is what `mpc` reads, laid out for a network: the last `history` periods of motion (turn,
forward and sideways travel) and strokes, as the period map reads them; six points of the route ahead
of the bell's projection on it (0.5 to 6 d0 along), the length left to the route's end; and the
clearance (distance to what has been seen, or the box edge) at the centre and at six probes 1 and 2 d0
ahead, ahead-left and ahead-right. Lengths are in d0, clearances capped at 3 d0 and the length left at
8 d0, so that a state means the same in any box. It decides at quarter 0 and holds the stroke for the
rest of the period, as mpc does (only the choice at quarter 0 moves the bell).

The prior. The state holds what the heading rule needs to follow the route as mpc's rollouts do: the
route point 4 d0 ahead (its angle theta off the axis) and the last period's turn (Omega per decision
is a quarter of it), so `rule` reads the rule's stroke from the state itself. A policy trained with
the prior (sac.py, "Prior") acts on log pi0(rule) + net(s): it starts as that rule and leaves it
where its critics rank another stroke higher. The prior may instead be another route policy's greedy
stroke (learning/distil.py fits one to mpc's choices), kept inside the file.

The search on top. A file may carry an mpc controller: then mpc's search picks the stroke, with this
network's greedy strokes in its plans' tails in place of the heading rule, and the network's own plan one of
the candidates (rollout policy improvement with the network as the base policy: in the map's world it does no
worse than the network by mpc's cost). The network was trained to follow a route, not to stop on its end: on
a final approach it turned too little, passed the target 1.1-1.2 d0 off and swam on (docs/results.md, "The
near pass"); mpc's cost prices the arrival, every plan that passes within reach of the route's end having
arrived. With `within` the search acts only on a route to the target or home no longer than that, and the
network steers alone elsewhere: everywhere, the search took mpc's faults into caves (route-arrive is 6 d0).

learning/dyna.py trains it in the period map's world; a file of this format is a controller.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch

from ..files import read_format, write_torch
from ..scales import D0
from ..swimmer.actions import MIRROR, N_ACTIONS
from ..swimmer.state import COL, axis_angle
from .base import Controller
from .heading import LOOKAHEAD, THRESHOLD_DEG, WINDOW, turn
from .mpc import mpc_from_payload
from .networks import mlp, prior_logits
from .period_map import history, periods
from .polyline import Polyline

FORMAT = "jellymission-route-policy/1"
AHEAD = np.array([0.5, 1.0, 2.0, 3.0, 4.0, 6.0]) * D0  # route points, arc length past the projection
PROBES = np.array([(r * np.cos(a), r * np.sin(a)) for r in (D0, 2 * D0) for a in np.radians([0.0, 60.0, -60.0])])
CLEARANCE_CAP, LEFT_CAP = 3 * D0, 8 * D0
_MIRROR_PROBES = np.array([0, 2, 1, 3, 5, 4])  # each radius's probes ahead, at +60 and at -60 degrees


def state_size(length: int) -> int:
    return 3 * length + N_ACTIONS * length + 2 * len(AHEAD) + 1 + 1 + len(PROBES)


def history_length(size: int) -> int:
    """The `history` of a state of `size` (the inverse of state_size)."""
    return (size - state_size(0)) // (3 + N_ACTIONS)


def route_states(motion: np.ndarray, past: np.ndarray, psi: np.ndarray, centre: np.ndarray, along: np.ndarray,
                 route: Polyline, clearance) -> np.ndarray:
    """(n, state_size) states: motion (n, H, 3) and past strokes (n, H) as period_map.history gives them,
    axis angles (n,), centres (n, 2), their arc lengths on `route`, and `clearance` (points (m, 2) ->
    distances (m,), None: nothing near)."""
    n = len(centre)
    c, s = np.cos(psi), np.sin(psi)

    def body(v):  # world vectors (n, k, 2) into the bell's frame, in d0
        return np.stack([v[..., 0] * c[:, None] + v[..., 1] * s[:, None],
                         -v[..., 0] * s[:, None] + v[..., 1] * c[:, None]], axis=-1) / D0

    ahead = route.at((along[:, None] + AHEAD[None]).ravel()).reshape(n, len(AHEAD), 2)
    points = body(ahead - centre[:, None]).reshape(n, -1)
    left = np.minimum(route.start[-1] - along, LEFT_CAP)[:, None] / D0
    probes = centre[:, None] + np.stack([PROBES[:, 0] * c[:, None] - PROBES[:, 1] * s[:, None],
                                         PROBES[:, 0] * s[:, None] + PROBES[:, 1] * c[:, None]], axis=-1)
    where = np.concatenate([centre[:, None], probes], axis=1).reshape(-1, 2)
    room = np.full(len(where), np.inf) if clearance is None else np.asarray(clearance(where), dtype=float)
    room = np.minimum(room, CLEARANCE_CAP).reshape(n, -1) / D0
    scaled = motion * np.array([1.0, 1.0 / D0, 1.0 / D0])
    strokes = np.eye(N_ACTIONS)[np.asarray(past, dtype=int)].reshape(n, -1)
    return np.concatenate([scaled.reshape(n, -1), strokes, points, left, room], axis=1)


def mirror_route_states(states: np.ndarray, length: int) -> np.ndarray:
    """Route states (n, state_size(length)) of the mirror-image bells: turns and sideways travel negated, the
    left and right strokes swapped, route points reflected across the axis, left and right probes swapped."""
    out = np.array(states, dtype=float, copy=True)
    out[:, :3 * length] *= np.tile([-1.0, 1.0, -1.0], length)
    strokes = slice(3 * length, (3 + N_ACTIONS) * length)
    out[:, strokes] = out[:, strokes].reshape(len(out), length, N_ACTIONS)[..., MIRROR].reshape(len(out), -1)
    points = (3 + N_ACTIONS) * length
    out[:, points + 1:points + 2 * len(AHEAD):2] *= -1.0
    room = points + 2 * len(AHEAD) + 1
    out[:, room + 1:] = out[:, room + 1:][:, _MIRROR_PROBES]
    return out


def rule(states: np.ndarray, length: int) -> np.ndarray:
    """The heading rule's stroke at each route state (n, state_size(length)): steer at the route point 4 d0
    ahead, damped by the last period's turn."""
    states = np.atleast_2d(states)
    x, y = (states[:, 3 * length + N_ACTIONS * length + 2 * 4 + k] for k in (0, 1))  # AHEAD[4] is 4 d0
    omega = states[:, 3 * (length - 1)] / WINDOW  # the last period's dpsi, per decision
    return turn(np.arctan2(y, x) - LOOKAHEAD * omega, THRESHOLD_DEG)


class RoutePolicy(Controller):
    """A trained route-state network as a controller: its greedy stroke at quarter 0, held until the next."""

    follows_path = True

    def __init__(self, payload: dict, name: str):
        self.name, self.meta = name, payload
        self.length = int(payload["history"])
        self.network = mlp(state_size(self.length), N_ACTIONS, int(payload["hidden"]))
        self.network.load_state_dict(payload["state_dict"])
        self.network.eval()
        self.mean, self.std = payload["mean"].numpy(), payload["std"].numpy()
        self.prior = payload.get("prior_epsilon")  # None: no prior
        inner = payload.get("prior_policy")  # the prior's strokes: that policy's greedy ones, else the rule's
        self.prior_policy = None if inner is None else RoutePolicy(inner, f"{name}-prior")
        over = payload.get("rollout")  # None: the network's greedy stroke; else mpc's search with it in the tails
        self.planner = None if over is None else mpc_from_payload(over["mpc"], name, f"{name}-rollout")
        self.within = None if over is None or over.get("within") is None else float(over["within"])
        if self.planner is not None:
            self.planner.base = self

    def steer(self, rows, decision) -> int:
        if self.planner is not None and self.searches(decision):
            return self.planner.steer(rows, decision)
        return super().steer(rows, decision)

    def searches(self, decision) -> bool:
        """Whether the search picks this decision's stroke: everywhere, or with `within` only on a trip's last
        stretch (a route to the target or home no longer than that)."""
        if self.within is None:
            return True
        route = decision.path if decision.route is None else decision.route
        left = Polyline(route).start[-1] if len(route) >= 2 else 0.0
        return decision.mode in ("target", "home") and left <= self.within

    def prior_strokes(self, states: np.ndarray) -> np.ndarray:
        """The prior's stroke at each raw route state (n, state_size)."""
        return rule(states, self.length) if self.prior_policy is None else self.prior_policy.strokes(states)

    def strokes(self, states: np.ndarray) -> np.ndarray:
        """The greedy stroke at each raw route state (n, state_size), as act() takes it."""
        return self.logits(np.atleast_2d(states)).argmax(-1).numpy()

    def strokes_on(self, motion, past, psi, centre, along, route: Polyline, clearance) -> np.ndarray:
        """The greedy strokes of bells (motion (n, H, 3), past (n, H), psi, centre, arc length on `route`)."""
        return self.strokes(route_states(motion, past, psi, centre, along, route, clearance))

    def state_at(self, rows: np.ndarray, target: np.ndarray, path: np.ndarray | None, clearance) -> np.ndarray:
        table = periods(rows)
        motion, past = history(table, len(table), self.length)
        centre = rows[-1, [COL["centre_x"], COL["centre_y"]]]
        route = Polyline(path if path is not None and len(path) >= 2 else np.array([centre, target]))
        along = route.project(centre[None], high=2 * D0)[0]
        return route_states(motion[None], past[None], axis_angle(rows[-1:]), centre[None], along, route, clearance)[0]

    def act(self, rows: np.ndarray, target: np.ndarray, path: np.ndarray | None = None, clearance=None,
            nearest=None) -> int:
        rows = np.asarray(rows, dtype=float)
        quarter = int(rows[-1, COL["quarter"]] + 1) % 4  # of the decision to make
        if quarter != 0:
            return int(rows[-quarter, COL["action"]])
        return int(torch.argmax(self.logits_at(self.state_at(rows, np.asarray(target, float), path, clearance))))

    def logits_at(self, state: np.ndarray) -> torch.Tensor:
        """The network's logits at a raw route state, with log pi0 of the prior's stroke under a prior."""
        return self.logits(state[None])[0]

    def logits(self, states: np.ndarray) -> torch.Tensor:
        with torch.no_grad():
            logits = self.network(torch.as_tensor((states - self.mean) / self.std, dtype=torch.float32))
        if self.prior is not None:
            logits = logits + prior_logits(self.prior_strokes(states), self.prior)
        return logits


def route_payload(network: torch.nn.Module, mean: np.ndarray, std: np.ndarray, hidden: int, length: int, card: dict,
                  prior_epsilon: float | None = None, critics: dict | None = None,
                  prior_policy: dict | None = None) -> dict:
    """What a route-policy file holds. `critics` ({"critic": state_dict, "target": state_dict}) go along so that
    `finetune` can go on training; `prior_policy` (another payload) gives the prior's strokes instead of the rule."""
    return {"format": FORMAT, "history": int(length), "hidden": int(hidden), "prior_epsilon": prior_epsilon,
            **{k: {n: v.detach().clone() for n, v in d.items()} for k, d in (critics or {}).items()},
            "mean": torch.as_tensor(np.asarray(mean), dtype=torch.float64),
            "std": torch.as_tensor(np.asarray(std), dtype=torch.float64),
            "state_dict": {k: v.detach().clone() for k, v in network.state_dict().items()}, "card": dict(card),
            **({} if prior_policy is None else {"prior_policy": prior_policy})}


def save_route_policy(path: str | Path, network: torch.nn.Module, mean: np.ndarray, std: np.ndarray, hidden: int,
                      length: int, card: dict, prior_epsilon: float | None = None, critics: dict | None = None,
                      prior_policy: dict | None = None) -> Path:
    return write_torch(path, route_payload(network, mean, std, hidden, length, card, prior_epsilon, critics,
                                           prior_policy))


def with_rollout(payload: dict, mpc_payload: dict, within: float | None = None) -> dict:
    """A route policy's payload whose stroke is chosen by the search of the mpc controller `mpc_payload` holds,
    this policy's own greedy strokes filling the plans' tails (and its own plan one of them); with `within`
    (domain units) only on a trip's last stretch that long."""
    card = json.loads(payload["card"]["card"])
    card["rollout"] = {"search": dict(mpc_payload["search"]), "within_d0": None if within is None else within / D0}
    return {**payload, "rollout": {"mpc": mpc_payload, "within": within}, "card": {"card": json.dumps(card)}}


def load_route_policy(path: str | Path, name: str | None = None) -> RoutePolicy:
    path = Path(path)
    return RoutePolicy(read_format(path, FORMAT, "route-policy"), name or path.stem)
