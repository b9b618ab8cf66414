"""Where a decision's time goes: cProfile of `bench --decision`'s scene, grouped by job; or, with
--mission, a mission's first periods as `run` runs them, timed job by job (no profiler).

    python tools/profile_decision.py [--box 1.6] [--stepping fast] [--decisions 8]
    python tools/profile_decision.py --mission missions/quickstart.yaml [--periods 3]

Shares are of the profiled time (cProfile adds a little to each Python call, so the Python
overhead is over- rather than under-stated); absolute times come from `jellymission bench
--decision`, not from here.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import pstats

from jellymission.studies.bench import decision_scene, mission_split
from jellymission.swimmer.actions import Action

GROUPS = {  # (file suffix, function) -> job
    ("poisson.py", "solve"): "FFT viscous solve and projection",
    ("poisson.py", "_project"): "FFT viscous solve and projection",
    ("flow.py", "momentum_rhs"): "advection and viscous right-hand side (with the blow-up check)",
    ("flow.py", "_momentum_rhs_square"): "advection and viscous right-hand side (with the blow-up check)",
    ("flow.py", "_momentum_rhs_box"): "advection and viscous right-hand side (with the blow-up check)",
    ("flow.py", "_largest"): "advection and viscous right-hand side (with the blow-up check)",
    ("poisson.py", "pressure"): "pressure for the skin sensor (one inverse FFT)",
    ("metrics.py", "traction_force_torque"): "sensors",
    ("metrics.py", "_stress_samples"): "sensors",
    ("metrics.py", "_traction"): "sensors",
    ("metrics.py", "lagrangian_force_torque"): "sensors",
    ("metrics.py", "_lagrangian"): "sensors",
    ("bell.py", "outer_face"): "sensors",
    ("bell.py", "_outer_face"): "sensors",
    ("coupling.py", "gram"): "implicit coupling: mobility bound and system",
    ("coupling.py", "_system"): "implicit coupling: mobility bound and system",
    ("coupling.py", "_terms"): "implicit coupling: mobility bound and system",
    ("coupling.py", "_minus_h"): "implicit coupling: mobility bound and system",
    ("coupling.py", "_banded"): "implicit coupling: banded or dense solve",
    ("_linalg.py", "solve"): "implicit coupling: banded or dense solve",
    ("delta.py", "spread"): "spread and interpolate (bell and rigid markers)",
    ("delta.py", "interpolate"): "spread and interpolate (bell and rigid markers)",
    ("delta.py", "spread_known"): "spread and interpolate (bell and rigid markers)",
    ("structure.py", "advance"): "spread and interpolate (bell and rigid markers)",
    ("rigid.py", "_feedback"): "rigid feedback",
    ("structure.py", "elastic_forces"): "bell forces (springs, hinges, muscles)",
}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--box", type=float, default=1.6)
    p.add_argument("--stepping", default="fast")
    p.add_argument("--decisions", type=int, default=8)
    p.add_argument("--mission", default=None, help="time this mission's decisions as `run` runs them instead")
    p.add_argument("--periods", type=float, default=3.0, help="with --mission: how many periods to run")
    a = p.parse_args()
    if a.mission is not None:
        print(json.dumps(mission_split(a.mission, a.periods), indent=1))
        return
    swimmer = decision_scene(a.box, a.stepping)
    for _ in range(2):
        swimmer.decide(Action.FORWARD)
    profile = cProfile.Profile()
    profile.enable()
    for _ in range(a.decisions):
        swimmer.decide(Action.FORWARD)
    profile.disable()
    stats = pstats.Stats(profile).stats
    total = sum(v[2] for v in stats.values())  # tottime
    shares: dict[str, float] = {}
    for (file, _, name), v in stats.items():
        job = next((g for (suffix, fn), g in GROUPS.items() if file.endswith(suffix) and name == fn), "other Python")
        shares[job] = shares.get(job, 0.0) + v[2]
    flow = swimmer.flow
    print(f"box {a.box:g}, {swimmer.sim.grid.n}^2, {a.stepping}: {flow.coupling_scheme} dt = {flow.step:g}, "
          f"{swimmer.steps_per_quarter} steps per decision, {total / a.decisions:.3f} s per decision (profiled)")
    for job, t in sorted(shares.items(), key=lambda kv: -kv[1]):
        print(f"  {100 * t / total:5.1f}%  {1e3 * t / (a.decisions * swimmer.steps_per_quarter):6.3f} ms/step  {job}")


if __name__ == "__main__":
    main()
