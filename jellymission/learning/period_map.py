"""The bell's period map, learned from campaign rows: how one period's stroke turns the bell and moves it
(forward and sideways, in its own frame), given the strokes and motion of the periods before.

Why a map of periods. With the pull stroke only the choice at quarter 0 moves the swimmer (DESIGN
section 5), so the swimmer is a discrete system sampled once a period. Its turn has memory: a stroke's
turn goes on for several periods in the fluid it set turning, which is what makes the rule `heading`
need its lookahead and what the offline critics never learned to use. In the bell's own frame the
period's motion does not depend on where the bell is or which way it points (physics is translation
and rotation invariant; only walls break that, and the map does not see them), so one small function
of the last few periods describes all of it. On the campaigns' held-out episodes it explains 97%
of the variance of a period's turn and 99% of its travel (the card has the numbers); a linear map
explains 95% and 98%.

One period j is (dpsi, forward, sideways, action): the change of the axis angle from the end of
period j - 1 to the end of period j, the centre's displacement in the frame of the axis at the start,
and the action chosen at quarter 0. Periods before the first are the swimmer at rest under A3 (a
campaign's and a mission's first row is the bell at rest, its action A3).

The map is an ensemble of MLPs (the mean of their predictions), trained on the episodes and their
mirror images and made exactly left-right symmetric as sac.Mirrored makes the critics: the mean of
f(x) and mirror(f(mirror(x))). So A1 and A2 turn by exactly opposite amounts from mirrored histories.
"""

from __future__ import annotations

import io
import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch

from ..errors import ConfigError
from ..runs import versions, write_atomic
from ..swimmer.actions import Action
from ..swimmer.state import COL, axis_angle
from .sac import N_ACTIONS, SWAP

FORMAT = "jellymission-period-map/1"
_SWAP = np.array(SWAP)
_MIRROR_MOTION = np.array([-1.0, 1.0, -1.0])  # dpsi and sideways change sign


@dataclass(frozen=True)
class MapConfig:
    history: int = 3  # periods of motion and strokes the map reads: the turn's memory is a few periods
    members: int = 5  # ensemble size: the mean of five fits halves the one-fit scatter of a rollout
    hidden: int = 64
    steps: int = 4000
    batch: int = 256
    lr: float = 1e-3
    weight_decay: float = 1e-4
    unroll: int = 1  # periods each training window is rolled out through (1: one-step fit)
    holdout: float = 0.2  # fraction of episodes held out to measure the fit (then refitted on all)
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("history", "members", "hidden", "steps", "batch", "unroll"):
            if not (isinstance(getattr(self, name), int) and getattr(self, name) >= 1):
                raise ConfigError(f"{name}: must be a whole number >= 1, got {getattr(self, name)!r}")
        if not 0 < self.holdout < 1:
            raise ConfigError(f"holdout: must lie between 0 and 1, got {self.holdout!r}")


def periods(rows: np.ndarray) -> np.ndarray:
    """(P, 4) array of whole periods (dpsi, forward, sideways, action) in the rows, oldest first.

    Period ends are rows in quarter 3. Rows are taken from the last run of ends four rows apart, so a
    controller's rows (whose first row may be repeated, controller_rows) give the periods since the start.
    """
    rows = np.asarray(rows, dtype=float)
    ends = np.flatnonzero(rows[:, COL["quarter"]] == 3)
    ends = ends[np.concatenate([np.diff(rows[ends, COL["time"]]) > 0, [True]])]  # a repeated row counts once
    if len(ends) < 2:
        return np.zeros((0, 4))
    breaks = np.flatnonzero(np.diff(ends) != 4)
    ends = ends[breaks[-1] + 1:] if len(breaks) else ends
    psi = np.unwrap(axis_angle(rows[ends]))
    centre = rows[ends][:, [COL["centre_x"], COL["centre_y"]]]
    step = np.diff(centre, axis=0)
    c, s = np.cos(psi[:-1]), np.sin(psi[:-1])
    forward = step[:, 0] * c + step[:, 1] * s
    sideways = -step[:, 0] * s + step[:, 1] * c
    action = rows[ends[:-1] + 1, COL["action"]]
    return np.column_stack([np.diff(psi), forward, sideways, action])


def features(motion: np.ndarray, actions: np.ndarray) -> np.ndarray:
    """Map inputs from (..., H, 3) past motion (oldest first) and (..., H + 1) actions (the
    past ones, then this period's): the motion, then one-hot actions."""
    onehot = np.eye(N_ACTIONS)[np.asarray(actions, dtype=int)]
    lead = motion.shape[:-2]
    return np.concatenate([motion.reshape(*lead, -1), onehot.reshape(*lead, -1)], axis=-1)


def history(table: np.ndarray, j: int, length: int) -> tuple[np.ndarray, np.ndarray]:
    """The `length` periods before period j of a periods() table, padded with rest under A3."""
    motion = np.zeros((length, 3))
    actions = np.full(length, int(Action.DRIFT))
    for m in range(1, length + 1):
        if j - m >= 0:
            motion[length - m] = table[j - m, :3]
            actions[length - m] = int(table[j - m, 3])
    return motion, actions


