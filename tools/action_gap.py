"""What the data says each action is worth where the choice is hardest: the swimmer already faces its target.

    python tools/action_gap.py [DATASET.h5] [--theta 0.2] [--relabels 10]

For every choice transition (quarter 0, where the action matters) whose |theta| is below --theta,
relabelled as training relabels, it sums the reward over the period that follows (the choice and
the three quarters it commits to) and reports the mean per action, with the progress towards the
target and |theta| at the period's end. Compare the gap between actions with the critic's TD error
(the q1_loss of a policy's curves is half its mean square): a gap well below that error is one the
learned policy cannot resolve from this much data.
"""

from __future__ import annotations

import argparse

import numpy as np

from jellymission.learning import augment, dataset
from jellymission.scales import D0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dataset", nargs="?", default="missions/campaigns/shipped.h5")
    p.add_argument("--theta", type=float, default=0.2, help="largest |theta| (radians) counted as facing the target")
    p.add_argument("--relabels", type=int, default=10)
    a = p.parse_args()
    data = dataset.load(a.dataset)
    rng = np.random.default_rng(0)
    per_action: dict[int, list] = {k: [] for k in range(4)}
    sources: dict[int, set] = {k: set() for k in range(4)}
    for i, e in enumerate(data.episodes):
        for target in augment.relabel_targets(e.rows, a.relabels, rng):
            t = augment.episode_transitions(e.rows, target, "force15", "pressure_skin")
            for k in range(len(t) - 3):
                if t.free[k] or abs(t.s[k, 9]) >= a.theta:
                    continue
                act = int(t.a[k])
                per_action[act].append((t.r[k:k + 4].sum(), t.s[k, 8] - t.s2[k + 3, 8], abs(t.s2[k + 3, 9])))
                sources[act].add((i, k))
    print(f"{a.dataset}: choice transitions with |theta| < {a.theta} rad, {a.relabels} relabels per episode")
    print("action  transitions  decisions  reward over the period  progress / d0  |theta| after")
    for act, v in per_action.items():
        if not v:
            continue
        v = np.array(v)
        print(f"A{act}      {len(v):6d}      {len(sources[act]):6d}      {v[:, 0].mean():+8.3f}             "
              f"{v[:, 1].mean() / D0:+.3f}        {v[:, 2].mean():.3f}")


if __name__ == "__main__":
    main()
