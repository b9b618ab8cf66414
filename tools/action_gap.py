"""What the data says each action is worth where the swimmer faces its target, and what policies choose there.

    python tools/action_gap.py [DATASET.h5] [--policies P.pt ...] [--theta 0.3] [--near 0.25]

The choice states are the transitions whose action matters (quarter 0), relabelled as training
relabels them (10 targets per episode, seed 0, no mirror). Those facing the target (|theta| below
--theta radians) are split into near (d below --near, domain units: 0.25 is 2.5 d0) and far. For
each action the data's discounted return over the next period (4 decisions) and the next six
periods (24), with the six-period return split into its heading (-min(theta^2, 3)), distance
(-B d) and progress (clip(A v, 0, 3)) parts. Then, for each policy file, how often its greedy
action is each action on the same states. A policy that drifts where the data's returns rank
swimming first has learned something the data does not say, or something it says only beyond
six periods.
"""

from __future__ import annotations

import argparse

import numpy as np
import torch

from jellymission.controllers.policy import load_policy
from jellymission.learning import augment, dataset
from jellymission.swimmer.state import RewardConstants

HORIZON = 24
GAMMA = 0.99


def facing(data, theta_max: float, kind: str, sensor: str, relabels: int = 10):
    """States, actions and return parts of the facing choice transitions with six periods of data after them."""
    rng = np.random.default_rng(0)
    c = RewardConstants()
    disc = GAMMA ** np.arange(HORIZON)
    states, actions, parts = [], [], []
    for e in data.episodes:
        for target in augment.relabel_targets(e.rows, relabels, rng):
            t = augment.episode_transitions(e.rows, target, kind, sensor)
            for k in range(len(t) - HORIZON + 1):
                if t.free[k] or abs(t.s[k, 9]) >= theta_max:
                    continue
                nxt = t.s2[k:k + HORIZON]
                heading = -(disc * np.minimum(nxt[:, 9] ** 2, c.theta_cap)).sum()
                distance = -c.b * (disc * nxt[:, 8]).sum()
                total = (disc * t.r[k:k + HORIZON]).sum()
                parts.append((t.r[k:k + 4] @ disc[:4], total, heading, distance, total - heading - distance))
                states.append(t.s[k])
                actions.append(int(t.a[k]))
    return np.array(states), np.array(actions), np.array(parts)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dataset", nargs="?", default="missions/campaigns/shipped.h5")
    p.add_argument("--policies", nargs="*", default=[])
    p.add_argument("--theta", type=float, default=0.3)
    p.add_argument("--near", type=float, default=0.25)
    a = p.parse_args()
    data = dataset.load(a.dataset)
    s, act, parts = facing(data, a.theta, "force15", "pressure_skin")
    groups = {"near": s[:, 8] < a.near, "far": s[:, 8] >= a.near}
    print(f"{a.dataset}: choice states facing the target (|theta| < {a.theta} rad), near = d < {a.near}")
    print("group  action  n     1-period  6-period = heading + distance + progress")
    for name, g in groups.items():
        for k in range(4):
            m = g & (act == k)
            if m.any():
                v = parts[m].mean(0)
                print(f"{name:5s}  A{k}     {m.sum():4d}  {v[0]:+7.2f}   {v[1]:+7.2f}  = {v[2]:+7.2f} {v[3]:+7.2f} {v[4]:+7.2f}")
    for path in a.policies:
        pol = load_policy(path)
        # the same transitions, in the policy's own state kind and sensor
        ps, _, _ = facing(data, a.theta, pol.state_kind, pol.sensor)
        with torch.no_grad():
            greedy = pol.network(torch.as_tensor((ps - pol.mean) / pol.std, dtype=torch.float32)).argmax(1).numpy()
        shares = {name: np.bincount(greedy[g], minlength=4) for name, g in groups.items()}
        print(f"{pol.name}: greedy A0/A1/A2/A3, near {'/'.join(map(str, shares['near']))}, "
              f"far {'/'.join(map(str, shares['far']))}")


if __name__ == "__main__":
    main()
