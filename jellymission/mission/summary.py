"""What a finished run reports: summary.json (the promised keys and the run's provenance), the columns of
trajectory.csv and the one-line JSON `jellymission run` prints, all from the episode's log. Each key and
column is declared once below with what it means; docs/outputs-reference.md is generated from these."""

from __future__ import annotations

import math
from dataclasses import asdict

import numpy as np

from ..files import versions
from ..scales import D0, PERIOD
from ..swimmer.state import COL, rewards

# summary.json: every key in every run (null where it does not apply), in this order
SUMMARY = {
    "mission": "the mission's name",
    "kind": "navigate or explore",
    "dynamics": "fluid, or kinematic (a planning preview without any fluid)",
    "preview_only": "true for a kinematic preview: its times and paths are the planner's, not a swimmer's",
    "status": "why the run ended: one of the statuses below",
    "reached": "navigate: arrived at the target; explore: the whole boundary seen and home again",
    "t_over_T": "simulated time at the end (arrival, home or the limit), in periods T",
    "path_length_d0": "length of the mass centre's track, in bell diameters d0",
    "min_wall_distance_d0": "least distance from the mass centre to any boundary over the run, d0 (null in open "
                            "water)",
    "min_bell_wall_gap_d0": "least distance from any marker of the bell to any boundary marker, d0 (null in open "
                            "water and in a kinematic preview, which has no bell)",
    "coverage": "share of the boundary's sensor markers seen at the end, 0..1 (1 in a world without boundaries)",
    "returned_home": "explore: back at the start after exploring; navigate: false",
    "explored_at_T": "time the whole boundary had been seen, in T (null if it never was)",
    "actions": "how many decisions applied each action A0 (forward), A1 (right), A2 (left), A3 (drift), after "
               "the regulation that turns a stroke in quarters 1 and 3 into a glide; zeros in a kinematic preview",
    "chosen_actions": "how many decisions the controller asked for each action, before regulation (zeros in a "
                      "kinematic preview)",
    "decisions": "decisions taken, one every T/4",
    "wall_seconds": "wall-clock seconds of the run (all segments of a resumed run together)",
    "wall_seconds_per_period": "wall_seconds per simulated period",
    "contact_steps": "fluid time steps in which the walls' short-range repulsion (solver.contact) acted on the "
                     "bell (null in a kinematic preview)",
    "crossings": "kinematic preview: sub-steps whose straight move would have crossed a wall, slid or refused "
                 "(null in a fluid run)",
    "contacts": "kinematic preview: sub-steps refused because the point would have pressed into a wall (null in a "
                "fluid run)",
    "seed": "the mission's seed (after --seed)",
    "start": "the start of the mass centre [x, y], domain units",
    "target": "the target [x, y] (null for explore)",
    "final_position": "the mass centre [x, y] at the end",
    "policy": "the controller: its name and settings (spec: the mission's policy value, when it differs)",
    "sensor": "the force sensor the controller reads",
    "solver": "the fluid as run: box, grid, box_rule, h, resolution, reynolds, stepping, coupling, dt, origin (the "
              "world point at the box's corner), flow (every parameter); null in a kinematic preview",
    "boundary_markers": "rigid markers of every boundary in the fluid (0 in open water or a preview)",
    "versions": "versions of jellymission and the libraries that make the numbers",
    "note": "what a kinematic preview is (null in a fluid run)",
    "message": "what stopped a run that left the fluid box or blew up (null otherwise)",
}

# how a run ends (summary.json's status)
STATUSES = {
    "arrived": "navigate: the mass centre came within the planner's arrival radius of the target",
    "home": "explore: the swimmer came back to its start after exploring (`reached` says whether it saw the whole "
            "boundary first)",
    "unreachable": "the planner found no way to the target (or home) through what it has seen",
    "period_limit": "limits.periods was reached first",
    "left_box": "the bell came within the kernel width of the periodic fluid box's edge (message says where)",
    "blew_up": "the fluid solution stopped being finite (message says when); the command exits 1",
}

# the one line `jellymission run` prints on stdout: these summary.json keys as one JSON object
STDOUT = ("mission", "status", "reached", "t_over_T", "path_length_d0", "min_wall_distance_d0", "coverage",
          "returned_home", "actions", "wall_seconds")

