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
    "passed_target": "navigate: a near pass, the mass centre came within 1.5 d0 of the target and then drew more "
                     "than 0.3 d0 farther from it than it had been (a team: any bell); null for explore",
    "returned_home": "explore: back at the start after exploring; navigate: false",
    "explored_at_T": "time the whole boundary had been seen, in T (null if it never was)",
    "coverage_T50": "time half of the boundary's length had been seen, in T (null if it never was)",
    "coverage_T90": "time 90% of the boundary's length had been seen, in T (null if it never was)",
    "actions": "how many decisions applied each action A0 (forward), A1 (right), A2 (left), A3 (drift), after "
               "the regulation that turns a stroke in quarters 1 and 3 into a glide; zeros in a kinematic preview",
    "chosen_actions": "how many decisions the controller asked for each action, before regulation (zeros in a "
                      "kinematic preview)",
    "decisions": "decisions taken, one every T/4",
    "wall_seconds": "wall-clock seconds of the run (all segments of a resumed run together)",
    "wall_seconds_per_period": "wall_seconds per simulated period",
    "contact_steps": "fluid time steps in which the walls' short-range repulsion (solver.contact) acted on the "
                     "bell (a team: on each bell, summed; another bell's repulsion counts too; null in a kinematic "
                     "preview)",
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
    "bells": "how many bells swam (1 for swimmer:, the team's size for swimmers:)",
    "min_bell_spacing_d0": "a team's least distance between two bells' markers over the run, d0 (null for one "
                           "bell)",
    "between_bells_steps": "a team in the fluid: time steps in which two bells' repulsion (solver.contact) pushed "
                           "them apart (null otherwise)",
    "swimmers": "a team: one entry per bell with its own measures (the keys below); null for one bell",
}

# summary.json's `swimmers`: one bell's measures
SWIMMER_NOTE = ("a team's top-level keys are the team's: every bell home for returned_home, the union of what they "
                "saw for coverage, sums for path_length_d0, actions and contact_steps, the least over the bells for "
                "the distances, the first bell's for start, target, final_position and policy")
SWIMMER = {
    "status": "how this bell's trip ended: home, arrived, unreachable, or the team's status if it was still going",
    "reached": "navigate: this bell arrived; explore: it came home and the whole boundary was seen",
    "t_over_T": "when this bell's trip ended (or the run did), in T",
    "path_length_d0": "length of this bell's track, d0",
    "min_wall_distance_d0": "least distance from this bell's mass centre to a boundary, d0",
    "min_bell_wall_gap_d0": "least distance from this bell's markers to a boundary marker, d0",
    "passed_target": "navigate: this bell made a near pass (as the summary's key); null for explore",
    "returned_home": "explore: this bell came back to its start",
    "actions": "this bell's applied actions, as the summary's",
    "chosen_actions": "this bell's asked-for actions",
    "contact_steps": "time steps in which a wall's or another bell's repulsion pushed this bell",
    "crossings": "kinematic preview: this point's sub-steps that would have crossed a wall",
    "contacts": "kinematic preview: this point's sub-steps refused at a wall",
    "start": "this bell's start",
    "home": "explore: where this bell came home to (or was going): the team's starts are its berths, and a bell "
            "turning home takes the free one farthest from it along the way, so that it blocks none coming after "
            "it (its own start for one bell)",
    "target": "this bell's target (null for explore)",
    "final_position": "this bell's mass centre at the end",
    "policy": "this bell's controller",
    "sensor": "this bell's force sensor",
}

# a near pass (passed_target): within NEAR_PASS of the target, then LEFT_BEHIND farther than the closest approach.
# In 879 recorded suite runs that came within 1.5 d0 the distance then grew by 0 in 869 and by at most 0.24 d0 in
# cave corners; the passes written up as near passes (docs/results.md) drew 0.39 d0 and more away.
NEAR_PASS, LEFT_BEHIND = 1.5 * D0, 0.3 * D0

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
    "swimmer": "a team only: the bell (0, 1, ...) the row is about; the rows go by state, then by bell",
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

