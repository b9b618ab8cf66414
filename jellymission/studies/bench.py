"""Solver throughput on the benchmark scene, and the cost of one decision, both measured against the
yardstick FFT pair (docs/design.md, the command line).

The scene is what a mission step costs: the bell swimming with A0 (159 markers at d0/32, 79
at d0/16), a rigid circle of diameter d0 and a straight wall across the box, all sampled at
h/2, at rho = 100, mu = 0.005, dt = 1e-3 in the 1.6-wide box. The yardstick is one scipy.fft.rfft2 + irfft2 of a float64 array of the same
grid with workers=1, whatever FFT the solver itself uses; both are timed in this process so
the ratio survives a noisy machine.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ConfigError
from ..geometry import World, random_cave
from ..scales import D0, PERIOD, QUARTER
from ..swimmer.actions import FORCES, Action

if TYPE_CHECKING:  # the solver is imported where a benchmark runs: `validate` reads the estimate below without it
    from solvers import Simulation

    from ..swimmer.swimmer import Swimmer

BOX = 1.6
DT = 1e-3


def steady_allocator() -> None:
    """Keep freed large blocks in glibc's heap instead of returning them to the OS.

    scipy's FFT allocates its output on every call; in a fresh process glibc maps those
    blocks anew each time and the page faults add ~50% to a 512^2 pair, an amount that then
    depends on the allocator's history. With trimming and mmap off, both the yardstick and
    the step measure arithmetic, which is the comparison we want (and the stricter one).
    """
    name = ctypes.util.find_library("c")
    if not name:
        return
    libc = ctypes.CDLL(name)
    if hasattr(libc, "mallopt"):
        m_trim_threshold, m_mmap_threshold = -1, -3
        libc.mallopt(m_mmap_threshold, 1 << 30)
        libc.mallopt(m_trim_threshold, (1 << 31) - 1)


def _interleaved_medians_ms(fns, repeats: int, block: int = 10) -> list[float]:
    """Median time of each function over `repeats` calls, made in alternating blocks of `block`
    back-to-back calls: each function runs warm, as it does in use, while a slow spell of a
    shared machine falls on all of them alike and leaves their ratio in place."""
    times: list[list[float]] = [[] for _ in fns]
    while len(times[0]) < repeats:
        for j, fn in enumerate(fns):
            for _ in range(block):
                t0 = time.perf_counter()
                fn()
                times[j].append(time.perf_counter() - t0)
    return [float(np.median(t) * 1e3) for t in times]


def scene(n: int, threads: int = 1, extra_markers: int = 0, ny: int | None = None) -> Simulation:
    """The benchmark scene on an n^2 grid (n x ny: the same cells, the box BOX wide and ny h tall, the
    scene centred in y); `extra_markers` adds a rigid cloud for marker scaling."""
    from solvers import Fluid, Grid, RigidBoundary, Simulation

    from ..swimmer.bell import Bell, BellParameters

    grid = Grid(n, BOX, ny)
    h = grid.h
    mid = grid.ly / 2  # 0.8 in the square box, as it always was
    # stiffness sets only stability, not cost: at dt = 1e-3 explicit coupling holds the
    # authors' bending on d0/16 only, so soften the bell on finer grids (h^5 for bending)
    soften = min(1.0, (h / (D0 / 16)) ** 5)
    defaults = BellParameters()
    params = BellParameters(bending=defaults.bending * soften, stretching=defaults.stretching * min(1.0, soften * 32))
    bell = Bell(h, (0.8, mid), params=params)
    bell.set_forces(*FORCES[Action.FORWARD])

    m = int(np.ceil(np.pi * D0 / (h / 2)))
    tc = np.linspace(0, 2 * np.pi, m, endpoint=False)
    circle = RigidBoundary("circle", np.c_[0.4 + 0.5 * D0 * np.cos(tc), mid + 0.5 * D0 * np.sin(tc)])
    wy = np.arange(0.0, grid.ly, h / 2)
    wall = RigidBoundary("wall", np.c_[np.full_like(wy, 1.2), wy])
    rigids = [circle, wall]
    if extra_markers:
        # a rigid cloud kept a bell width clear of the bell: rigid markers inside the kernel of an
        # elastic body hold it in place, which the swimmer's own checks refuse
        rng = np.random.default_rng(0)
        cloud = rng.uniform(0.05, np.array(grid.lengths) - 0.05, size=(3 * extra_markers, 2))
        cloud = cloud[np.linalg.norm(cloud - bell.centre(), axis=1) > 1.5 * D0][:extra_markers]
        rigids.append(RigidBoundary("cloud", cloud))
    sim = Simulation(grid, Fluid(100.0, 0.005), DT, [bell.body], rigids, threads=threads)
    # a background of eddies at swimming speed, so the upwind branches see mixed signs as in a
    # developed flow rather than the perfectly predictable zeros of fluid at rest
    k = 2 * np.pi * 4 / BOX
    u = 0.05 * np.sin(k * grid.faces(0))[:, None] * np.cos(k * grid.centres(1))[None, :]
    v = -0.05 * np.cos(k * grid.centres(0))[:, None] * np.sin(k * grid.faces(1))[None, :]
    sim.set_velocity(u, v)
    return sim


def yardstick(n: int, ny: int | None = None):
    """One scipy rfft2 + irfft2 pair of an n^2 (or n x ny) float64 array, workers=1."""
    import scipy.fft

    a = np.random.default_rng(0).standard_normal((n, n if ny is None else ny))
    return lambda: scipy.fft.irfft2(scipy.fft.rfft2(a, workers=1), s=a.shape, workers=1)


def bench(n: int, threads: int = 1, steps: int = 60, warmup: int = 10, extra_markers: int = 0,
          ny: int | None = None) -> dict:
    """`grid` in the result is n for a square, [n, ny] for a rectangle."""
    steady_allocator()
    sim = scene(n, threads, extra_markers, ny)
    ny = sim.grid.ny
    for _ in range(warmup):  # compiles or loads the Numba cache, lets AB2 start
        sim.step()
    pair = yardstick(n, ny)
    for _ in range(3):
        pair()
    step_ms, fft_ms = _interleaved_medians_ms([sim.step, pair], steps)
    markers = sum(len(s.points) for s in sim.structures)
    return {
        "grid": n if ny == n else [n, ny],
        "box": BOX if ny == n else [BOX, sim.grid.ly],
        "h": sim.grid.h,
        "d0_over_h": D0 / sim.grid.h,
        "markers": markers,
        "threads": sim.threads,
        "fft": f"fftw-{sim.fft_effort}",
        "dt": DT,
        "fft_pair_ms": fft_ms,
        "step_ms": step_ms,
        "ratio_step_to_fft_pair": step_ms / fft_ms,
        "ns_per_cell_step": step_ms * 1e6 / (n * ny),
        "seconds_per_period": step_ms * 1e-3 * PERIOD / DT,
    }


DECISION_BOXES = (1.6, 3.2)


def decision_scene(box: float, stepping: str) -> Swimmer:
    """The bell as a mission decides: sensors on, rigid markers present, at d0/16.

    1.6 box (256^2): a straight wall 1 d0 from the bell's centre, along its axis (the wall
    study's nearest case). 3.2 box (512^2): the bell at the start of a seeded random cave with
    a loop whose boundary, sampled at h/2, is about 6000 markers.
    """
    from solvers import RigidBoundary

    from ..swimmer.swimmer import FlowParameters, Swimmer

    if box not in DECISION_BOXES:
        raise ConfigError(f"box: must be one of {', '.join(map(str, DECISION_BOXES))}, got {box:g}")
    flow = FlowParameters(box=box, resolution=16, stepping=stepping)
    h = flow.grid().h
    if box == 1.6:
        centre = np.array([0.8, 0.56])
        y = np.arange(0.0, box, h / 2)
        rigids = [RigidBoundary("wall", np.c_[np.full_like(y, centre[0] + D0), y])]
    else:
        cave = random_cave(0, size=3.0, corridors=18, loop=True)
        world = World(domain=(0.0, 0.0, box, box), cave=cave.polygon, start=cave.start)
        centre = np.asarray(cave.start)
        rigids = [RigidBoundary("cave", world.boundary_points(h / 2))]
    return Swimmer(centre, np.pi / 2, flow, rigids=rigids)


def mission_swimmer(path, box=None, alone: bool = False) -> tuple[Swimmer, object]:
    """The bells as the mission's run builds them (FluidBody): its scene's fluid box, rigid markers and
    starts; `box` replaces the mission's solver.box (3.2, say, for the box a cave had before tight boxes);
    `alone`: a team's first bell without the others, in the same box."""
    from ..mission import Mission
    from ..mission.run import make_body

    mission = Mission.from_yaml(path)
    if box is not None or alone:
        document = mission.spec.model_dump(mode="json", exclude_unset=True)
        if box is not None:
            document["solver"] = {**document.get("solver", {}), "box": box}
        if alone:
            box_as_run = mission.scene.flow.box
            document["solver"] = {**document.get("solver", {}),
                                  "box": box_as_run if np.isscalar(box_as_run) else list(box_as_run)}
            document["swimmer"] = document.pop("swimmers")[0]
            document["swimmer"].pop("policy", None), document["swimmer"].pop("target", None)
        mission = Mission.from_dict(document, base_dir=mission.base_dir)
    scene = mission.scene
    if scene.flow is None:
        raise ConfigError(f"--mission: {path} has dynamics: kinematic; a decision's cost needs the fluid")
    return make_body(scene).swimmer, scene


