"""Where a decision's time goes: cProfile of `bench --decision`'s scene, grouped by job; or, with
--mission, a mission's first periods as `run` runs them, timed job by job (no profiler).

    python tools/profile_decision.py [--box 1.6] [--stepping fast] [--decisions 8]
    python tools/profile_decision.py --timed [--box 1.6 | --mission FILE] [--decisions 8]
    python tools/profile_decision.py --mission missions/quickstart.yaml [--periods 3]

Shares are of the profiled time (cProfile adds a little to each Python call, so the Python
overhead is over- rather than under-stated); absolute times come from `jellymission bench
--decision`, not from here. --timed runs without the profiler: a clock round each kernel and FFTW
transform only (a microsecond or so each, some 25 a step), in yardstick pairs timed between the
decisions; what the clocks do not see is the Python between the kernels.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import pstats
import time
from collections import Counter

import numpy as np

from jellymission.studies.bench import decision_scene, mission_split, mission_swimmer, yardstick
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


# the kernels a fast step calls, by the module that calls them: (module, names)
TIMED = (
    ("solvers.simulation", ("momentum_rhs", "interpolate", "spread", "advance")),
    ("solvers.poisson", ("_project",)),
    ("solvers.coupling", ("gram", "_system", "_banded", "_terms", "_minus_h", "_drift_rhs", "_add_elastic")),
    ("solvers.rigid", ("_feedback",)),
    ("solvers.structure", ("elastic_forces",)),
    ("solvers.metrics", ("_stress_samples", "_traction", "_lagrangian")),
)


class _Clocked:
    """An FFTW plan, or LAPACK's module, with a clock round the one call a step makes of it."""

    def __init__(self, inner, name, label, spent):
        self._inner, self._name, self._label, self._spent = inner, name, label, spent

    def __getattr__(self, attr):
        target = getattr(self._inner, attr)
        if attr != self._name:
            return target

        def clocked(*args, **kw):
            t = time.perf_counter()
            out = target(*args, **kw)
            self._spent[self._label] += time.perf_counter() - t
            return out
        return clocked


def timed_split(box: float, stepping: str, decisions: int, mission: str | None = None) -> None:
    """Each kernel's and transform's share of a decision in yardstick pairs, without the profiler: in
    the bench scene of `box`, or in the mission's scene (its box, grid, walls and start)."""
    import importlib

    spent: Counter = Counter()

    def clock(module, name):
        f = getattr(module, name)

        def clocked(*args, **kw):
            t = time.perf_counter()
            out = f(*args, **kw)
            spent[name] += time.perf_counter() - t
            return out
        setattr(module, name, clocked)

    for module_name, names in TIMED:
        module = importlib.import_module(module_name)
        for name in names:
            clock(module, name)
    coupling = importlib.import_module("solvers.coupling")
    coupling.lapack = _Clocked(coupling.lapack, "dgbsv", "banded solve (dgbsv)", spent)
    linalg = _Clocked(np.linalg, "solve", "dense solve (fallback)", spent)

    class NumpyWithClockedSolve:
        def __getattr__(self, attr):
            return linalg if attr == "linalg" else getattr(np, attr)
    coupling.np = NumpyWithClockedSolve()
    swimmer = decision_scene(box, stepping) if mission is None else mission_swimmer(mission)[0]
    projector = swimmer.sim._projector
    for plans, label in ((projector._forward, "FFTW forward"), (projector._backward, "FFTW backward")):
        for per_buffer in plans:
            per_buffer[:] = [_Clocked(plan, "execute", label, spent) for plan in per_buffer]
    projector._pressure = _Clocked(projector._pressure, "execute", "FFTW pressure (skin sensor)", spent)
    for _ in range(2):
        swimmer.decide(Action.FORWARD)
    spent.clear()
    pair = yardstick(*swimmer.sim.grid.shape)
    total = pairs = 0.0
    for _ in range(decisions):
        t = time.perf_counter()
        swimmer.decide(Action.FORWARD)
        total += time.perf_counter() - t
        t = time.perf_counter()
        for _ in range(10):
            pair()
        pairs += (time.perf_counter() - t) / 10
    pair_s = pairs / decisions
    print(f"{mission or f'box {box:g}'}, grid {swimmer.sim.grid.shape}, {swimmer.flow.stepping}: {total / decisions * 1e3:.1f} ms a decision, "
          f"{total / decisions / pair_s:.0f} yardstick pairs of {pair_s * 1e3:.3f} ms")
    for label, seconds in sorted(spent.items(), key=lambda kv: -kv[1]):
        print(f"  {seconds / decisions / pair_s:6.1f} pairs  {label}")
    print(f"  {(total - sum(spent.values())) / decisions / pair_s:6.1f} pairs  the rest (Python and numpy between them)")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--box", type=float, default=1.6)
    p.add_argument("--stepping", default="fast")
    p.add_argument("--decisions", type=int, default=8)
    p.add_argument("--mission", default=None, help="time this mission's decisions as `run` runs them instead")
    p.add_argument("--periods", type=float, default=3.0, help="with --mission: how many periods to run")
    p.add_argument("--timed", action="store_true", help="clocks round the kernels instead of the profiler")
    a = p.parse_args()
    if a.timed:
        timed_split(a.box, a.stepping, a.decisions, a.mission)
        return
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