PREVIEW_NOTE = ("dynamics: kinematic is a planning preview without any fluid: a point that swims at the bell's "
                "measured speed for the channel it is in and turns at a bounded rate; no actions, forces or flow")


def coverage_text(coverage: float) -> str:
    """Coverage as the progress line and the map's title print it: whole percent, rounded down, so that
    100% means the whole boundary was seen."""
    return f"coverage {math.floor(100 * coverage + 1e-9):d}%"


def summarise(run, status: str, message: str | None, wall_seconds: float) -> dict:
    spec, scene, log = run.spec, run.scene, run.log
    bells = [_bell(run, k, status) for k in range(len(log.tracks))]
    first = bells[0]
    t_end = float(log.rows[-1][COL["time"]])
    coverage = float(run.episode.team.coverage)
    every_home = spec.kind == "explore" and all(b["returned_home"] for b in bells)
    reached = all(b["reached"] for b in bells) if spec.kind == "navigate" else (every_home and coverage >= 1.0 - 1e-12)
    periods = t_end / PERIOD
    team = len(bells) > 1
    gaps = [b["min_bell_wall_gap_d0"] for b in bells if b["min_bell_wall_gap_d0"] is not None]
    walls = [b["min_wall_distance_d0"] for b in bells if b["min_wall_distance_d0"] is not None]
    summary = {
        "mission": spec.name,
        "kind": spec.kind,
        "dynamics": spec.dynamics,
        "preview_only": not run.fluid,
        "status": status,
        "reached": bool(reached),
        "t_over_T": periods,
        "path_length_d0": sum(b["path_length_d0"] for b in bells),
        "min_wall_distance_d0": min(walls) if walls else None,
        "min_bell_wall_gap_d0": min(gaps) if gaps else None,
        "coverage": coverage,
        "passed_target": any(b["passed_target"] for b in bells) if spec.kind == "navigate" else None,
        "returned_home": bool(every_home),
        "explored_at_T": None if np.isnan(log.explored_at) else log.explored_at,
        "coverage_T50": _coverage_time(run, 0.5),
        "coverage_T90": _coverage_time(run, 0.9),
        "actions": {a: sum(b["actions"][a] for b in bells) for a in first["actions"]},
        "chosen_actions": {a: sum(b["chosen_actions"][a] for b in bells) for a in first["chosen_actions"]},
        "decisions": len(log.rows) - 1,
        "wall_seconds": wall_seconds,
        "wall_seconds_per_period": wall_seconds / periods if periods > 0 else None,
        "contact_steps": None if first["contact_steps"] is None else sum(b["contact_steps"] for b in bells),
        "crossings": None if first["crossings"] is None else sum(b["crossings"] for b in bells),
        "contacts": None if first["contacts"] is None else sum(b["contacts"] for b in bells),
        "seed": spec.seed,
        "start": first["start"],
        "target": first["target"],
        "final_position": first["final_position"],
        "policy": first["policy"],
        "sensor": spec.bells[0].sensor,
        "solver": _solver(run),
        "boundary_markers": len(scene.markers),
        "versions": versions(),
        "note": None if run.fluid else PREVIEW_NOTE,
        "message": message,
        "bells": len(bells),
        "min_bell_spacing_d0": float(min(log.spacing)) / D0 if team else None,
        "between_bells_steps": int(run.episode.body.between_steps) if team and run.fluid else None,
        "swimmers": bells if team else None,
    }
    return summary


def _coverage_time(run, share: float) -> float | None:
    """The time (T) at which `share` of the boundary's length had been seen, by any bell."""
    log = run.log
    if run.episode.team is None or len(log.seen_at) == 0:
        return None
    weights = run.episode.navigator.sensor.markers.weights
    order = np.argsort(log.seen_at, kind="stable")
    order = order[log.seen_at[order] >= 0]
    covered = np.cumsum(weights[order]) / weights.sum()
    k = np.searchsorted(covered, share - 1e-12)
    if k >= len(order):
        return None
    return float(log.tracks[0].rows[int(log.seen_at[order[k]])][COL["time"]]) / PERIOD


