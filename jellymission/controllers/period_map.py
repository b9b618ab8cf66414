"""The bell's period map, learned from campaign rows: how one period's stroke turns the bell and moves it
(forward and sideways, in its own frame), given the strokes and motion of the periods before.

Why a map of periods. With the pull stroke only the choice at quarter 0 moves the swimmer (docs/swimmer.md,
"control facts"), so the swimmer is a discrete system sampled once a period. Its turn has memory: a stroke's
turn goes on for several periods in the fluid it set turning, which is what makes the rule `heading`
need its lookahead and what the offline critics never learned to use. In the bell's own frame the
period's motion does not depend on where the bell is or which way it points (physics is translation
and rotation invariant; only walls break that), so one small function
of the last few periods describes all of it. On the campaigns' held-out episodes it explains 97%
of the variance of a period's turn and 99% of its travel (the card has the numbers); a linear map
explains 95% and 98%.

One period j is (dpsi, forward, sideways, action): the change of the axis angle from the end of
period j - 1 to the end of period j, the centre's displacement in the frame of the axis at the start,
and the action chosen at quarter 0. Periods before the first are the swimmer at rest under A3 (a
campaign's and a mission's first row is the bell at rest, its action A3).

The map is an ensemble of MLPs (the mean of their predictions), trained on the episodes and their
mirror images and made exactly left-right symmetric: the mean of
f(x) and mirror(f(mirror(x))). So A1 and A2 turn by exactly opposite amounts from mirrored histories.

A map fitted with `walls` also reads where the nearest boundary point is at the period's start, in the
bell's frame: exp(-d / d0) and that times the cosine and sine of its bearing (zeros in open water).
Within 1 d0 of a wall the wall-blind map is three to five times worse (docs/results.md, "What
the sensors could tell the period map"), and there the bell is held, pushed off or slowed; the decay
length is the wall effect's range, inside which the wall study saw the deflection. A mission's map
gives the nearest point of what the swimmer has seen, a campaign's the true boundary: within 2 d0 the
two agree, since sight reaches 4 d0. With `sectors` S it reads as well, in each of S equal sectors round
the bell's axis, exp(-d / d0) of the nearest boundary point there (0 where none is seen): the nearest
point alone is the same beside a straight wall, a corridor and a corner's end, and beside a convex
corner the wall-reading map under-predicted how far a turn carries (docs/results.md, "Where a dead
end's time goes"). Mirrored, sector k is sector S - 1 - k.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import torch

from ..files import read_format, write_torch
from ..scales import D0
from ..swimmer.actions import MIRROR, N_ACTIONS, Action
from ..swimmer.state import COL, axis_angle
from .settings import WALL_INPUTS, MapConfig

FORMAT = "jellymission-period-map/1"
_MIRROR_MOTION = np.array([-1.0, 1.0, -1.0])  # dpsi and sideways change sign
_MIRROR_WALL = np.array([1.0, 1.0, -1.0])  # the wall's sideways bearing changes sign





def periods(rows: np.ndarray) -> np.ndarray:
    """(P, 4) array of whole periods (dpsi, forward, sideways, action) in the rows, oldest first.

    Period ends are rows in quarter 3. Rows are taken from the last run of ends four rows apart, so a
    controller's rows (whose first row may be repeated, controller_rows) give the periods since the start.
    """
    rows = np.asarray(rows, dtype=float)
    ends = period_ends(rows)
    if len(ends) < 2:
        return np.zeros((0, 4))
    psi = np.unwrap(axis_angle(rows[ends]))
    centre = rows[ends][:, [COL["centre_x"], COL["centre_y"]]]
    step = np.diff(centre, axis=0)
    c, s = np.cos(psi[:-1]), np.sin(psi[:-1])
    forward = step[:, 0] * c + step[:, 1] * s
    sideways = -step[:, 0] * s + step[:, 1] * c
    action = rows[ends[:-1] + 1, COL["action"]]
    return np.column_stack([np.diff(psi), forward, sideways, action])


def period_ends(rows: np.ndarray) -> np.ndarray:
    """Indices of the rows that end the periods periods() takes: quarter-3 rows, a repeated row once, from
    the last run of ends four rows apart."""
    ends = np.flatnonzero(rows[:, COL["quarter"]] == 3)
    ends = ends[np.concatenate([np.diff(rows[ends, COL["time"]]) > 0, [True]])]  # a repeated row counts once
    if len(ends) < 2:
        return ends
    breaks = np.flatnonzero(np.diff(ends) != 4)
    return ends[breaks[-1] + 1:] if len(breaks) else ends


def wall_inputs(centre: np.ndarray, psi: np.ndarray, near: np.ndarray) -> np.ndarray:
    """(n, 3) wall inputs of bells at `centre` (n, 2) with axis angles `psi` (n,) whose nearest boundary
    points are `near` (n, 2), NaN where there is none: exp(-d / d0) times (1, cos, sin) of the bearing."""
    d = np.nan_to_num(np.asarray(near, dtype=float) - centre, nan=np.inf)
    distance = np.hypot(d[:, 0], d[:, 1])
    bearing = np.arctan2(d[:, 1], d[:, 0]) - psi
    reach = np.exp(-distance / D0)
    found = np.isfinite(distance)
    return np.column_stack([reach, np.where(found, reach * np.cos(bearing), 0.0),
                            np.where(found, reach * np.sin(bearing), 0.0)]).reshape(-1, WALL_INPUTS)


def wall_features(centre: np.ndarray, psi: np.ndarray, nearest, sectors: int = 0) -> np.ndarray:
    """(n, 3 + sectors) wall inputs of bells at `centre` (n, 2) with axis angles `psi` (n,): wall_inputs() of
    the nearest boundary point, then exp(-d / d0) of the nearest one in each sector. `nearest` is the
    boundary as the bell knows it (geometry.sensing.NearMarkers; None: open water)."""
    centre, psi = np.asarray(centre, dtype=float), np.asarray(psi, dtype=float)
    if nearest is None:
        return np.zeros((len(centre), WALL_INPUTS + sectors))
    wall = wall_inputs(centre, psi, nearest(centre))
    if not sectors:
        return wall
    return np.column_stack([wall, np.exp(-nearest.sectors(centre, psi, sectors) / D0)])


def wall_periods(rows: np.ndarray, nearest, sectors: int = 0) -> np.ndarray:
    """(P, 3 + sectors) wall inputs (wall_features()) at the start of each period of periods(rows)."""
    rows = np.asarray(rows, dtype=float)
    ends = period_ends(rows)[:-1]
    centre = rows[ends][:, [COL["centre_x"], COL["centre_y"]]]
    return wall_features(centre, axis_angle(rows[ends]), nearest, sectors)


def features(motion: np.ndarray, actions: np.ndarray, wall: np.ndarray | None = None) -> np.ndarray:
    """Map inputs from (..., H, 3) past motion (oldest first), (..., H + 1) actions (the past ones, then
    this period's) and, for a map with walls, (..., 3) wall inputs at the period's start: the motion,
    the one-hot actions, the wall."""
    onehot = np.eye(N_ACTIONS)[np.asarray(actions, dtype=int)]
    lead = motion.shape[:-2]
    parts = [motion.reshape(*lead, -1), onehot.reshape(*lead, -1)]
    if wall is not None and np.shape(wall)[-1]:
        parts.append(np.asarray(wall, dtype=float).reshape(*lead, -1))
    return np.concatenate(parts, axis=-1)


def history(table: np.ndarray, j: int, length: int) -> tuple[np.ndarray, np.ndarray]:
    """The `length` periods before period j of a periods() table, padded with rest under A3."""
    motion = np.zeros((length, 3))
    actions = np.full(length, int(Action.DRIFT))
    for m in range(1, length + 1):
        if j - m >= 0:
            motion[length - m] = table[j - m, :3]
            actions[length - m] = int(table[j - m, 3])
    return motion, actions


def mirror_periods(table: np.ndarray) -> np.ndarray:
    """The mirror image of a periods() table, and of its wall inputs where it carries them (columns 4-6)."""
    out = table.copy()
    out[:, :3] *= _MIRROR_MOTION
    out[:, 3] = MIRROR[table[:, 3].astype(int)]
    if table.shape[1] > 4:
        out[:, 4:7] *= _MIRROR_WALL
        out[:, 7:] = table[:, 7:][:, ::-1]  # sector k is the mirror's sector S - 1 - k
    return out


def _mirror_inputs(x: np.ndarray, walls: int = 0) -> np.ndarray:
    """Features of the mirror image: motion's dpsi and sideways negated, left and right strokes swapped,
    the wall's sideways bearing negated, the sectors' order reversed."""
    length = (x.shape[-1] - walls - N_ACTIONS) // (3 + N_ACTIONS)
    motion = x[..., :3 * length] * np.tile(_MIRROR_MOTION, length)
    end = x.shape[-1] - walls
    onehot = x[..., 3 * length:end].reshape(*x.shape[:-1], length + 1, N_ACTIONS)[..., MIRROR]
    wall = x[..., end:end + WALL_INPUTS] * _MIRROR_WALL[:walls]
    return np.concatenate([motion, onehot.reshape(*x.shape[:-1], -1), wall, x[..., end + WALL_INPUTS:][..., ::-1]],
                          axis=-1)


def _net(inputs: int, hidden: int) -> torch.nn.Module:
    return torch.nn.Sequential(torch.nn.Linear(inputs, hidden), torch.nn.Tanh(), torch.nn.Linear(hidden, hidden),
                               torch.nn.Tanh(), torch.nn.Linear(hidden, 3))


@dataclass
class PeriodMap:
    """The fitted map: predict() gives (dpsi, forward, sideways) per row of features()."""

    nets: list[torch.nn.Module]
    x_mean: np.ndarray
    x_std: np.ndarray
    y_mean: np.ndarray
    y_std: np.ndarray
    config: MapConfig = MapConfig()
    card: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        # the members' layers stacked for numpy: a rollout predicts 24 times a decision for a few rows, where
        # torch's per-call overhead on 5 members x 2 mirrors x 3 layers cost ten times the arithmetic. The
        # nets are fixed once the map exists (fitting builds a new one).
        layers = [[(net[k].weight.detach().double().numpy().T, net[k].bias.detach().double().numpy())
                   for k in (0, 2, 4)] for net in self.nets]
        self._layers = [(np.stack([m[k][0] for m in layers]), np.stack([m[k][1] for m in layers])[:, None])
                        for k in range(3)]

    def members(self, x: np.ndarray) -> np.ndarray:
        """(members, n, 3): each member's prediction per row, averaged with its mirror image (left-right
        symmetry)."""
        x = np.asarray(x, dtype=float)
        n = len(x)
        z = (np.concatenate([x, _mirror_inputs(x, self.config.wall_inputs)]) - self.x_mean) / self.x_std
        (w1, b1), (w2, b2), (w3, b3) = self._layers
        z = z.astype(w1.dtype, copy=False)
        out = (np.tanh(np.tanh(z @ w1 + b1) @ w2 + b2) @ w3 + b3).astype(float, copy=False)  # (members, 2n, 3)
        out = out * self.y_std + self.y_mean
        return 0.5 * (out[:, :n] + out[:, n:] * _MIRROR_MOTION)

    def single(self) -> PeriodMap:
        """A copy that predicts in single precision: some four times faster on batches of thousands of rows
        (labelling many states at once), where its strokes may differ from this map's in near ties."""
        copy = replace(self)
        copy._layers = [(w.astype(np.float32), b.astype(np.float32)) for w, b in self._layers]
        return copy

    @property
    def walls(self) -> bool:
        return self.config.walls

    def predict(self, x: np.ndarray) -> np.ndarray:
        """The ensemble's mean per row."""
        return self.members(x).mean(axis=0)

    def save(self, path: str | Path, search: dict | None = None) -> Path:
        """A map file (torch.save of tensors and plain containers, loadable with weights_only=True);
        `search` holds the mpc controller's settings, so that one file is one controller."""
        payload = {"format": FORMAT, "hidden": self.config.hidden,
                   "members": [{k: v.detach().clone() for k, v in net.state_dict().items()} for net in self.nets],
                   "x_mean": torch.as_tensor(self.x_mean), "x_std": torch.as_tensor(self.x_std),
                   "y_mean": torch.as_tensor(self.y_mean), "y_std": torch.as_tensor(self.y_std),
                   "config": self.config.model_dump(), "card": json.dumps(self.card), "search": dict(search or {})}
        return write_torch(path, payload)


def load(path: str | Path) -> tuple[PeriodMap, dict]:
    """A map file's map and its search settings; a file that is not one is a ConfigError naming it."""
    return from_payload(read_format(Path(path), FORMAT, "period-map"))


def from_payload(payload: dict) -> tuple[PeriodMap, dict]:
    """load() of a payload already read (a map file's, or one another controller's file carries)."""
    config = MapConfig(**payload["config"])
    inputs = len(payload["x_mean"])
    nets = []
    for state in payload["members"]:
        net = _net(inputs, payload["hidden"])
        net.load_state_dict(state)
        nets.append(net.eval())
    arrays = {k: payload[k].numpy() for k in ("x_mean", "x_std", "y_mean", "y_std")}
    return PeriodMap(nets, config=config, card=json.loads(payload["card"]), **arrays), dict(payload["search"])