def samples(tables: list[np.ndarray], length: int, mirror: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inputs, outputs and episode index of every period of every table (and of its mirror image)."""
    motion, past, actions, target, group = windows(tables, length, 1, mirror)
    return features(motion, np.column_stack([past, actions[:, 0]])), target[:, 0], group


def mirror_periods(table: np.ndarray) -> np.ndarray:
    out = table.copy()
    out[:, :3] *= _MIRROR_MOTION
    out[:, 3] = _SWAP[table[:, 3].astype(int)]
    return out


def _mirror_inputs(x: torch.Tensor) -> torch.Tensor:
    length = (x.shape[-1] - N_ACTIONS) // (3 + N_ACTIONS)
    motion = x[..., :3 * length] * torch.as_tensor(np.tile(_MIRROR_MOTION, length), dtype=x.dtype)
    onehot = x[..., 3 * length:].reshape(*x.shape[:-1], length + 1, N_ACTIONS)[..., _SWAP]
    return torch.cat([motion, onehot.reshape(*x.shape[:-1], -1)], dim=-1)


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

    def predict(self, x: np.ndarray) -> np.ndarray:
        x = torch.as_tensor(np.asarray(x, dtype=np.float32))
        flip = torch.as_tensor(_MIRROR_MOTION, dtype=torch.float32)
        mean, std = (torch.as_tensor(a, dtype=torch.float32) for a in (self.x_mean, self.x_std))
        ym, ys = (torch.as_tensor(a, dtype=torch.float32) for a in (self.y_mean, self.y_std))
        with torch.no_grad():
            out = 0.0
            for net in self.nets:
                direct = net((x - mean) / std) * ys + ym
                mirrored = (net((_mirror_inputs(x) - mean) / std) * ys + ym) * flip
                out = out + 0.5 * (direct + mirrored)
        return (out / len(self.nets)).double().numpy()

    def save(self, path: str | Path, search: dict | None = None) -> Path:
        """A map file (torch.save of tensors and plain containers, loadable with weights_only=True);
        `search` holds the mpc controller's settings, so that one file is one controller."""
        payload = {"format": FORMAT, "hidden": self.config.hidden,
                   "members": [{k: v.detach().clone() for k, v in net.state_dict().items()} for net in self.nets],
                   "x_mean": torch.as_tensor(self.x_mean), "x_std": torch.as_tensor(self.x_std),
                   "y_mean": torch.as_tensor(self.y_mean), "y_std": torch.as_tensor(self.y_std),
                   "config": asdict(self.config), "card": json.dumps(self.card), "search": dict(search or {})}
        buffer = io.BytesIO()
        torch.save(payload, buffer)
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, buffer.getvalue())
        return path


def load(path: str | Path) -> tuple[PeriodMap, dict]:
    """A map file's map and its search settings; a file that is not one is a ConfigError naming it."""
    path = Path(path)
    try:
        payload = torch.load(path, weights_only=True, map_location="cpu")
    except FileNotFoundError:
        raise ConfigError(f"policy: {path}: no such file") from None
    except Exception as e:
        raise ConfigError(f"policy: {path}: not a period-map file ({type(e).__name__})") from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ConfigError(f"policy: {path}: not a {FORMAT} file")
    config = MapConfig(**payload["config"])
    inputs = len(payload["x_mean"])
    nets = []
    for state in payload["members"]:
        net = _net(inputs, payload["hidden"])
        net.load_state_dict(state)
        nets.append(net.eval())
    arrays = {k: payload[k].numpy() for k in ("x_mean", "x_std", "y_mean", "y_std")}
    return PeriodMap(nets, config=config, card=json.loads(payload["card"]), **arrays), dict(payload["search"])


def windows(tables: list[np.ndarray], length: int, unroll: int, mirror: bool = True) -> tuple[np.ndarray, ...]:
    """Every run of `unroll` consecutive periods of each table and of its mirror image: the history
    before it, its actions and its motion, and the table it came from."""
    motion, past, actions, target, group = [], [], [], [], []
    for g, table in enumerate(tables):
        for image in ([table, mirror_periods(table)] if mirror else [table]):
            for j in range(len(image) - unroll + 1):
                m, p = history(image, j, length)
                motion.append(m)
                past.append(p)
                actions.append(image[j:j + unroll, 3])
                target.append(image[j:j + unroll, :3])
                group.append(g)
    return tuple(np.array(v) for v in (motion, past, actions, target, group))


