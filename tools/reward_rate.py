"""How much of the training reward each controller earned per decision in an evaluation's runs.

    python tools/reward_rate.py EVAL_DIR [--pilot-radius 0.4] [--baseline heading]

Each run's rows are scored with the reward the policies were trained on, seen through the pilot the
run steered to at each decision (the pilot view of `jellymission train --pilot-radius`):
-w min(theta^2, 3) + clip(A v, 0, 3) - B min(d, R), with v the progress towards that decision's pilot.
If the rule controller earns more of the learners' own reward than the learners do, the reward is not
what holds them back: they have not found the policy it asks for.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

from jellymission.swimmer.state import RewardConstants, geometry


def parts(run: dict, radius: float, c: RewardConstants = RewardConstants()) -> np.ndarray:
    """(decisions, 3): heading, progress and distance parts of the reward, per decision of the run."""
    rows, pilots = np.array(run["rows"]), np.array(run["pilots"])
    out = []
    for k, pilot in enumerate(pilots):
        before, _ = geometry(rows[k:k + 1], pilot)
        after, theta = geometry(rows[k + 1:k + 2], pilot)
        out.append((-c.heading * min(theta[0] ** 2, c.theta_cap),
                    np.clip(c.a * (before[0] - after[0]), 0.0, c.progress_cap), -c.b * min(after[0], radius)))
    return np.array(out).reshape(-1, 3)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("eval_dir", type=Path)
    p.add_argument("--pilot-radius", type=float, default=0.4)
    p.add_argument("--baseline", default="heading")
    a = p.parse_args()
    by = defaultdict(dict)
    for path in sorted((a.eval_dir / "runs").glob("*.json")):
        run = json.loads(path.read_text())
        by[run["name"]][run["layout"]["seed"]] = parts(run, a.pilot_radius).mean(axis=0)
    base = by.get(a.baseline, {})
    print("| controller | runs | heading | progress | distance | total | total - baseline's, paired |")
    print("|---|---|---|---|---|---|---|")
    for name, runs in sorted(by.items()):
        v = np.array(list(runs.values()))
        common = [s for s in runs if s in base]
        paired = np.mean([runs[s].sum() - base[s].sum() for s in common]) if common else float("nan")
        print(f"| {name} | {len(runs)} | {v[:, 0].mean():+.3f} | {v[:, 1].mean():+.3f} | {v[:, 2].mean():+.3f} "
              f"| {v.sum(axis=1).mean():+.3f} | {paired:+.3f} ({len(common)}) |")


if __name__ == "__main__":
    main()