def alternating_medians(swimmers: dict, decisions: int = 6, warmup: int = 2) -> dict:
    """Median seconds of an A0 decision of each swimmer, decisions alternating between them so that a slow
    spell of a shared machine falls on all: the ratios survive it where the seconds do not."""
    for swimmer in swimmers.values():
        for _ in range(warmup):
            swimmer.decide(Action.FORWARD)
    seconds = {k: [] for k in swimmers}
    for _ in range(decisions):
        for k, swimmer in swimmers.items():
            t0 = time.perf_counter()
            swimmer.decide(Action.FORWARD)
            seconds[k].append(time.perf_counter() - t0)
    return {k: float(np.median(v)) for k, v in seconds.items()}


def bench_decision_mission(path, decisions: int = 6, warmup: int = 2, against=None) -> dict:
    """bench_decision in a mission's own scene (its box, grid and markers). With `against` (a solver.box
    value) the same mission in that box is timed in the same process, decisions alternating between
    the two, and `ratio_to_against` is this box's seconds per decision over that one's."""
    steady_allocator()
    runs = [mission_swimmer(path)] + ([mission_swimmer(path, against)] if against is not None else [])
    team = len(runs[0][0].bells) > 1
    if team:  # a team's decision against its first bell's alone, in the same box
        runs.append(mission_swimmer(path, alone=True))
    for swimmer, _ in runs:
        for _ in range(warmup):
            _forward(swimmer)
    pairs = [yardstick(*sw.sim.grid.shape) for sw, _ in runs]
    for pair in pairs:
        for _ in range(3):
            pair()
    seconds = [[] for _ in runs]
    pair_ms = [[] for _ in runs]
    for _ in range(decisions):  # alternate, so a slow spell of a shared machine falls on both
        for k, (swimmer, _) in enumerate(runs):
            t0 = time.perf_counter()
            _forward(swimmer)
            seconds[k].append(time.perf_counter() - t0)
            pair_ms[k] += _interleaved_medians_ms([pairs[k]], 20, block=20)
    results = []
    for k, (swimmer, scene) in enumerate(runs):
        grid, flow = swimmer.sim.grid, swimmer.flow
        s, fft_ms = float(np.median(seconds[k])), float(np.median(pair_ms[k]))
        results.append({
            "mission": str(path), "box": flow.box if flow.square else list(flow.box), "box_rule": scene.box_rule,
            "grid": [grid.nx, grid.ny], "cells": grid.nx * grid.ny, "d0_over_h": flow.resolution,
            "stepping": flow.stepping, "coupling": flow.coupling_scheme, "dt": flow.step,
            "steps_per_decision": swimmer.steps_per_quarter,
            "markers": sum(len(b.points) for b in swimmer.bells) + sum(len(w.points) for w in swimmer.sim.rigids),
            "bells": len(swimmer.bells),
            "decisions_timed": decisions, "fft_pair_ms": fft_ms, "seconds_per_decision": s,
            "decision_in_fft_pairs": s * 1e3 / fft_ms, "step_ms": s * 1e3 / swimmer.steps_per_quarter,
            "ns_per_cell_step": s * 1e9 / swimmer.steps_per_quarter / (grid.nx * grid.ny),
            "seconds_per_period": s * PERIOD / QUARTER,
        })
    out = results[0]
    # where a decision goes as `run` runs this mission: its first 2 periods with every job of the loop
    split = mission_split(path)
    out.update(split, split_fft_pairs={k: v / out["fft_pair_ms"] for k, v in split["split_ms"].items()})
    if against is not None:
        out["against"] = results[1]
        out["ratio_to_against"] = out["seconds_per_decision"] / results[1]["seconds_per_decision"]
    if team:
        out["one_bell"] = results[-1]
        out["ratio_to_one_bell"] = out["seconds_per_decision"] / results[-1]["seconds_per_decision"]
    return out