def _fit(data: tuple[np.ndarray, ...], config: MapConfig) -> PeriodMap:
    """Fit the members on windows(): each is rolled out through its window on its own predictions, from
    the logged history and with the logged actions, and the loss is the mean over the window's periods.
    With unroll = 1 that is the one-step fit; longer windows teach the map what its own errors do."""
    motion, past, actions, target, _ = data
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    first = features(motion, np.column_stack([past, actions[:, 0]]))
    x_mean, x_std = first.mean(0), first.std(0) + 1e-6
    y = target.reshape(-1, 3)
    y_mean, y_std = y.mean(0), y.std(0)
    tensor = {k: torch.as_tensor(v, dtype=torch.float32) for k, v in
              (("motion", motion), ("target", (target - y_mean) / y_std))}
    onehot = torch.as_tensor(np.eye(N_ACTIONS)[np.column_stack([past, actions]).astype(int)], dtype=torch.float32)
    xm, xs, ym, ys = (torch.as_tensor(v, dtype=torch.float32) for v in (x_mean, x_std, y_mean, y_std))
    length, unroll = config.history, actions.shape[1]
    nets = []
    for _ in range(config.members):
        net = _net(first.shape[1], config.hidden)
        opt = torch.optim.AdamW(net.parameters(), lr=config.lr, weight_decay=config.weight_decay)
        for _ in range(config.steps):
            batch = torch.as_tensor(rng.integers(0, len(motion), config.batch))
            state, hot, goal = tensor["motion"][batch], onehot[batch], tensor["target"][batch]
            loss = 0.0
            for k in range(unroll):
                x = torch.cat([state.flatten(1), hot[:, k:k + length + 1].flatten(1)], dim=1)
                out = net((x - xm) / xs)
                loss = loss + torch.mean((out - goal[:, k]) ** 2) / unroll
                state = torch.cat([state[:, 1:], (out * ys + ym)[:, None]], dim=1)
            opt.zero_grad()
            loss.backward()
            opt.step()
        nets.append(net.eval())
    return PeriodMap(nets, x_mean, x_std, y_mean, y_std, config)


def rollout_errors(model: PeriodMap, tables: list[np.ndarray], horizon: int = 6) -> dict:
    """Open-loop error of `horizon`-period predictions with the logged actions, from every other period."""
    turn, place, turned, travelled = [], [], [], []
    for table in tables:
        for j0 in range(0, len(table) - horizon, 2):
            sim = table.copy()
            psi = np.zeros(2)  # predicted, logged
            xy = np.zeros((2, 2))
            for j in range(j0, j0 + horizon):
                motion, past = history(sim, j, model.config.history)
                step = model.predict(features(motion, np.append(past, sim[j, 3]))[None])[0]
                sim[j, :3] = step
                for k, s in enumerate((step, table[j, :3])):
                    c, n = np.cos(psi[k]), np.sin(psi[k])
                    xy[k] += s[1] * np.array([c, n]) + s[2] * np.array([-n, c])
                    psi[k] += s[0]
            turn.append(abs(psi[0] - psi[1]))
            place.append(np.hypot(*(xy[0] - xy[1])))
            turned.append(abs(psi[1]))
            travelled.append(np.hypot(*xy[1]))
    if not turn:
        return {"horizon_periods": horizon, "starts": 0}
    return {"horizon_periods": horizon, "starts": len(turn),
            "turn_error_deg_median": float(np.degrees(np.median(turn))),
            "turn_error_deg_p90": float(np.degrees(np.percentile(turn, 90))),
            "turn_deg_median": float(np.degrees(np.median(turned))),
            "position_error_median": float(np.median(place)), "position_error_p90": float(np.percentile(place, 90)),
            "travel_median": float(np.median(travelled))}


def _scores(model: PeriodMap, x: np.ndarray, y: np.ndarray) -> dict:
    residual = y - model.predict(x)
    return {name: float(1 - residual[:, i].var() / y[:, i].var()) for i, name in enumerate(("dpsi", "forward", "sideways"))}


def fit(episodes: list[np.ndarray], config: MapConfig = MapConfig(), held: list[dict] | None = None) -> PeriodMap:
    """Fit on a share of the episodes to measure the map (R^2 per output, 6-period rollouts on the
    held-out ones), then on all of them; the card holds both."""
    started = time.perf_counter()
    torch.set_num_threads(1)  # the nets are small: one thread is fastest and makes the fit repeatable
    tables = [periods(rows) for rows in episodes]
    tables = [t for t in tables if len(t)]
    if len(tables) < 5:
        raise ConfigError(f"dataset: {len(tables)} episodes with a whole period; the map needs at least 5")
    rng = np.random.default_rng(config.seed)
    out = rng.random(len(tables)) < config.holdout
    data = windows(tables, config.history, config.unroll)
    keep = ~out[data[-1]]
    trial = _fit(tuple(v[keep] for v in data), config)
    test = [t for t, o in zip(tables, out) if o]
    x, y, _ = samples(test, config.history, mirror=False)
    measured = {"held_out_episodes": int(out.sum()), "r2": _scores(trial, x, y),
                "rollout": rollout_errors(trial, test), "rollout_12": rollout_errors(trial, test, 12)}
    model = _fit(data, config)
    model.card = {"format": FORMAT, "episodes": len(tables), "periods": int(sum(len(t) for t in tables)),
                  "windows_with_mirror": len(data[0]), "datasets": held or [], "config": asdict(config),
                  "held_out": measured, "fit_seconds": round(time.perf_counter() - started, 1),
                  "versions": versions()}
    return model
