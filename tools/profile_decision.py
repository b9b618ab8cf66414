"""Where a decision's time goes: cProfile of `bench --decision`'s scene, grouped by job.

    python tools/profile_decision.py [--box 1.6] [--stepping fast] [--decisions 8]

Shares are of the profiled time (cProfile adds a little to each Python call, so the Python
overhead is over- rather than under-stated); absolute times come from `jellymission bench
--decision`, not from here.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats

from jellymission.studies.bench import decision_scene
from jellymission.swimmer.actions import Action

GROUPS = {  # (file suffix, function) -> job
    ("poisson.py", "solve"): "FFT viscous solve and projection",
    ("poisson.py", "_project"): "FFT viscous solve and projection",
    ("flow.py", "momentum_rhs"): "advection and viscous right-hand side",
    ("poisson.py", "pressure"): "pressure for the skin sensor (one inverse FFT)",
    ("metrics.py", "traction_force_torque"): "skin sensor sampling",
    ("metrics.py", "_stress_samples"): "skin sensor sampling",
    ("bell.py", "outer_face"): "skin sensor sampling",
    ("coupling.py", "gram"): "implicit coupling: mobility bound and system",
    ("coupling.py", "_system"): "implicit coupling: mobility bound and system",
    ("coupling.py", "_terms"): "implicit coupling: mobility bound and system",
    ("coupling.py", "_minus_h"): "implicit coupling: mobility bound and system",
    ("_linalg.py", "solve"): "implicit coupling: dense solve",
    ("delta.py", "spread"): "spread and interpolate (bell and rigid markers)",
    ("delta.py", "interpolate"): "spread and interpolate (bell and rigid markers)",
    ("rigid.py", "feedback"): "rigid feedback",
}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--box", type=float, default=1.6)
    p.add_argument("--stepping", default="fast")
    p.add_argument("--decisions", type=int, default=8)
    a = p.parse_args()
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
