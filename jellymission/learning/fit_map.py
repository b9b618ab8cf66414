"""Fitting the period map (controllers/period_map.py) to campaign rows: training windows rolled out on the
map's own predictions, an ensemble of members, and the held-out measures its card reports."""

from __future__ import annotations

import time

import numpy as np
import torch

from ..controllers.period_map import (
    FORMAT,
    MapConfig,
    PeriodMap,
    _net,
    features,
    history,
    mirror_periods,
    periods,
    wall_periods,
)
from ..errors import ConfigError
from ..files import versions
from ..swimmer.actions import N_ACTIONS


def samples(tables: list[np.ndarray], length: int, mirror: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inputs, outputs and episode index of every period of every table (and of its mirror image)."""
    motion, past, actions, target, wall, group = windows(tables, length, 1, mirror)
    return features(motion, np.column_stack([past, actions[:, 0]]), wall[:, 0]), target[:, 0], group


def windows(tables: list[np.ndarray], length: int, unroll: int, mirror: bool = True) -> tuple[np.ndarray, ...]:
    """Every run of `unroll` consecutive periods of each table and of its mirror image: the history
    before it, its actions, its motion and its wall inputs (none where the tables carry none), and the
    table it came from."""
    motion, past, actions, target, wall, group = [], [], [], [], [], []
    for g, table in enumerate(tables):
        for image in ([table, mirror_periods(table)] if mirror else [table]):
            for j in range(len(image) - unroll + 1):
                m, p = history(image, j, length)
                motion.append(m)
                past.append(p)
                actions.append(image[j:j + unroll, 3])
                target.append(image[j:j + unroll, :3])
                wall.append(image[j:j + unroll, 4:])
                group.append(g)
    return tuple(np.array(v) for v in (motion, past, actions, target, wall, group))


def tables_of(episodes: list[np.ndarray], nearest: list | None = None, sectors: int = 0) -> list[np.ndarray]:
    """The periods() table of each episode with a whole period; given `nearest` (each episode's boundary,
    campaign.nearest_boundary()), with its wall inputs (wall_periods()) as columns 4 on."""
    tables = []
    for k, rows in enumerate(episodes):
        table = periods(rows)
        if not len(table):
            continue
        if nearest is not None:
            table = np.column_stack([table, wall_periods(rows, nearest[k], sectors)])
        tables.append(table)
    return tables


def _fit(data: tuple[np.ndarray, ...], config: MapConfig) -> PeriodMap:
    """Fit the members on windows(): each is rolled out through its window on its own predictions, from
    the logged history and with the logged actions, and the loss is the mean over the window's periods.
    With unroll = 1 that is the one-step fit; longer windows teach the map what its own errors do."""
    motion, past, actions, target, wall, _ = data
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    first = features(motion, np.column_stack([past, actions[:, 0]]), wall[:, 0])
    x_mean, x_std = first.mean(0), first.std(0) + 1e-6
    y = target.reshape(-1, 3)
    y_mean, y_std = y.mean(0), y.std(0)
    tensor = {k: torch.as_tensor(v, dtype=torch.float32) for k, v in
              (("motion", motion), ("target", (target - y_mean) / y_std), ("wall", wall))}
    onehot = torch.as_tensor(np.eye(N_ACTIONS)[np.column_stack([past, actions]).astype(int)], dtype=torch.float32)
    xm, xs, ym, ys = (torch.as_tensor(v, dtype=torch.float32) for v in (x_mean, x_std, y_mean, y_std))
    length, unroll = config.history, actions.shape[1]
    nets = []
    for _ in range(config.members):
        net = _net(first.shape[1], config.hidden)
        opt = torch.optim.AdamW(net.parameters(), lr=config.lr, weight_decay=config.weight_decay)
        for _ in range(config.steps):
            batch = torch.as_tensor(rng.integers(0, len(motion), config.batch))
            state, hot, goal, near = (tensor["motion"][batch], onehot[batch], tensor["target"][batch],
                                      tensor["wall"][batch])
            loss = 0.0
            for k in range(unroll):
                # the wall inputs are the logged ones: where the bell really was, not where the map put it
                x = torch.cat([state.flatten(1), hot[:, k:k + length + 1].flatten(1), near[:, k]], dim=1)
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
                step = model.predict(features(motion, np.append(past, sim[j, 3]), sim[j, 4:])[None])[0]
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


def fit(episodes: list[np.ndarray], config: MapConfig = MapConfig(), held: list[dict] | None = None,
        nearest: list | None = None) -> PeriodMap:
    """Fit on a share of the episodes to measure the map (R^2 per output, 6-period rollouts on the
    held-out ones), then on all of them; the card holds both. A map with walls needs `nearest`, each
    episode's function from points to their nearest boundary points (NaN rows where there is none);
    given it, a map without walls is measured near walls too."""
    started = time.perf_counter()
    torch.set_num_threads(1)  # the nets are small: one thread is fastest and makes the fit repeatable
    if config.walls and nearest is None:
        raise ConfigError("map.walls: the map reads walls, but the episodes come without their worlds")
    walled = tables_of(episodes, nearest, config.sectors)
    tables = walled if config.walls else [t[:, :4] for t in walled]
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
    if nearest is not None:  # where a wall-blind map is three to five times worse
        near = np.concatenate([t[:, 4] for t, o in zip(walled, out) if o]) > np.exp(-1.0)
        measured["within_1_d0"] = {"periods": int(near.sum()),
                                   "r2": _scores(trial, x[near], y[near]) if near.sum() > 10 else None}
    model = _fit(data, config)
    model.card = {"format": FORMAT, "episodes": len(tables), "periods": int(sum(len(t) for t in tables)),
                  "windows_with_mirror": len(data[0]), "datasets": held or [], "config": config.model_dump(),
                  "held_out": measured, "fit_seconds": round(time.perf_counter() - started, 1),
                  "versions": versions()}
    return model
