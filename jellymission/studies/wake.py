"""The wake between two bells (`jellymission wake-study`): two bells in one fluid, in open water, each
stroking A0 from rest, against a bell alone in the same box.

Layouts: `in_line` puts the follower directly behind the leader, both heading +y, their mass centres
`spacing` d0 apart along y; `side_by_side` puts them `spacing` d0 apart across (x), level. Every bell
starts at the alone bell's offset within a grid cell (spacings are whole cells on d0/8 and finer for
multiples of 1/8 d0), so that a difference from the alone bell is the other bell's doing, not the grid's.

Per bell: distance swum, its speed over the late half of the run (the start-up left out), heading
change (counter-clockwise positive) and lateral drift (+x, to the right of the start heading), and
each against the alone bell (speeds and distances as ratios, turns and drifts as differences).

The paper's loads tow the bell: their net force goes into the fluid, and the periodic box keeps that
momentum as a mean flow that carries every bell in it, twice as fast with two bells as with one. So the
late speed is also given through the box-mean flow (the displacement less what the mean flow carried),
which tells the wake's share from the box's.

Each case runs in its own process (a local pool, or a Dask cluster) and is written to DIR/cases/ with
a sha256 sidecar as soon as it finishes, so a stopped study resumes where it stopped. wake.json (every
case, with the comparison to the alone bell) and wake.png are made from all cases at the end.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable, Iterable

import numpy as np
from scipy.spatial import cKDTree

from solvers import BlowUpError

from ..errors import ConfigError
from ..files import versions, write_text
from ..rundir import check_out, hold, stored_case, write_verified
from ..runs import flow_provenance, run_jobs
from ..scales import D0, PERIOD
from ..swimmer.actions import Action
from ..swimmer.bell import Bell
from ..swimmer.swimmer import FlowParameters, Swimmer

LAYOUTS = ("in_line", "side_by_side")
ROLES = {"alone": ("alone",), "in_line": ("follower", "leader"), "side_by_side": ("left", "right")}
START_Y = 0.15  # of the box: the rear bell's mass centre, so that a pair 4 d0 long has room ahead
EDGE = 1.0  # d0: the least room between any marker and the box's edge, at the start and ahead of the run
FASTEST = 0.75  # d0/T: the room ahead is reserved at this mean speed (the fastest bell measured: 0.64 over 10 T)
CONTACT = 1.0  # the missions' default repulsion between bodies: two bells that touched would swim as one


@dataclass(frozen=True)
class Case:
    layout: str  # "alone", "in_line" or "side_by_side"
    spacing: float | None  # centre distance in d0; None alone
    periods: int
    resolution: int
    box: float
    stepping: str = "fast"

    @property
    def flow(self) -> FlowParameters:
        return FlowParameters(resolution=self.resolution, box=self.box, stepping=self.stepping, contact=CONTACT)

    @property
    def key(self) -> str:
        s = "" if self.spacing is None else f"_s{self.spacing:g}"
        return f"{self.layout}{s}_p{self.periods}_r{self.resolution}_b{self.box:g}_{self.stepping}"

    def centres(self) -> np.ndarray:
        """The bells' mass centres at the start, in ROLES order."""
        x, y = self.box / 2, START_Y * self.box
        if self.layout == "alone":
            return np.array([[x, y]])
        d = self.spacing * D0
        if self.layout == "in_line":
            return np.array([[x, y], [x, y + d]])
        return np.array([[x - d / 2, y], [x + d / 2, y]])


def cases(spacings: Iterable[float], layouts: Iterable[str], periods: int, resolution: int, box: float,
          stepping: str = "fast") -> list[Case]:
    """The alone bell first, then every layout at every spacing."""
    return [Case("alone", None, periods, resolution, box, stepping),
            *(Case(layout, float(s), periods, resolution, box, stepping) for layout in layouts for s in spacings)]


