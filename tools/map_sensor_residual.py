"""What the sensors could tell the period map: how much of its error near walls the force reading explains.

    python tools/map_sensor_residual.py [--map jellymission/controllers/shipped/mpc.pt] [DATASET.h5 ...]

The map sees no walls: from the last periods' motion and strokes it predicts a period's turn, forward
and sideways travel as in open water. Near a wall the fluid's answer differs, and the difference is its
residual. Each period's reading is what a controller has when it chooses the stroke: the sensor's force
and torque averaged over the period before, the force in the bell's frame. A linear fit of the residual
on the reading (and on the reading times the stroke's one-hot, since a wall turns A1 and A2 differently),
cross-validated by episode in five folds, tells how much of the wall's effect each sensor carries; the
same fit on the wall's true distance and bearing is the ceiling a perfect wall sensor would reach.
Periods are grouped by the distance from the bell's centre to the wall or cylinder at the period's start.

By default the shipped map on the campaigns it was fitted to, so the residuals are in-sample, smaller than
on new data; the sensor's share of them is what the tool reports.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import shapely

from jellymission.controllers.period_map import load, period_ends, periods
from jellymission.learning.dataset import load as load_dataset
from jellymission.learning.fit_map import samples
from jellymission.scales import D0
from jellymission.swimmer.state import COL, axis_angle

ROOT = Path(__file__).resolve().parents[1]
DATASETS = [ROOT / "missions" / "campaigns" / f"{name}.h5" for name in ("shipped", "steered", "cruise")]
SENSORS = {"pressure_skin": ("skin_fx", "skin_fy", "skin_m"), "lagrangian": ("lag_fx", "lag_fy", "lag_m")}
BANDS = ((0.0, 1.0), (1.0, 2.0), (2.0, 4.0), (4.0, np.inf))  # distance to the boundary, d0


def boundary(world: dict):
    if world.get("kind") == "wall":
        return shapely.LineString(world["wall"])
    if world.get("kind") == "cylinder":
        c = world["cylinder"]
        return shapely.Point(c["centre"]).buffer(c["radius"], quad_segs=64).exterior
    return None


def episode_periods(rows: np.ndarray, world: dict, model) -> dict[str, np.ndarray] | None:
    """Per whole period: the map's residual, each sensor's reading, the wall's distance and bearing."""
    table = periods(rows)
    if len(table) < 2:
        return None
    ends = period_ends(rows)
    # period j runs from row ends[j] to ends[j + 1]; its reading is the mean over the four rows before ends[j]
    usable = [j for j in range(len(table)) if ends[j] >= 4]
    if not usable:
        return None
    x, _, _ = samples([table], model.config.history, mirror=False)
    x = x[usable]
    residual = table[usable, :3] - model.predict(x)
    psi = axis_angle(rows[ends[usable]])
    c, s = np.cos(psi), np.sin(psi)
    out = {"residual": residual, "action": table[usable, 3].astype(int)}
    for name, (fx, fy, m) in SENSORS.items():
        mean = np.array([rows[ends[j] - 3:ends[j] + 1][:, [COL[fx], COL[fy], COL[m]]].mean(0) for j in usable])
        out[name] = np.column_stack([mean[:, 0] * c + mean[:, 1] * s, -mean[:, 0] * s + mean[:, 1] * c, mean[:, 2]])
    centre = rows[ends[usable]][:, [COL["centre_x"], COL["centre_y"]]]
    line = boundary(world)
    if line is None:
        out["distance"] = np.full(len(usable), np.inf)
        out["wall"] = np.zeros((len(usable), 3))
    else:
        points = shapely.points(centre)
        near = shapely.get_coordinates(shapely.line_interpolate_point(line, shapely.line_locate_point(line, points)))
        d = near - centre
        dist = np.hypot(*d.T)
        bearing = np.arctan2(d[:, 1], d[:, 0]) - psi
        out["distance"] = dist / D0
        # a perfect wall sensor: where the wall is, in the bell's frame, weighted by the wall effect's decay
        reach = np.exp(-dist / (2 * D0))
        out["wall"] = np.column_stack([reach * np.cos(bearing), reach * np.sin(bearing), reach])
    return out


def design(reading: np.ndarray, action: np.ndarray) -> np.ndarray:
    onehot = np.eye(4)[action]
    return np.column_stack([np.ones(len(action)), reading, (reading[:, :, None] * onehot[:, None, :]).reshape(len(action), -1),
                            onehot[:, 1:]])


def explained(x: np.ndarray, y: np.ndarray, group: np.ndarray, folds: int = 5, ridge: float = 1e-3) -> np.ndarray:
    """Out-of-fold share of y's variance (per column) a ridge fit on x explains, episodes kept whole."""
    fold = np.unique(group, return_inverse=True)[1] % folds
    pred = np.zeros_like(y)
    scale = x.std(0) + 1e-12
    scale[0] = 1.0
    z = x / scale
    for k in range(folds):
        train = fold != k
        a = z[train].T @ z[train] + ridge * len(z[train]) * np.eye(z.shape[1])
        pred[~train] = z[~train] @ np.linalg.solve(a, z[train].T @ y[train])
    return 1 - ((y - pred) ** 2).sum(0) / ((y - y.mean(0)) ** 2).sum(0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("datasets", nargs="*", type=Path, default=DATASETS)
    parser.add_argument("--map", type=Path, default=ROOT / "jellymission" / "controllers" / "shipped" / "mpc.pt")
    args = parser.parse_args()
    model, _ = load(args.map)
    parts, group = [], []
    for path in args.datasets:
        for e in load_dataset(path).episodes:
            got = episode_periods(np.asarray(e.rows, float), e.world, model)
            if got is not None:
                parts.append(got)
                group.append(np.full(len(got["action"]), len(group)))
    data = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    group = np.concatenate(group)
    print(f"{len(data['action'])} periods in {len(parts)} episodes; residual of (turn, forward, sideways), "
          "share explained out of fold")
    print("| distance to the boundary | periods | residual rms (turn deg, forward d0, sideways d0) | "
          + " | ".join(f"{n} explains" for n in (*SENSORS, "wall position")) + " |")
    print("|---|---|---|" + "---|" * (len(SENSORS) + 1))
    for low, high in BANDS:
        keep = (data["distance"] >= low) & ((data["distance"] < high) | ~np.isfinite(high))
        if keep.sum() < 50:
            continue
        r = data["residual"][keep]
        rms = np.sqrt((r**2).mean(0)) * [180 / np.pi, 1 / D0, 1 / D0]
        cells = []
        for name in (*SENSORS, "wall"):
            share = explained(design(data[name][keep], data["action"][keep]), r, group[keep])
            cells.append(", ".join(f"{v:.2f}" for v in share))
        label = f"{low:g}-{high:g} d0" if np.isfinite(high) else f">= {low:g} d0 (and open water)"
        print(f"| {label} | {keep.sum()} | {rms[0]:.2f}, {rms[1]:.3f}, {rms[2]:.3f} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