def _bell(run, k: int, status: str) -> dict:
    """Bell k's own measures (SWIMMER): a team of one's are the summary's."""
    spec, scene, track = run.spec, run.scene, run.log.tracks[k]
    rows = np.array(track.rows)
    centres = rows[:, [COL["centre_x"], COL["centre_y"]]]
    if run.fluid:
        path = float(np.sum(np.hypot(*np.diff(centres, axis=0).T)))
        applied = rows[1:, COL["action"]].astype(int)
        chosen = rows[1:, COL["chosen"]].astype(int)
    else:
        points = np.asarray(run.episode.body.swimmers[k].track)
        path = float(np.sum(np.hypot(*np.diff(points, axis=0).T)))
        applied = chosen = np.zeros(0, dtype=int)
    ended = track.status or status
    # a bell's trip is over when it ends (or, in a team of one, when the episode does)
    end = track.ended_at if track.ended_at >= 0 else len(rows) - 1
    home = spec.kind == "explore" and ended == "home"
    wall = [scene.world.wall_distance(c) for c in centres]
    gaps = _bell_gaps(track) if run.fluid else None
    target = scene.targets[k]
    return {
        "status": ended,
        "reached": bool(ended == "arrived") if spec.kind == "navigate" else bool(home and run.episode.team.complete),
        "t_over_T": float(rows[end, COL["time"]]) / PERIOD,
        "path_length_d0": path / D0,
        "min_wall_distance_d0": float(min(wall)) / D0 if np.isfinite(min(wall)) else None,
        "min_bell_wall_gap_d0": None if gaps is None else float(gaps.min()) / D0,
        "passed_target": None if target is None else passed_target(centres[:end + 1], target),
        "returned_home": bool(home),
        "actions": {f"A{a}": int(np.sum(applied == a)) for a in range(4)},
        "chosen_actions": {f"A{a}": int(np.sum(chosen == a)) for a in range(4)},
        "contact_steps": int(run.episode.body.contact_steps[k]) if run.fluid else None,
        "crossings": None if run.fluid else int(run.episode.body.swimmers[k].crossings),
        "contacts": None if run.fluid else int(run.episode.body.swimmers[k].contacts),
        "start": [float(v) for v in scene.starts[k]],
        "home": [float(v) for v in run.episode.team.navigators[k].home] if spec.kind == "explore" else None,
        "target": None if target is None else [float(v) for v in target],
        "final_position": [float(v) for v in centres[-1]],
        "policy": _policy(run, k),
        "sensor": spec.bells[k].sensor,
    }


def passed_target(centres, target) -> bool:
    """Whether a track (n, 2) made a near pass: came within NEAR_PASS of `target`, then drew more than
    LEFT_BEHIND farther from it than its closest approach so far. A bell that arrives ends its track within the
    arrival radius; one that swings past and comes back round, or swims on, has left the target behind."""
    d = np.hypot(*(np.asarray(centres, float) - np.asarray(target, float)).T)
    near = np.flatnonzero(d <= NEAR_PASS)
    if not len(near):
        return False
    after = d[near[0]:]
    return bool(np.any(after - np.minimum.accumulate(after) > LEFT_BEHIND))


def _policy(run, k: int = 0) -> dict:
    if not run.fluid:
        return {"name": None, "note": "the kinematic preview steers straight at the pilot; the policy is not used"}
    c = run.controllers[k]
    described = {"name": getattr(c, "name", type(c).__name__)}
    for key in ("threshold_deg", "lookahead"):
        if hasattr(c, key):
            described[key] = getattr(c, key)
    if run.spec.policy_of(k) != described["name"]:
        described["spec"] = run.spec.policy_of(k)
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