def validate(todo: list[Case]) -> None:
    """Every case's bells apart by more than the contact distance, inside the box with EDGE d0 to spare,
    and with room ahead for `periods` at FASTEST; one ConfigError naming the field otherwise."""
    first = todo[0]
    if first.periods < 1:
        raise ConfigError(f"periods: must be a whole number of periods, at least 1, got {first.periods}")
    flow = first.flow  # checks resolution, box and stepping
    h = flow.grid().h
    for case in todo:
        if case.layout not in ROLES:
            raise ConfigError(f"layouts: must be one of {', '.join(LAYOUTS)}, got {case.layout!r}")
        if case.spacing is not None and not (math.isfinite(case.spacing) and case.spacing > 0):
            raise ConfigError(f"spacings: must be positive, got {case.spacing:g}")
        bells = [Bell(h, c, np.pi / 2).points for c in case.centres()]
        what = f"{case.layout.replace('_', ' ')} at {case.spacing:g} d0" if case.spacing else "the bell alone"
        if len(bells) == 2:
            gap = float(cKDTree(bells[1]).query(bells[0])[0].min())
            if gap <= 3 * h:
                raise ConfigError(f"spacings: {what} leaves the bells {gap / D0:.3g} d0 apart, within the contact "
                                  f"distance 3h = {3 * h / D0:.3g} d0")
        points = np.vstack(bells)
        low, high = points.min(axis=0), points.max(axis=0)
        ahead = high[1] + case.periods * FASTEST * D0
        if low.min() < EDGE * D0 or high[0] > case.box - EDGE * D0 or ahead > case.box - EDGE * D0:
            raise ConfigError(f"spacings: {what} does not fit the {case.box:g} box for {case.periods} periods "
                              f"(the front bell needs {ahead / D0:.3g} d0 of its {case.box / D0:g} d0 at "
                              f"{FASTEST:g} d0/T, with {EDGE:g} d0 to spare); use a larger --box or fewer "
                              "--periods")


def run_case(case: Case) -> dict:
    """The case's bells, A0 throughout from rest; each bell's mass centre and heading at the end of every
    decision, the least gap between the bells and to the box's edge, and the contact steps."""
    flow = case.flow
    centres = case.centres()
    swimmer = Swimmer(centres, np.pi / 2, flow)
    n = len(centres)
    track = [[np.r_[b.centre(), b.heading()]] for b in swimmer.bells]
    drift = [np.zeros(2)]  # the box-mean fluid velocity: the periodic box keeps the momentum the loads put in
    gap, edge = math.inf, math.inf
    try:
        for _ in range(4 * case.periods):
            swimmer.decide_all([Action.FORWARD] * n)
            for k, b in enumerate(swimmer.bells):
                track[k].append(np.r_[b.centre(), b.heading()])
            drift.append(np.array([swimmer.sim.u.mean(), swimmer.sim.v.mean()]))
            points = np.vstack([b.points for b in swimmer.bells])
            edge = min(edge, float(min(points.min(), case.box - points.max())))
            if n == 2:
                gap = min(gap, float(cKDTree(swimmer.bells[1].points).query(swimmer.bells[0].points)[0].min()))
    except BlowUpError as e:
        raise BlowUpError(f"case {case.key}: {e}", e.step, e.time) from None
    return {"case": asdict(case), "track": [np.array(t).tolist() for t in track],
            "box_mean_velocity_d0_per_period": (np.array(drift) * PERIOD / D0).tolist(),
            "min_gap_d0": None if n == 1 else gap / D0, "min_edge_gap_d0": edge / D0,
            "contact_steps": swimmer.sim.body_contact_steps.tolist(), "applied_actions":
            [np.bincount([r.action for r in history], minlength=4).tolist() for history in swimmer.histories]}


def measures(track: np.ndarray, drift: np.ndarray, periods: int) -> dict:
    """One bell's motion from its per-decision track (x, y, heading) and the box-mean velocity (d0/T) at the
    same instants: distance and speed in d0 and d0/T, and the late speed through the box's mean flow."""
    late = periods - periods // 2  # the late half, in whole periods (the last 5 of 10)
    xy = track[:, :2]
    moved = xy[-1] - xy[0]
    turned = np.unwrap(track[:, 2])
    window = drift[-1 - 4 * late:]
    carried = 0.25 * (window[1:] + window[:-1]).sum(axis=0) / 2  # trapezoid over quarters, in d0
    swum = (xy[-1] - xy[-1 - 4 * late]) / D0
    return {"distance_d0": float(np.linalg.norm(moved) / D0),
            "axial_d0": float(moved[1] / D0),  # along the start heading, +y
            "late_speed_d0_per_period": float(np.linalg.norm(swum) / late),
            "late_speed_through_box_mean_d0_per_period": float(np.linalg.norm(swum - carried) / late),
            "late_periods": late,
            "heading_change_deg": float(np.degrees(turned[-1] - turned[0])),
            "lateral_drift_d0": float(moved[0] / D0)}


