"""What a finished run reports: summary.json (the keys docs/design.md promises, and the run's provenance)
and the columns of trajectory.csv, both from the episode's log."""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from ..files import versions
from ..scales import D0, PERIOD
from ..swimmer.state import COL, rewards

PREVIEW_NOTE = ("dynamics: kinematic is a planning preview without any fluid: a point that swims 0.45 d0/T and "
                "turns at most 4.5 degrees per T/4; no actions, forces or flow")


def summarise(run, status: str, message: str | None, wall_seconds: float) -> dict:
    spec, scene, log = run.spec, run.scene, run.log
    rows = np.array(log.rows)
    centres = rows[:, [COL["centre_x"], COL["centre_y"]]]
    t_end = float(rows[-1, COL["time"]])
    if run.fluid:
        path = float(np.sum(np.hypot(*np.diff(centres, axis=0).T)))
        applied = rows[1:, COL["action"]].astype(int)
        chosen = rows[1:, COL["chosen"]].astype(int)
    else:
        track = np.asarray(run.episode.body.swimmer.track)
        path = float(np.sum(np.hypot(*np.diff(track, axis=0).T)))
        applied = chosen = np.zeros(0, dtype=int)
    coverage = float(run.episode.navigator.seen.coverage)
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
        "explored_at_T": None if np.isnan(log.explored_at) else log.explored_at,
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
        gaps = _bell_gaps(log)
        summary["min_bell_wall_gap_d0"] = None if gaps is None else float(gaps.min()) / D0
        summary["contact_steps"] = int(run.episode.body.contact_steps)
    else:
        summary["note"] = PREVIEW_NOTE
        summary["crossings"] = int(run.episode.body.swimmer.crossings)
        summary["contacts"] = int(run.episode.body.swimmer.contacts)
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


def _bell_gaps(log) -> np.ndarray | None:
    """Least distance from any bell marker to any boundary marker, per state (None without boundaries)."""
    gaps = np.array(log.gaps)
    return gaps if len(gaps) and np.isfinite(gaps).any() else None


def transition_rewards(run) -> np.ndarray:
    """Reward of each transition k -> k+1 towards the pilot of decision k (fluid runs), else NaN."""
    log = run.log
    out = np.full(len(log.rows), np.nan)
    if not run.fluid:
        return out
    rows = np.array(log.rows)
    for k in range(len(rows) - 1):
        r, _ = rewards(rows[k:k + 2], log.pilots[k])
        out[k + 1] = r[0]
    return out


def goal_distances(log) -> np.ndarray:
    """Distance from the mass centre to the goal of the decision at each state, in d0."""
    rows = np.array(log.rows)
    centres = rows[:, [COL["centre_x"], COL["centre_y"]]]
    goals = np.array(log.goals[:len(rows)])
    if len(goals) < len(rows):
        goals = np.vstack([goals, np.full((len(rows) - len(goals), 2), np.nan)])
    return np.hypot(*(goals - centres).T) / D0


def trajectory_columns(run) -> dict[str, list]:
    """One row per state k: where the swimmer is at t_k, what it felt over the quarter that ended there,
    and the decision taken from it (mode, pilot, goal, the action applied from t_k to t_k+1)."""
    log = run.log
    rows = np.array(log.rows)
    n = len(rows)
    sensor = "lag" if run.spec.swimmer.sensor == "lagrangian" else "skin"
    axis = rows[:, [COL["apex_x"], COL["apex_y"]]] - rows[:, [COL["centre_x"], COL["centre_y"]]]
    heading = np.degrees(np.arctan2(axis[:, 1], axis[:, 0]))
    pad = lambda values: list(values) + [np.nan] * (n - len(values))
    nxt = lambda name: pad(rows[1:, COL[name]]) if run.fluid else [np.nan] * n
    pilots, goals = np.array(log.pilots).reshape(-1, 2), np.array(log.goals).reshape(-1, 2)
    gaps = _bell_gaps(log) if run.fluid else None
    columns = {
        "decision": list(range(n)),
        "t_over_T": list(rows[:, COL["time"]] / PERIOD),
        "x": list(rows[:, COL["centre_x"]]),
        "y": list(rows[:, COL["centre_y"]]),
        "heading_deg": list(heading),
        "mode": list(log.modes) + [""] * (n - len(log.modes)),
        "pilot_x": pad(pilots[:, 0]),
        "pilot_y": pad(pilots[:, 1]),
        "goal_x": pad(goals[:, 0]),
        "goal_y": pad(goals[:, 1]),
        "coverage": pad(log.coverages),
        "distance_to_goal_d0": list(goal_distances(log)),
        "wall_distance_d0": [run.scene.world.wall_distance(c) / D0 for c in rows[:, [COL["centre_x"], COL["centre_y"]]]],
        "quarter": list(rows[:, COL["quarter"]]) if run.fluid else [np.nan] * n,
        "action": [("" if np.isnan(a) else f"A{int(a)}") for a in nxt("action")],
        "chosen": [("" if np.isnan(a) else f"A{int(a)}") for a in nxt("chosen")],
        "reward": list(transition_rewards(run)),
        "fx": list(rows[:, COL[f"{sensor}_fx"]]),
        "fy": list(rows[:, COL[f"{sensor}_fy"]]),
        "torque": list(rows[:, COL[f"{sensor}_m"]]),
        "bell_wall_gap_d0": list(gaps / D0) if gaps is not None else [np.nan] * n,
    }
    return columns