def _forward(swimmer: Swimmer) -> None:
    """One A0 decision of every bell."""
    swimmer.decide_all([Action.FORWARD] * len(swimmer.bells))


# CPU-time model of a mission (validate's estimate): seconds = START_S + decisions x (steps_per_decision x
# (cells x CELL_NS + markers x MARKER_NS) x 1e-9 + DECISION_S), four decisions a period. A step's FFTs and
# Numba passes grow with the cells (up to log N), the spreading, interpolation and feedback of every rigid
# and bell marker with the markers; DECISION_S is a decision's sensing, planning and controller; START_S
# the imports, the compiled kernels' loading, the FFTW plans and the outputs written at the end. A
# kinematic preview has no fluid: START_S + decisions x KINEMATIC_DECISION_S. The inputs are the ones
# `bench_decision_mission` reports (mission_cost_terms; tests/test_inputs.py checks they agree). Fitted by
# `python tools/estimate_check.py --fit` on the CPU time (user + sys) of 16 runs: the shipped missions cut
# to 3-12 periods and whole, boxes of 128^2 to 512^2, 375 x 480 and 432 x 441, 200 to 4600 markers, and
# the kinematic preview; the median where a case ran more than once, on 2 cores shared with other jobs.
# Every case within 25% (docs/missions/estimate.md has the table).
CELL_NS = 18.1
MARKER_NS = 464.0
START_S = 3.4
DECISION_S = 0.0069
KINEMATIC_DECISION_S = 0.0033