def transition_rewards(run, track) -> np.ndarray:
    """Reward of each transition k -> k+1 towards the pilot of decision k (fluid runs), else NaN."""
    out = np.full(len(track.rows), np.nan)
    if not run.fluid:
        return out
    rows = np.array(track.rows)
    for k in range(len(rows) - 1):
        r, _ = rewards(rows[k:k + 2], track.pilots[k])
        out[k + 1] = r[0]
    return out


def goal_distances(track) -> np.ndarray:
    """Distance from the mass centre to the goal of the decision at each state, in d0."""
    rows = np.array(track.rows)
    centres = rows[:, [COL["centre_x"], COL["centre_y"]]]
    goals = np.array(track.goals[:len(rows)]).reshape(-1, 2)
    if len(goals) < len(rows):
        goals = np.vstack([goals, np.full((len(rows) - len(goals), 2), np.nan)])
    return np.hypot(*(goals - centres).T) / D0


def trajectory_columns(run) -> dict[str, list]:
    """One row per state k: where the swimmer is at t_k, what it felt over the quarter that ended there,
    and the decision taken from it (mode, pilot, goal, the action applied from t_k to t_k+1). A team's
    file has one row per state and bell, the bell in a first column `swimmer`."""
    tracks = run.log.tracks
    if len(tracks) == 1:
        return _track_columns(run, 0)
    each = [_track_columns(run, k) for k in range(len(tracks))]
    n = len(each[0]["decision"])
    order = [(k, i) for i in range(n) for k in range(len(tracks))]  # by state, then by bell
    columns = {"swimmer": [k for k, _ in order]}
    for name in each[0]:
        columns[name] = [each[k][name][i] for k, i in order]
    return columns


def _track_columns(run, k: int) -> dict[str, list]:
    track = run.log.tracks[k]
    rows = np.array(track.rows)
    n = len(rows)
    sensor = "lag" if run.spec.bells[k].sensor == "lagrangian" else "skin"
    axis = rows[:, [COL["apex_x"], COL["apex_y"]]] - rows[:, [COL["centre_x"], COL["centre_y"]]]
    heading = np.degrees(np.arctan2(axis[:, 1], axis[:, 0]))
    pad = lambda values: list(values) + [np.nan] * (n - len(values))
    nxt = lambda name: pad(rows[1:, COL[name]]) if run.fluid else [np.nan] * n
    pilots, goals = np.array(track.pilots).reshape(-1, 2), np.array(track.goals).reshape(-1, 2)
    gaps = _bell_gaps(track) if run.fluid else None
    columns = {
        "decision": list(range(n)),
        "t_over_T": list(rows[:, COL["time"]] / PERIOD),
        "x": list(rows[:, COL["centre_x"]]),
        "y": list(rows[:, COL["centre_y"]]),
        "heading_deg": list(heading),
        "mode": list(track.modes) + [""] * (n - len(track.modes)),
        "pilot_x": pad(pilots[:, 0]),
        "pilot_y": pad(pilots[:, 1]),
        "goal_x": pad(goals[:, 0]),
        "goal_y": pad(goals[:, 1]),
        "coverage": pad(track.coverages),
        "distance_to_goal_d0": list(goal_distances(track)),
        "wall_distance_d0": [run.scene.world.wall_distance(c) / D0 for c in rows[:, [COL["centre_x"], COL["centre_y"]]]],
        "quarter": list(rows[:, COL["quarter"]]) if run.fluid else [np.nan] * n,
        "action": [("" if np.isnan(a) else f"A{int(a)}") for a in nxt("action")],
        "chosen": [("" if np.isnan(a) else f"A{int(a)}") for a in nxt("chosen")],
        "reward": list(transition_rewards(run, track)),
        "fx": list(rows[:, COL[f"{sensor}_fx"]]),
        "fy": list(rows[:, COL[f"{sensor}_fy"]]),
        "torque": list(rows[:, COL[f"{sensor}_m"]]),
        "bell_wall_gap_d0": list(gaps / D0) if gaps is not None else [np.nan] * n,
    }
    return columns
