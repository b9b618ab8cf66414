"""Does a force sensor tell the period map anything the bell's own motion does not?

    python tools/period_map_sensors.py DATA.h5 [DATA2.h5 ...] --out DIR [--members 3] [--steps 3000]

The paper's claim, asked of the period map instead of a policy: one-step prediction of a period's turn
and travel (learning/period_map.py inputs) with and without the last period's mean sensor reading (Fx,
Fy in the bell's frame, and M) as three more inputs, for the `lagrangian` sum and the `pressure_skin`;
and, as the ceiling a perfect wall sensor would reach, with the wall inputs of a map with walls (the
nearest boundary point in the bell's frame, controllers/period_map.py). The same episodes (a quarter,
by a seeded draw) are held out for every fit; R^2 is reported per episode kind, since only walls and
cylinders can make a sensor worth reading, and for the periods that start within 1 d0 of the boundary. Unmirrored, one-step fits
(the sensor inputs would need their own mirror), so the no-sensor numbers differ a little from a map card.
Writes DIR/period_map_sensors.json and .md.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch

from jellymission.controllers import period_map as pm
from jellymission.learning import dataset
from jellymission.learning.campaign import nearest_boundary
from jellymission.swimmer.state import COL, axis_angle

KINDS = ("open", "wall", "cylinder", "within 1 d0")
OUTPUTS = ("dpsi", "forward", "sideways")


def sensor_periods(rows: np.ndarray, prefix: str) -> np.ndarray:
    """(P, 3) mean sensor reading over each whole period of pm.periods(rows), force in the bell's frame at
    the period's start."""
    ends = np.flatnonzero(rows[:, COL["quarter"]] == 3)
    psi = axis_angle(rows)
    out = []
    for a, b in zip(ends[:-1], ends[1:]):
        if b - a != 4:
            break
        fx, fy, m = rows[a + 1:b + 1][:, [COL[f"{prefix}_fx"], COL[f"{prefix}_fy"], COL[f"{prefix}_m"]]].mean(0)
        c, s = np.cos(psi[a]), np.sin(psi[a])
        out.append([fx * c + fy * s, -fx * s + fy * c, m])
    return np.array(out).reshape(-1, 3)


def fit_and_score(x, y, held, kinds, near, config: pm.MapConfig) -> dict:
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    mean, std = x[~held].mean(0), x[~held].std(0) + 1e-6
    ym, ys = y[~held].mean(0), y[~held].std(0)
    xt = torch.as_tensor((x - mean) / std, dtype=torch.float32)
    yt = torch.as_tensor((y - ym) / ys, dtype=torch.float32)
    train = np.flatnonzero(~held)
    preds = []
    for _ in range(config.members):
        net = pm._net(x.shape[1], config.hidden)
        opt = torch.optim.AdamW(net.parameters(), lr=config.lr, weight_decay=config.weight_decay)
        for _ in range(config.steps):
            b = torch.as_tensor(rng.choice(train, config.batch))
            loss = torch.mean((net(xt[b]) - yt[b]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
        with torch.no_grad():
            preds.append(net(xt[held]).numpy() * ys + ym)
    residual = y[held] - np.mean(preds, axis=0)
    scores = {}
    for kind in KINDS:
        k = (near[held] if kind == "within 1 d0" else kinds[held] == kind)
        scores[kind] = {o: round(float(1 - residual[k, i].var() / y[held][k, i].var()), 4) for i, o in enumerate(OUTPUTS)}
    return scores


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("datasets", nargs="+", type=Path)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--members", type=int, default=3)
    p.add_argument("--steps", type=int, default=3000)
    a = p.parse_args()
    torch.set_num_threads(1)
    config = pm.MapConfig(members=a.members, steps=a.steps)
    episodes = [e for path in a.datasets for e in dataset.load(path).episodes]
    held_episode = np.random.default_rng(0).random(len(episodes)) < 0.25
    results, counts = {}, {}
    for sensor in (None, "lag", "skin", "wall"):
        x, y, held, kinds, near = [], [], [], [], []
        for episode, out in zip(episodes, held_episode):
            table = pm.periods(episode.rows)
            if not len(table):
                continue
            wall = pm.wall_periods(episode.rows, nearest_boundary(episode.world))
            readings = sensor_periods(episode.rows, sensor) if sensor in ("lag", "skin") else None
            for j in range(len(table)):
                motion, past = pm.history(table, j, config.history)
                row = pm.features(motion, np.append(past, table[j, 3]))
                if readings is not None:
                    row = np.append(row, readings[j - 1] if j else np.zeros(3))
                if sensor == "wall":
                    row = np.append(row, wall[j])
                x.append(row)
                y.append(table[j, :3])
                held.append(out)
                kinds.append(episode.world["kind"])
                near.append(wall[j, 0] > np.exp(-1.0))
        x, y, held, kinds, near = (np.array(v) for v in (x, y, held, kinds, near))
        counts = {kind: int(np.sum(held & (near if kind == "within 1 d0" else kinds == kind))) for kind in KINDS}
        name = {None: "motion only", "lag": "motion + lagrangian", "skin": "motion + pressure_skin",
                "wall": "motion + wall position"}[sensor]
        results[name] = fit_and_score(x, y, held, kinds, near, config)
        print(name, results[name], flush=True)
    a.out.mkdir(parents=True, exist_ok=True)
    record = {"datasets": [str(d) for d in a.datasets], "held_out_periods": counts, "config": vars(config),
              "r2": results}
    (a.out / "period_map_sensors.json").write_text(json.dumps(record, indent=1) + "\n")
    lines = ["| inputs | " + " | ".join(f"{k} turn / travel / sideways" for k in KINDS) + " |",
             "|---|" + "---|" * len(KINDS)]
    for name, r in results.items():
        lines.append(f"| {name} | " + " | ".join(" / ".join(f"{r[k][o]:.3f}" for o in OUTPUTS) for k in KINDS) + " |")
    lines.append("")
    lines.append("Held-out periods: " + ", ".join(f"{k} {n}" for k, n in counts.items()))
    (a.out / "period_map_sensors.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
