"""Open-water swimming with one fixed action: speed, heading change and cost (`jellymission swim`)."""

from __future__ import annotations

import time
from typing import Callable

import numpy as np

from ..errors import ConfigError
from ..scales import D0
from ..swimmer.actions import Action
from ..swimmer.bell import BellParameters
from ..swimmer.swimmer import FlowParameters, Swimmer


def swim(action: Action = Action.FORWARD, periods: float = 10, resolution: int = 16, reynolds: float = 100.0,
         regulation: bool = True, bell: BellParameters = BellParameters(), box: float = 1.6, coupling: str | None = None,
         dt: float | None = None, progress: Callable[[int, int], None] | None = None, stepping: str = "reference") -> dict:
    """Swim from rest in the periodic box (side 1.6 = 16 d0 unless told), axis along +y, and summarise the motion.
    coupling and dt default to the stepping preset's for the resolution (jellymission/swimmer/stepping.py)."""
    flow = FlowParameters(reynolds=reynolds, resolution=resolution, box=box, stepping=stepping, dt=dt, coupling=coupling)
    swimmer = Swimmer(centre=(flow.box / 2, 0.35 * flow.box), heading=np.pi / 2, flow=flow, regulation=regulation,
                      bell=bell)
    decisions = int(round(periods * 4))
    if decisions < 1:
        raise ConfigError(f"periods: must be at least 0.25, got {periods}")
    start, heading0 = swimmer.bell.centre(), swimmer.bell.heading()
    headings = [heading0]
    t0 = time.perf_counter()
    for k in range(decisions):
        swimmer.decide(action)
        headings.append(swimmer.bell.heading())
        if progress is not None:
            progress(k + 1, decisions)
    wall = time.perf_counter() - t0
    end = swimmer.bell.centre()
    turned = np.unwrap(headings)
    axis0 = np.array([np.cos(heading0), np.sin(heading0)])
    applied = np.bincount([r.action for r in swimmer.records], minlength=4)
    return {
        "action": f"A{int(action)}",
        "periods": decisions / 4,
        "resolution": resolution,
        "reynolds": reynolds,
        "regulation": regulation,
        "self_propelled": bell.self_propelled,
        "force_scale": bell.force_scale,
        "stepping": flow.stepping,
        "coupling": flow.coupling_scheme,
        "dt": flow.step,
        "speed_d0_per_period": float(np.linalg.norm(end - start) / D0 / (decisions / 4)),
        "axial_displacement_d0": float(np.dot(end - start, axis0) / D0),
        "heading_change_deg": float(np.degrees(turned[-1] - turned[0])),
        "final_position": [float(end[0]), float(end[1])],
        "start_position": [float(start[0]), float(start[1])],
        "applied_actions": applied.tolist(),
        "seconds_per_period": wall / (decisions / 4),
        "markers": len(swimmer.bell.points),
        "grid": swimmer.sim.grid.n,
    }
