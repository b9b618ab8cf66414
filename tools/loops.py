"""Loops in recorded exploration runs: how much of a fluid run the bell spends going round in circles.

A loop ends at a decision where the bell is back within 0.5 d0 of where it was 8 to 50 T earlier,
moving the same way (the cosine between the two directions of travel above 0.7), having swum 3 to 20
d0 in between. Its time is the time between the two visits; a run's loop time is the union of its
loops' spans. Coming back along a corridor the other way is not a loop (the directions are opposite),
nor is a lap of a ring longer than 20 d0. One line per cave and controller: each run's home time and
loop time (T); then per controller the runs with a loop, the mean loop time, the mean excess of home
over the kinematic preview, and the slope of a run's home time over its cave's median against its
loop time. The kinematic previews of the tuning caves have none.

    python tools/loops.py docs/suite-runs/explore-walls-tuning docs/suite-runs/explore-walls-extra [--controller NAME]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from jellymission.scales import D0

NEAR, SAME_WAY = 0.5 * D0, 0.7
BACK_T = (8, 50)
SWUM = (3 * D0, 20 * D0)


def returned(p: np.ndarray, way: np.ndarray, swum: np.ndarray, i: int, per_T: int) -> int | None:
    """The earliest point j a loop ends at point i came from (None: no loop): positions p (n, 2) taken
    per_T times a period, their unit directions of travel `way` (NaN where there is none) and the
    distance swum to each."""
    j = np.arange(max(0, i - BACK_T[1] * per_T), i - BACK_T[0] * per_T + 1)
    back = (np.hypot(*(p[j] - p[i]).T) < NEAR) & (way[j] @ way[i] > SAME_WAY) & \
           (swum[i] - swum[j] > SWUM[0]) & (swum[i] - swum[j] < SWUM[1])
    return int(j[back][0]) if back.any() else None


def loop_spans(track: np.ndarray) -> list[tuple[float, float]]:
    """(then, now) in T of each loop of a track (one centre position per decision, four a period)."""
    p = np.asarray(track, dtype=float)
    way = np.gradient(p, axis=0)
    way /= np.hypot(*way.T)[:, None] + 1e-12
    swum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    spans, i = [], BACK_T[0] * 4
    while i < len(p):
        j = returned(p, way, swum, i, 4)
        if j is not None:
            spans.append((j / 4, i / 4))
            i += BACK_T[0] * 4  # one loop is counted once
        else:
            i += 1
    return spans


def union(spans: list[tuple[float, float]]) -> float:
    total, reached = 0.0, -np.inf
    for a, b in sorted(spans):
        a = max(a, reached)
        total += max(b - a, 0.0)
        reached = max(reached, b)
    return total


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folders", nargs="+", help="evaluation folders (their runs/ hold one JSON record per run)")
    p.add_argument("--controller", help="only this controller's runs")
    args = p.parse_args()
    runs: dict[tuple[str, int], list[tuple[float, float, float]]] = {}
    for folder in args.folders:
        for f in sorted(Path(folder, "runs").glob("*.json")):
            r = json.loads(f.read_text())
            if r.get("kind") != "explore" or r.get("bells", 1) != 1 or not r.get("track"):
                continue
            if args.controller and r["controller"] != args.controller:
                continue
            runs.setdefault((r["controller"], r["seed"]), []).append(
                (r["home_T"], union(loop_spans(r["track"])), r.get("preview_home_T", np.nan)))
    for (name, seed), v in sorted(runs.items()):
        print(f"{name} {seed}: " + ", ".join(f"home {h:g} loops {t:g}" for h, t, _ in v))
    for name in sorted({n for n, _ in runs}):
        rows = [(h, t, pv, np.median([x[0] for x in v])) for (n, _), v in runs.items() if n == name for h, t, pv in v]
        home, loop, preview, median = map(np.array, zip(*rows))
        spread = np.any(home != median)  # one run a cave: no spread to explain
        slope = np.polyfit(loop, home - median, 1)[0] if loop.any() and spread else float("nan")
        print(f"{name}: {len(rows)} runs, {int((loop > 0).sum())} with a loop; loop time {loop.mean():.1f} T a run; "
              f"home over the preview {np.nanmean(home - preview) if np.isfinite(preview).any() else np.nan:.1f} T a run; home over the cave's median per T of "
              f"loops {slope:.2f}")


if __name__ == "__main__":
    main()