def run_study(out: Path, spacings=(1.5, 2.0, 3.0, 4.0), layouts=LAYOUTS, periods: int = 10, resolution: int = 16,
              box: float = 1.6, stepping: str = "fast", workers: int | None = None, cluster: str | None = None,
              progress: Callable[[int, int], None] | None = None) -> dict:
    todo_all = cases(spacings, layouts, periods, resolution, box, stepping)
    validate(todo_all)
    out = check_out(Path(out))
    with hold(out, "jellymission wake-study"):
        (out / "cases").mkdir(parents=True, exist_ok=True)
        results = {c.key: r for c in todo_all if (r := stored_case(out, c.key)) is not None}
        todo = [c for c in todo_all if c.key not in results]

        def store(result: dict) -> None:
            key = Case(**result["case"]).key
            data = json.dumps(result).encode("utf-8")
            write_verified(out / "cases" / f"{key}.json", data)
            results[key] = json.loads(data)  # the summary sees what a resumed study would read back

        run_jobs(run_case, todo, store, workers, cluster, progress, done=len(results))
        summary = summarise(todo_all, results)
        write_text(out / "wake.json", json.dumps(summary, indent=1))
        plot(out / "wake.png", summary)
        return summary


def summarise(todo: list[Case], results: dict[str, dict]) -> dict:
    """Every case's bells measured, and against the alone bell."""
    alone_case = todo[0]
    def measured(r: dict, track) -> dict:
        return measures(np.asarray(track), np.asarray(r["box_mean_velocity_d0_per_period"]), alone_case.periods)

    first = results[alone_case.key]
    alone = measured(first, first["track"][0])
    rows = []
    for case in todo:
        r = results[case.key]
        bells = []
        for role, track in zip(ROLES[case.layout], r["track"]):
            m = measured(r, track)
            through = "late_speed_through_box_mean_d0_per_period"
            m.update(role=role,
                     distance_ratio=m["distance_d0"] / alone["distance_d0"],
                     late_speed_ratio=m["late_speed_d0_per_period"] / alone["late_speed_d0_per_period"],
                     late_speed_through_box_mean_ratio=m[through] / alone[through],
                     heading_change_vs_alone_deg=m["heading_change_deg"] - alone["heading_change_deg"],
                     lateral_drift_vs_alone_d0=m["lateral_drift_d0"] - alone["lateral_drift_d0"])
            bells.append(m)
        rows.append({"layout": case.layout, "spacing_d0": case.spacing, "key": case.key, "bells": bells,
                     "box_mean_velocity_end_d0_per_period": r["box_mean_velocity_d0_per_period"][-1],
                     "min_gap_d0": r["min_gap_d0"], "min_edge_gap_d0": r["min_edge_gap_d0"],
                     "contact_steps": r["contact_steps"], "applied_actions": r["applied_actions"]})
    flow = alone_case.flow
    return {"periods": alone_case.periods, "resolution": alone_case.resolution, "box": alone_case.box,
            "provenance": {**flow_provenance(flow), "start_y_of_box": START_Y, "versions": versions()},
            "alone": alone, "cases": rows}


def plot(path: Path, summary: dict) -> None:
    """Late speed against the alone bell's, per spacing (in line: leader and follower; side by side: each
    bell), and the heading change of each bell."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    styles = {("in_line", "leader"): ("C0", "o-"), ("in_line", "follower"): ("C1", "s-"),
              ("side_by_side", "left"): ("C2", "^-"), ("side_by_side", "right"): ("C3", "v--")}
    fig, (speed, turn) = plt.subplots(1, 2, figsize=(10, 3.8))
    for (layout, role), (colour, style) in styles.items():
        rows = [c for c in summary["cases"] if c["layout"] == layout]
        if not rows:
            continue
        s = [c["spacing_d0"] for c in rows]
        bell = [next(b for b in c["bells"] if b["role"] == role) for c in rows]
        label = f"{layout.replace('_', ' ')}: {role}"
        speed.plot(s, [b["late_speed_ratio"] for b in bell], style, color=colour, label=label)
        turn.plot(s, [b["heading_change_deg"] for b in bell], style, color=colour, label=label)
    alone = summary["alone"]
    speed.axhline(1.0, color="k", lw=0.8, label="alone")
    turn.axhline(alone["heading_change_deg"], color="k", lw=0.8, label="alone")
    late = alone["late_periods"]
    speed.set_ylabel(f"speed over the last {late} T / alone's")
    turn.set_ylabel(f"heading change after {summary['periods']} T, deg (ccw +)")
    for ax in (speed, turn):
        ax.set_xlabel("centre distance / $d_0$")
        ax.legend(fontsize=7)
    fig.suptitle(f"two bells, A0 from rest, d0/{summary['resolution']}, {summary['box']:g} box "
                 f"(alone: {alone['late_speed_d0_per_period']:.3f} d0/T)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
