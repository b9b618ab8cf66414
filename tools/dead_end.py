"""Where exploration's time goes in the fluid: one bell explores a straight dead-end corridor (3 d0 wide,
12 d0 long, at 35 degrees) and comes home, with `mpc`'s search settings varied, against the kinematic
preview. One line of JSON per run: all seen and home (T), path (d0), turn strokes, the least gap to the
wall (d0), contact steps, and every period's heading, stroke and distances along and across (--trace).

    python tools/dead_end.py kinematic mpc '{"free": 3}' '{"margin": 1.0}' heading [--angles 35 80] [--trace]
        [--width 3] [--bend DEG] [--runs K] [--back] [--planner '{"penalty_weight": 12}'] [--plot PNG]

--bend turns the corridor's second half by DEG degrees (left; a sharp outer corner, as the fork cave's),
so that the bell rounds a corner on the way in and on the way back; --width is wall to wall, d0. --back starts
the bell facing the closed end 1 d0 behind its start, as two of the explore family's test caves start it
facing the back of a room, so that it must turn round from rest before it can explore. --runs K
runs each case K times: run 0 as written, the others from a start moved up to 0.05 d0 and a heading turned
up to 2 degrees (the library's jitter: one fluid run is one sample of a chaotic trip). --planner sets
the mission's planner settings (docs/mission-reference.md), for the preview and the fluid alike. --plot
draws every run's track in the corridor, labelled every 10 T, with the bell where it came closest to the
wall and the path planned at that decision.

A setting is a JSON object of mpc's `Search` fields (jellymission/controllers/settings.py), applied to the
shipped `mpc`, or to another shipped map controller named before it (`mpc-walls-exact{"shy": 3}`); any
other word is a controller name.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import shapely

from jellymission import controllers
from jellymission.controllers.mpc import MPCController
from jellymission.mission import Mission
from jellymission.mission.jitter import jittered
from jellymission.swimmer.state import COL

ANGLE, LENGTH, HALF_WIDTH = 35.0, 1.2, 0.15


def corridor(angle: float = ANGLE, half_width: float = HALF_WIDTH, bend: float = 0.0) -> tuple[object, np.ndarray, np.ndarray]:
    u = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
    p0 = np.array([0.35, 0.35])
    if bend == 0:
        return shapely.LineString([p0, p0 + LENGTH * u]).buffer(half_width, cap_style="round"), p0, u
    turned = np.array([np.cos(np.radians(angle + bend)), np.sin(np.radians(angle + bend))])
    corner = p0 + LENGTH / 2 * u
    line = shapely.LineString([p0, corner, corner + LENGTH / 2 * turned])
    return line.buffer(half_width, cap_style="round", join_style="mitre"), p0, u


def run(which: str, trace: bool, angle: float = ANGLE, width: float = 2 * HALF_WIDTH / 0.1, bend: float = 0.0,
        k: int = 0, back: bool = False, planner: dict | None = None, drawn: list | None = None) -> dict:
    cave, p0, u = corridor(angle, width * 0.1 / 2, bend)
    heading = angle + 180.0 if back else angle
    document = {"name": "dead_end", "kind": "explore", "swimmer": {"start": (p0 + 0.1 * u).tolist(), "heading": heading},
                "limits": {"periods": 200}, "output": {"record": False, "map": False}, "planner": planner or {}}
    document = jittered(document, [p0 + 0.1 * u], [heading], k)
    if which == "kinematic":
        summary, episode_run = Mission.from_dict({**document, "dynamics": "kinematic"}, cave=cave).swim()
    else:
        if "{" in which:
            name, _, update = which.partition("{")
            base = controllers.load(name or "mpc")
            controller = MPCController(base.model, base.search.model_copy(update=json.loads("{" + update)), which)
        else:
            controller = controllers.load(which)
        summary, episode_run = Mission.from_dict(document, cave=cave).swim(controller=[controller])
    rows = np.array(episode_run.log.rows)
    if drawn is not None:
        drawn.append((f"{which} run {k}: home {summary['t_over_T']:g} T", cave, episode_run.log))
    out = {"which": which, **({"planner": planner} if planner else {}), "angle": angle, "width_d0": width, "bend": bend, "back": back, "run": k, "status": summary["status"], "seen_T": summary["explored_at_T"], "home_T": summary["t_over_T"],
           "path_d0": round(summary["path_length_d0"], 2),
           "turns": int(np.sum(np.isin(rows[1:, COL["action"]], (1, 2)))) if which != "kinematic" else None,
           "gap_d0": summary["min_bell_wall_gap_d0"], "contact_steps": summary["contact_steps"]}
    if trace:
        axis = rows[:, [COL["apex_x"], COL["apex_y"]]] - rows[:, [COL["centre_x"], COL["centre_y"]]]
        out["heading_every_T"] = np.round(np.degrees(np.arctan2(axis[::4, 1], axis[::4, 0])), 1).tolist()
        out["stroke_every_T"] = rows[1::4, COL["action"]].astype(int).tolist()
        offset = (rows[::4][:, [COL["centre_x"], COL["centre_y"]]] - p0) / 0.1
        out["across_every_T_d0"] = np.round(offset @ np.array([-u[1], u[0]]), 2).tolist()
        out["along_every_T_d0"] = np.round(offset @ u, 2).tolist()
    return out


def plot(drawn: list, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 7))
    for label, cave, log in drawn:
        ax.plot(*cave.exterior.xy, color="black", lw=1)
        centre = np.array(log.rows)[:, [COL["centre_x"], COL["centre_y"]]]
        line, = ax.plot(centre[:, 0], centre[:, 1], lw=1.2, label=label)
        for state in range(40, len(centre), 40):  # a decision is a quarter period
            ax.annotate(f"{state // 4}", centre[state], fontsize=7, color=line.get_color())
        gaps = np.asarray(log.gaps, dtype=float)
        if len(gaps) and np.isfinite(gaps).any():
            state = int(np.nanargmin(gaps))
            ax.fill(*np.asarray(log.shapes[state]).T, color=line.get_color(), alpha=0.5)
            planned = np.asarray(log.paths[min(state, len(log.paths) - 1)])
            if len(planned):
                ax.plot(planned[:, 0], planned[:, 1], ":", color=line.get_color(), lw=1)
    ax.set_aspect("equal")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=110, bbox_inches="tight")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("which", nargs="+", help="kinematic, mpc, a JSON object of mpc's search settings, or a controller")
    p.add_argument("--trace", action="store_true", help="also the heading, the stroke and the distance along and across every period")
    p.add_argument("--angles", type=float, nargs="+", default=[ANGLE], help="the corridor's directions, degrees")
    p.add_argument("--width", type=float, default=2 * HALF_WIDTH / 0.1, help="wall to wall, d0")
    p.add_argument("--bend", type=float, default=0.0, help="the second half turned left by this much, degrees")
    p.add_argument("--runs", type=int, default=1, help="runs of each case, the first as written, the others jittered")
    p.add_argument("--back", action="store_true", help="start facing the closed end behind the start")
    p.add_argument("--planner", type=json.loads, default=None, help="the mission's planner settings, a JSON object")
    p.add_argument("--plot", help="draw the runs' tracks into this PNG")
    args = p.parse_args()
    drawn = [] if args.plot else None
    for angle in args.angles:
        for which in args.which:
            for k in range(args.runs):
                print(json.dumps(run(which, args.trace, angle, args.width, args.bend, k, args.back, args.planner, drawn)),
                      flush=True)
    if args.plot:
        plot(drawn, args.plot)


if __name__ == "__main__":
    main()
