"""What a finished run reports: summary.json (DESIGN section 7 keys and the run's provenance) and the
columns of trajectory.csv."""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from ..scales import D0, PERIOD
from ..swimmer.state import COL
from .outputs import versions

PREVIEW_NOTE = ("dynamics: kinematic is a planning preview without any fluid: a point that swims 0.45 d0/T and "
                "turns at most 4.5 degrees per T/4; no actions, forces or flow")


def summarise(run, status: str, message: str | None, wall_seconds: float) -> dict:
    spec, scene = run.spec, run.scene
    rows = np.array(run.rows)
    centres = rows[:, [COL["centre_x"], COL["centre_y"]]]
    t_end = float(rows[-1, COL["time"]])
    if run.fluid:
        path = float(np.sum(np.hypot(*np.diff(centres, axis=0).T)))
        applied = rows[1:, COL["action"]].astype(int)
        chosen = rows[1:, COL["chosen"]].astype(int)
    else:
        track = np.asarray(run.body.swimmer.track)
        path = float(np.sum(np.hypot(*np.diff(track, axis=0).T)))
        applied = chosen = np.zeros(0, dtype=int)
    coverage = float(run.navigator.seen.coverage)
    returned_home = spec.kind == "explore" and status == "home"
    reached = (status == "arrived") if spec.kind == "navigate" else (returned_home and coverage >= 1.0 - 1e-12)
    wall = [scene.world.wall_distance(c) for c in centres]
    periods = t_end / PERIOD
    summary = {
        "mission": spec.name,
        "kind": spec.kind,
        "dynamics": spec.dynamics,
        "preview_only": not run.fluid,
        "status": status,
        "reached": bool(reached),
        "t_over_T": periods,
        "path_length_d0": path / D0,
        "min_wall_distance_d0": float(min(wall)) / D0 if np.isfinite(min(wall)) else None,
        "coverage": coverage,
        "returned_home": bool(returned_home),
        "explored_at_T": run.explored_at,
        "actions": {f"A{a}": int(np.sum(applied == a)) for a in range(4)},
        "chosen_actions": {f"A{a}": int(np.sum(chosen == a)) for a in range(4)},
        "decisions": len(rows) - 1,
        "wall_seconds": wall_seconds,
        "wall_seconds_per_period": wall_seconds / periods if periods > 0 else None,
        "seed": spec.seed,
        "start": [float(v) for v in scene.start],
        "target": None if scene.target is None else [float(v) for v in scene.target],
        "final_position": [float(v) for v in centres[-1]],
        "policy": _policy(run),
        "sensor": spec.swimmer.sensor,
        "solver": _solver(run),
        "boundary_markers": len(scene.markers),
        "versions": versions(),
    }
    if run.fluid:
        gaps = _bell_gaps(run)
        summary["min_bell_wall_gap_d0"] = None if gaps is None else float(gaps.min()) / D0
    else:
        summary["note"] = PREVIEW_NOTE
        summary["crossings"] = int(run.body.swimmer.crossings)
        summary["contacts"] = int(run.body.swimmer.contacts)
    if message is not None:
        summary["message"] = message
    return summary


def _policy(run) -> dict:
    if not run.fluid:
        return {"name": None, "note": "the kinematic preview steers straight at the pilot; the policy is not used"}
    c = run.controller
    described = {"name": getattr(c, "name", type(c).__name__)}
    for key in ("threshold_deg", "lookahead"):
        if hasattr(c, key):
            described[key] = getattr(c, key)
    if run.spec.policy != described["name"]:
        described["spec"] = run.spec.policy
    return described


def _solver(run) -> dict | None:
    flow = run.scene.flow
    if flow is None:
        return None
    grid = flow.grid()
    box = flow.box if flow.square else list(flow.box)
    return {"box": box, "grid": grid.n if grid.square else [grid.nx, grid.ny], "box_rule": run.scene.box_rule,
            "h": grid.h, "resolution": flow.resolution, "reynolds": flow.reynolds,
            "stepping": flow.stepping, "coupling": flow.coupling_scheme, "dt": flow.step,
            "origin": [float(v) for v in run.scene.origin], "flow": asdict(flow)}


def _bell_gaps(run) -> np.ndarray | None:
    """Least distance from any bell marker to any boundary marker, per state (world frame)."""
    markers = run.scene.markers
    if not len(markers):
        return None
    from scipy.spatial import cKDTree

    tree = cKDTree(markers + run.scene.origin)
    return np.array([tree.query(shape)[0].min() for shape in run.shapes])


def trajectory_columns(run) -> dict[str, list]:
    """One row per state k: where the swimmer is at t_k, what it felt over the quarter that ended there,
    and the decision taken from it (mode, pilot, goal, the action applied from t_k to t_k+1)."""
    rows = np.array(run.rows)
    n = len(rows)
    sensor = "lag" if run.spec.swimmer.sensor == "lagrangian" else "skin"
    axis = rows[:, [COL["apex_x"], COL["apex_y"]]] - rows[:, [COL["centre_x"], COL["centre_y"]]]
    heading = np.degrees(np.arctan2(axis[:, 1], axis[:, 0]))
    pad = lambda values: list(values) + [np.nan] * (n - len(values))
    nxt = lambda name: pad(rows[1:, COL[name]]) if run.fluid else [np.nan] * n
    pilots, goals = np.array(run.pilots).reshape(-1, 2), np.array(run.goals).reshape(-1, 2)
    gaps = _bell_gaps(run) if run.fluid else None
    columns = {
        "decision": list(range(n)),
        "t_over_T": list(rows[:, COL["time"]] / PERIOD),
        "x": list(rows[:, COL["centre_x"]]),
        "y": list(rows[:, COL["centre_y"]]),
        "heading_deg": list(heading),
        "mode": list(run.modes) + [""] * (n - len(run.modes)),
        "pilot_x": pad(pilots[:, 0]),
        "pilot_y": pad(pilots[:, 1]),
        "goal_x": pad(goals[:, 0]),
        "goal_y": pad(goals[:, 1]),
        "coverage": pad(run.coverages),
        "distance_to_goal_d0": list(run.distances()),
        "wall_distance_d0": [run.scene.world.wall_distance(c) / D0 for c in rows[:, [COL["centre_x"], COL["centre_y"]]]],
        "quarter": list(rows[:, COL["quarter"]]) if run.fluid else [np.nan] * n,
        "action": [("" if np.isnan(a) else f"A{int(a)}") for a in nxt("action")],
        "chosen": [("" if np.isnan(a) else f"A{int(a)}") for a in nxt("chosen")],
        "reward": list(run.rewards()),
        "fx": list(rows[:, COL[f"{sensor}_fx"]]),
        "fy": list(rows[:, COL[f"{sensor}_fy"]]),
        "torque": list(rows[:, COL[f"{sensor}_m"]]),
        "bell_wall_gap_d0": list(gaps / D0) if gaps is not None else [np.nan] * n,
    }
    return columns