def mission_cost_terms(scene) -> dict:
    """The model's inputs for a mission's scene, as the run's swimmer will have them: the fluid grid's
    cells, every marker (the bell's and the world's rigid ones) and the solver steps per decision
    (T/4 over dt); zeros for a kinematic preview."""
    flow = scene.flow
    if flow is None:
        return {"grid": None, "cells": 0, "markers": 0, "steps_per_decision": 0, "bells": len(scene.starts)}
    from ..swimmer.shape import body_frame_points

    grid = flow.grid()
    return {"grid": [grid.nx, grid.ny], "cells": grid.nx * grid.ny,
            "markers": len(scene.markers) + len(scene.starts) * len(body_frame_points(grid.h)),
            "steps_per_decision": int(round(QUARTER / flow.step)), "bells": len(scene.starts)}


def estimate_cpu_seconds(cells: int, markers: int, steps_per_decision: int, periods: float, bells: int = 1) -> float:
    """CPU seconds of a mission of `periods` periods (cells = 0: a kinematic preview); a team's bells each
    sense, plan and steer."""
    decisions = periods * PERIOD / QUARTER
    if cells == 0:
        return START_S + decisions * KINEMATIC_DECISION_S * bells
    fluid = steps_per_decision * (cells * CELL_NS + markers * MARKER_NS) * 1e-9
    return START_S + decisions * (fluid + DECISION_S * bells)


