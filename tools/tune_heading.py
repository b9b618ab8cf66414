"""Choose the heading rule's threshold and lookahead n once, on tuning layouts only.

Each layout is open water (the 1.6 box, d0/16, Re 100, fast stepping, the swimmer's axis along +y)
with a target 3-5 d0 away at a bearing 0-60 degrees off the axis, left or right, drawn from
numpy's default_rng(seed) with seed >= 10000, so that no tuning layout is an evaluation layout
(evaluation seeds are below 10000). A run ends when the centre comes within d0 of the target or at
the period cap. Prints one JSON line per (threshold, n, seed) and a table of the mean time to the
target (capped runs count at the cap).

    python tools/tune_heading.py --thresholds 5 10 20 --lookaheads 8 16 32 --seeds 10000 10001 10002 10003
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from jellymission.controllers.heading import HeadingController
from jellymission.scales import D0, PERIOD
from jellymission.swimmer.swimmer import FlowParameters, Swimmer

START = np.array([0.8, 0.5])


def layout(seed: int) -> np.ndarray:
    if seed < 10000:
        raise SystemExit("tuning seeds must be >= 10000 (lower seeds are for evaluation)")
    rng = np.random.default_rng(seed)
    distance = rng.uniform(3, 5) * D0
    off_axis = np.radians(rng.uniform(0, 60)) * rng.choice([-1, 1])
    bearing = np.pi / 2 + off_axis
    return START + distance * np.array([np.cos(bearing), np.sin(bearing)])


def run(threshold: float, lookahead: float, seed: int, cap: float) -> dict:
    target = layout(seed)
    swimmer = Swimmer(START, np.pi / 2, FlowParameters(stepping="fast"))
    controller = HeadingController(threshold, lookahead)
    # at rest before the first decision, the first row stands for its own predecessor
    first = swimmer.record_now().as_row()
    rows = [first, first]
    t0 = time.perf_counter()
    reached = None
    while swimmer.sim.time < cap * PERIOD:
        rows.append(swimmer.decide(controller.act(np.array(rows), target)).as_row())
        if np.hypot(*(rows[-1][10:12] - target)) <= D0:
            reached = swimmer.sim.time / PERIOD
            break
    off = np.degrees(np.arctan2(target[1] - START[1], target[0] - START[0])) - 90
    return {"threshold_deg": threshold, "lookahead": lookahead, "seed": seed, "off_axis_deg": round(off, 1),
            "distance_d0": round(float(np.hypot(*(target - START)) / D0), 2), "reached_T": reached,
            "actions": np.bincount(np.array(rows)[2:, 2].astype(int), minlength=4).tolist(),
            "wall_s": round(time.perf_counter() - t0, 1)}


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--thresholds", type=float, nargs="+", default=[5.0, 10.0, 20.0])
    p.add_argument("--lookaheads", type=float, nargs="+", default=[8.0, 16.0, 32.0])
    p.add_argument("--seeds", type=int, nargs="+", default=[10000, 10001, 10002, 10003])
    p.add_argument("--cap", type=float, default=40.0, help="periods before a run counts as failed")
    args = p.parse_args()
    table = {}
    for threshold in args.thresholds:
        for n in args.lookaheads:
            for seed in args.seeds:
                result = run(threshold, n, seed, args.cap)
                print(json.dumps(result), flush=True)
                table.setdefault((threshold, n), []).append(result["reached_T"])
    print("threshold_deg lookahead reached mean_T(capped)", file=sys.stderr)
    for (threshold, n), times in table.items():
        done = [t for t in times if t is not None]
        mean = np.mean([t if t is not None else args.cap for t in times])
        print(f"{threshold:13g} {n:9g} {len(done)}/{len(times)} {mean:.1f}", file=sys.stderr)


if __name__ == "__main__":
    main()
