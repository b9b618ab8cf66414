"""How the swimmer coasts: A0 from rest for a few periods, then A3 (no load), speed per period.

A massless bell has no inertia and no drag of its own: once the loads stop it moves with the
fluid round it, so it slows only as fast as that fluid does. The momentum the loads gave the
fluid spreads by diffusion, on the time (d0/2)^2 / nu (25 T at Re = 100, 2.5 T at Re = 10), and in
two dimensions even then the speed at its centre falls off only like 1/t; the periodic box keeps
the total as a uniform drift, P / (rho L^2), printed alongside. The table shows the decay at
several Reynolds numbers, for the paper's towing loads or (--self-propelled) with their resultant
removed.

    python tools/coasting.py [--swim 4] [--drift 12] [--re 10 100 1000] [--resolution 16]
                             [--self-propelled] [--force-scale 0.8] [--json]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from jellymission.scales import D0, PERIOD
from jellymission.swimmer import FlowParameters, Swimmer
from jellymission.swimmer.actions import Action
from jellymission.swimmer.bell import BellParameters


def coast(swim_periods: int, drift_periods: int, reynolds: float, resolution: int, self_propelled: bool,
          force_scale: float, box: float = 1.6) -> dict:
    """Distance per period along the axis, period by period: swim_periods of A0, then A3."""
    flow = FlowParameters(reynolds=reynolds, resolution=resolution, box=box)
    swimmer = Swimmer(centre=(box / 2, 0.25 * box), flow=flow,
                      bell=BellParameters(self_propelled=self_propelled, force_scale=force_scale))
    speeds, drift = [], []
    previous = swimmer.bell.centre()
    for period in range(swim_periods + drift_periods):
        action = Action.FORWARD if period < swim_periods else Action.DRIFT
        for _ in range(4):
            swimmer.decide(action)
        centre = swimmer.bell.centre()
        speeds.append(float((centre[1] - previous[1]) / D0))
        drift.append(float(swimmer.sim.v.mean() * PERIOD / D0))
        previous = centre
    return {"reynolds": reynolds, "resolution": resolution, "self_propelled": self_propelled,
            "force_scale": force_scale, "swim_periods": swim_periods,
            "speed_d0_per_period": speeds, "box_mean_velocity_d0_per_period": drift}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--swim", type=int, default=4, help="periods of A0 first")
    p.add_argument("--drift", type=int, default=12, help="periods of A3 after")
    p.add_argument("--re", type=float, nargs="+", default=[10.0, 100.0, 1000.0])
    p.add_argument("--resolution", type=int, default=16)
    p.add_argument("--self-propelled", action="store_true")
    p.add_argument("--force-scale", type=float, default=BellParameters().force_scale)
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    runs = [coast(a.swim, a.drift, re, a.resolution, a.self_propelled, a.force_scale) for re in a.re]
    if a.json:
        print(json.dumps(runs, indent=1))
        return
    for run in runs:
        s = np.array(run["speed_d0_per_period"])
        last = s[a.swim - 1]
        print(f"Re {run['reynolds']:g}: last A0 period {last:.3f} d0/T; A3, fraction of it period by period: "
              + " ".join(f"{x / last:.2f}" for x in s[a.swim:])
              + f"; box-mean drift {run['box_mean_velocity_d0_per_period'][-1]:.4f} d0/T")


if __name__ == "__main__":
    main()