def format_seconds(seconds: float) -> str:
    """A duration as a person reads it: 40 s, 3.5 min, 2.1 h."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 90 * 60:
        return f"{seconds / 60:.1f} min" if seconds < 600 else f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


SPLIT = ("fluid", "coupling", "sensing", "planning", "control", "recording")


@contextlib.contextmanager
def _timed(methods: dict):
    """Time every call of the given class methods ({(class, name): key}) while the block runs; yields the
    seconds and calls per key. The classes are restored after."""
    seconds = {key: 0.0 for key in methods.values()}
    calls = {key: 0 for key in methods.values()}
    first = {}
    originals = {}
    for (cls, name), key in methods.items():
        fn = originals[cls, name] = getattr(cls, name)

        def timed(*args, _fn=fn, _key=key, **kwargs):
            t0 = time.perf_counter()
            first.setdefault(_key, t0)
            try:
                return _fn(*args, **kwargs)
            finally:
                seconds[_key] += time.perf_counter() - t0
                calls[_key] += 1
        setattr(cls, name, timed)
    try:
        yield seconds, calls, first
    finally:
        for (cls, name), fn in originals.items():
            setattr(cls, name, fn)


def _swimmer_jobs() -> dict:
    """The swimmer's and the solver's methods a split times."""
    from solvers import Simulation
    from solvers.coupling import ImplicitElastic

    from ..swimmer.swimmer import Swimmer

    return {(Swimmer, "decide_all"): "decide", (Simulation, "step"): "step", (ImplicitElastic, "force"): "coupling"}


def _swimmer_split(seconds: dict, decisions: int) -> dict:
    """fluid (the step less the coupling), coupling, sensing (the decision less its steps), ms a decision."""
    return {"fluid": (seconds["step"] - seconds["coupling"]) * 1e3 / decisions,
            "coupling": seconds["coupling"] * 1e3 / decisions,
            "sensing": (seconds["decide"] - seconds["step"]) * 1e3 / decisions}


def decision_split(swimmer: Swimmer, decisions: int = 4) -> dict:
    """Where a decision of the bench scene goes, ms a decision: fluid, coupling and sensing (the scene
    has no navigator, controller or recording: those are 0 here; `mission_split` times them)."""
    with _timed(_swimmer_jobs()) as (seconds, _, _):
        for _ in range(decisions):
            swimmer.decide(Action.FORWARD)
    return {**_swimmer_split(seconds, decisions), "planning": 0.0, "control": 0.0, "recording": 0.0}


def mission_split(path, periods: float = 2.0) -> dict:
    """Where a decision goes as `run` runs the mission (navigator, controller, recording, checkpoints,
    outputs) for its first `periods`, ms a decision: fluid, coupling, sensing (the sensors and the
    decision's records), planning (the navigator), control (the controller) and recording (the log,
    the watch, checkpoints and vorticity frames). Start-up (kernels, FFTW plans, the scene) and the
    outputs written once at the end (summary, trajectory, recording.rrd, map.png) are given apart, in
    seconds."""
    from ..episode import Episode
    from ..mission import Mission
    from ..mission.run import MissionRun

    mission = Mission.from_yaml(path)
    spec = mission.spec
    mission = Mission(spec.model_copy(update={"limits": spec.limits.model_copy(update={"periods": periods})}),
                      mission.base_dir)
    jobs = {**_swimmer_jobs(), (Episode, "sense"): "planning", (Episode, "control"): "control",
            (MissionRun, "_finish"): "outputs"}
    with tempfile.TemporaryDirectory() as tmp, _timed(jobs) as (seconds, calls, first):
        t0 = time.perf_counter()
        mission.run(Path(tmp) / "out", progress=False)
        total = time.perf_counter() - t0
    n = max(calls["decide"], 1)
    startup = first.get("planning", t0) - t0
    recording = total - startup - seconds["outputs"] - seconds["decide"] - seconds["planning"] - seconds["control"]
    split = {**_swimmer_split(seconds, n), "planning": seconds["planning"] * 1e3 / n,
             "control": seconds["control"] * 1e3 / n, "recording": recording * 1e3 / n}
    return {"split_ms": split, "split_decisions": n, "startup_seconds": startup,
            "outputs_seconds": seconds["outputs"]}


def bench_decision(box: float = 1.6, stepping: str = "fast", decisions: int = 6, warmup: int = 2) -> dict:
    """Seconds per decision (T/4) and the same in yardstick FFT pairs of the decision's grid.

    Each timed decision is followed by a block of yardstick pairs, so a slow spell of a shared
    machine falls on both and their ratio survives it; medians over the decisions and pairs.
    """
    steady_allocator()
    swimmer = decision_scene(box, stepping)
    for _ in range(warmup):  # compiles or loads the Numba cache, starts AB2 and the stroke
        swimmer.decide(Action.FORWARD)
    n = swimmer.sim.grid.n
    pair = yardstick(n)
    for _ in range(3):
        pair()
    decision_s, pair_ms = [], []
    for _ in range(decisions):
        t0 = time.perf_counter()
        swimmer.decide(Action.FORWARD)
        decision_s.append(time.perf_counter() - t0)
        pair_ms += _interleaved_medians_ms([pair], 20, block=20)
    seconds = float(np.median(decision_s))
    fft_ms = float(np.median(pair_ms))
    split = decision_split(swimmer)
    flow = swimmer.flow
    return {
        "box": box,
        "grid": n,
        "d0_over_h": flow.resolution,
        "stepping": stepping,
        "coupling": flow.coupling_scheme,
        "dt": flow.step,
        "steps_per_decision": swimmer.steps_per_quarter,
        "markers": len(swimmer.bell.points) + sum(len(w.points) for w in swimmer.sim.rigids),
        "bell_markers": len(swimmer.bell.points),
        "decisions_timed": decisions,
        "fft_pair_ms": fft_ms,
        "seconds_per_decision": seconds,
        "decision_in_fft_pairs": seconds * 1e3 / fft_ms,
        "step_ms": seconds * 1e3 / swimmer.steps_per_quarter,
        "seconds_per_period": seconds * PERIOD / QUARTER,
        # where a decision goes, ms (further decisions, timed job by job; the scene has no navigator,
        # controller or recording), and the same in yardstick pairs
        "split_ms": split,
        "split_fft_pairs": {k: v / fft_ms for k, v in split.items()},
    }