# trajectory.csv: one row per state k (the start, then the end of every decision), in this order
COLUMNS = {
    "decision": "k: the state's index, 0 the start",
    "t_over_T": "time t_k, in periods T (k / 4)",
    "x": "mass centre x at t_k, domain units",
    "y": "mass centre y at t_k",
    "heading_deg": "direction of the bell's axis (mass centre to apex), degrees counter-clockwise from +x",
    "mode": "the navigator's mode for the decision taken at t_k: target, explore, home, arrived, unreachable "
            "(empty on the last row, where no decision follows)",
    "pilot_x": "the pilot point the decision at t_k steers for (empty where none)",
    "pilot_y": "",
    "goal_x": "the goal of the decision at t_k: the target, a frontier, or home",
    "goal_y": "",
    "coverage": "share of the boundary seen when the decision at t_k was taken, 0..1",
    "distance_to_goal_d0": "distance from the mass centre to that goal, d0",
    "wall_distance_d0": "distance from the mass centre to the nearest boundary, d0 (inf in open water)",
    "quarter": "the quarter of the period (0..3) in which the decision that led to state k was taken (the start "
               "row: 3, as if a drift had just ended); the action of this row is taken in the next quarter. "
               "Empty in a kinematic preview",
    "action": "the action applied from t_k to t_k+1 (A0 forward, A1 right, A2 left, A3 drift), after regulation "
              "(empty on the last row and in a kinematic preview)",
    "chosen": "the action the controller asked for at t_k, before regulation turned a stroke in quarters 1 and 3 "
              "into a glide",
    "reward": "the paper's reward of the transition from state k-1 to k towards the pilot of decision k-1 (empty on "
              "the start row and in a kinematic preview)",
    "fx": "x force the swimmer's sensor (swimmer.sensor) measured over the quarter that ended at t_k (the start "
          "row: at t_0)",
    "fy": "y force, the same",
    "torque": "torque about the mass centre, the same",
    "bell_wall_gap_d0": "least distance from any bell marker to any boundary marker at t_k, d0 (empty in a "
                        "kinematic preview or open water)",
}

PREVIEW_NOTE = ("dynamics: kinematic is a planning preview without any fluid: a point that swims 0.45 d0/T and "
                "turns at most 4.5 degrees per T/4; no actions, forces or flow")


def coverage_text(coverage: float) -> str:
    """Coverage as the progress line and the map's title print it: whole percent, rounded down, so that
    100% means the whole boundary was seen."""
    return f"coverage {math.floor(100 * coverage + 1e-9):d}%"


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
        "min_bell_wall_gap_d0": None,
        "coverage": coverage,
        "returned_home": bool(returned_home),
        "explored_at_T": None if np.isnan(log.explored_at) else log.explored_at,
        "actions": {f"A{a}": int(np.sum(applied == a)) for a in range(4)},
        "chosen_actions": {f"A{a}": int(np.sum(chosen == a)) for a in range(4)},
        "decisions": len(rows) - 1,
        "wall_seconds": wall_seconds,
        "wall_seconds_per_period": wall_seconds / periods if periods > 0 else None,
        "contact_steps": None,
        "crossings": None,
        "contacts": None,
        "seed": spec.seed,
        "start": [float(v) for v in scene.start],
        "target": None if scene.target is None else [float(v) for v in scene.target],
        "final_position": [float(v) for v in centres[-1]],
        "policy": _policy(run),
        "sensor": spec.swimmer.sensor,
        "solver": _solver(run),
        "boundary_markers": len(scene.markers),
        "versions": versions(),
        "note": None,
        "message": message,
    }
    if run.fluid:
        gaps = _bell_gaps(log)
        summary["min_bell_wall_gap_d0"] = None if gaps is None else float(gaps.min()) / D0
        summary["contact_steps"] = int(run.episode.body.contact_steps)
    else:
        summary["note"] = PREVIEW_NOTE
        summary["crossings"] = int(run.episode.body.swimmer.crossings)
        summary["contacts"] = int(run.episode.body.swimmer.contacts)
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
