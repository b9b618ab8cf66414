"""Grid convergence of the forward speed: A0 from rest for a few periods on d0/16, d0/32, d0/64.

The box is 0.8 (8 d0) so that d0/64 fits in a 512^2 grid; each grid steps with its default
coupling and dt (jellymission.swimmer.stepping). Prints the distance swum per period, the change from the
next coarser grid, and the observed order (with a Richardson estimate if it is at least 0.5)
when three grids ran.
d0/64 takes about two and a half minutes on one core.

--towed F replaces the swimmer by the bell held in shape by its own stiffness and pulled along
its axis by a steady force F spread evenly over its markers (0.0085 is the pull stroke's mean
net load), with no muscles: the drag and added mass of the bell's shape alone.

    python tools/swim_convergence.py [--periods 3] [--resolutions 16 32 64] [--self-propelled]
                                     [--force-scale S] [--towed F] [--json]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from jellymission.studies.swim import swim
from jellymission.swimmer.actions import Action
from jellymission.swimmer.bell import BellParameters


def towed(force: float, periods: float, resolution: int, reynolds: float, box: float) -> dict:
    """Distance per period of the unactuated bell under a steady uniform pull, from rest."""
    import time

    from jellymission.scales import D0, PERIOD
    from jellymission.swimmer import RHO, FlowParameters
    from jellymission.swimmer.bell import Bell
    from solvers import Fluid, Loads, Simulation

    flow = FlowParameters(reynolds=reynolds, resolution=resolution, box=box)
    grid = flow.grid()
    bell = Bell(grid.h, (box / 2, 0.35 * box))
    n = len(bell.points)
    bell.body.loads = Loads(np.arange(n), -1, -1, np.array([0.0, 1.0]), np.full(n, force / n))
    sim = Simulation(grid, Fluid(RHO, flow.mu), flow.step, [bell.body], coupling=flow.coupling_scheme)
    start = bell.centre()
    t0 = time.perf_counter()
    sim.run(int(round(periods * PERIOD / flow.step)))
    return {"resolution": resolution, "speed_d0_per_period": float(np.linalg.norm(bell.centre() - start) / D0 / periods),
            "seconds_per_period": (time.perf_counter() - t0) / periods}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--periods", type=float, default=3.0)
    p.add_argument("--resolutions", type=int, nargs="+", default=[16, 32, 64])
    p.add_argument("--box", type=float, default=0.8)
    p.add_argument("--re", type=float, default=100.0)
    p.add_argument("--self-propelled", action="store_true")
    p.add_argument("--force-scale", type=float, default=BellParameters().force_scale)
    p.add_argument("--towed", type=float, default=None, metavar="F", help="steady pull instead of the muscles")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    if a.towed is not None:
        runs = [towed(a.towed, a.periods, r, a.re, a.box) for r in a.resolutions]
    else:
        bell = BellParameters(self_propelled=a.self_propelled, force_scale=a.force_scale)
        runs = [swim(Action.FORWARD, a.periods, r, a.re, box=a.box, bell=bell)
                for r in a.resolutions]
    speeds = np.array([r["speed_d0_per_period"] for r in runs])
    result = {"periods": a.periods, "box": a.box, "reynolds": a.re, "self_propelled": a.self_propelled,
              "force_scale": a.force_scale, "towed": a.towed,
              "resolutions": a.resolutions, "speed_d0_per_period": speeds.tolist(),
              "seconds_per_period": [r["seconds_per_period"] for r in runs]}
    if len(speeds) == 3 and (speeds[1] - speeds[0]) * (speeds[2] - speeds[1]) > 0:
        ratio = (speeds[1] - speeds[0]) / (speeds[2] - speeds[1])
        order = float(np.log(ratio) / np.log(a.resolutions[1] / a.resolutions[0]))
        result["observed_order"] = order
        if order >= 0.5:  # below that the grids are not in the asymptotic range and the estimate is noise
            result["richardson_speed"] = float(speeds[2] + (speeds[2] - speeds[1]) / (ratio - 1))
    if a.json:
        print(json.dumps(result))
        return
    what = f"towed by {a.towed:g}" if a.towed is not None else "A0"
    print(f"{what} from rest, {a.periods:g} periods, box {a.box:g}, Re = {a.re:g}")
    print(f"{'d0/h':>5} {'d0/T':>7} {'vs coarser':>11} {'s/period':>9}")
    for k, r in enumerate(runs):
        change = "" if k == 0 else f"{speeds[k] / speeds[k - 1] - 1:+.1%}"
        print(f"{r['resolution']:>5} {speeds[k]:>7.4f} {change:>11} {r['seconds_per_period']:>9.1f}")
    if "richardson_speed" in result:
        print(f"observed order {result['observed_order']:.2f}, Richardson estimate {result['richardson_speed']:.4f} d0/T")
    elif "observed_order" in result:
        print(f"observed order {result['observed_order']:.2f}: not in the asymptotic range, no extrapolation")


if __name__ == "__main__":
    main()
