"""Where exploration's time goes in the fluid: one bell explores a straight dead-end corridor (3 d0 wide,
12 d0 long, at 35 degrees) and comes home, with `mpc`'s search settings varied, against the kinematic
preview. One line of JSON per run: all seen and home (T), path (d0), turn strokes, the least gap to the
wall (d0), contact steps, and the heading every period (--trace).

    python tools/dead_end.py kinematic mpc '{"free": 3}' '{"margin": 1.0}' heading [--angles 35 80] [--trace]

A setting is a JSON object of mpc's `Search` fields (jellymission/controllers/settings.py); `mpc` is the
shipped one unchanged; any other word is a controller name.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import shapely

from jellymission import controllers
from jellymission.controllers.mpc import MPCController
from jellymission.mission import Mission
from jellymission.swimmer.state import COL

ANGLE, LENGTH, HALF_WIDTH = 35.0, 1.2, 0.15


def corridor(angle: float = ANGLE) -> tuple[object, np.ndarray, np.ndarray]:
    u = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
    p0 = np.array([0.35, 0.35])
    return shapely.LineString([p0, p0 + LENGTH * u]).buffer(HALF_WIDTH, cap_style="round"), p0, u


def run(which: str, trace: bool, angle: float = ANGLE) -> dict:
    cave, p0, u = corridor(angle)
    document = {"name": "dead_end", "kind": "explore", "swimmer": {"start": (p0 + 0.1 * u).tolist(), "heading": angle},
                "limits": {"periods": 200}, "output": {"record": False, "map": False}}
    if which == "kinematic":
        summary, episode_run = Mission.from_dict({**document, "dynamics": "kinematic"}, cave=cave).swim()
    else:
        if which.startswith("{"):
            base = controllers.load("mpc")
            controller = MPCController(base.model, base.search.model_copy(update=json.loads(which)), "mpc")
        else:
            controller = controllers.load(which)
        summary, episode_run = Mission.from_dict(document, cave=cave).swim(controller=[controller])
    rows = np.array(episode_run.log.rows)
    out = {"which": which, "angle": angle, "status": summary["status"], "seen_T": summary["explored_at_T"], "home_T": summary["t_over_T"],
           "path_d0": round(summary["path_length_d0"], 2),
           "turns": int(np.sum(np.isin(rows[1:, COL["action"]], (1, 2)))) if which != "kinematic" else None,
           "gap_d0": summary["min_bell_wall_gap_d0"], "contact_steps": summary["contact_steps"]}
    if trace:
        axis = rows[:, [COL["apex_x"], COL["apex_y"]]] - rows[:, [COL["centre_x"], COL["centre_y"]]]
        out["heading_every_T"] = np.round(np.degrees(np.arctan2(axis[::4, 1], axis[::4, 0])), 1).tolist()
        out["along_every_T_d0"] = np.round((rows[::4][:, [COL["centre_x"], COL["centre_y"]]] - p0) @ u / 0.1, 2).tolist()
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("which", nargs="+", help="kinematic, mpc, a JSON object of mpc's search settings, or a controller")
    p.add_argument("--trace", action="store_true", help="also the heading and the distance along every period")
    p.add_argument("--angles", type=float, nargs="+", default=[ANGLE], help="the corridor's directions, degrees")
    args = p.parse_args()
    for angle in args.angles:
        for which in args.which:
            print(json.dumps(run(which, args.trace, angle)), flush=True)


if __name__ == "__main__":
    main()
