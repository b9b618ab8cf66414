"""How fast the bell swims, and how fast it turns, between the two walls of a straight corridor: one
stroke throughout (A0 straight on, A1 a right turn) along the corridor's centreline, in the real fluid,
for several widths and in open water. One line of JSON per case: the speed (d0/T) and the turn (degrees
a period) in every period, and their means over the periods after `--settle`.

    python tools/corridor_speed.py [--widths 2.3 3 4 6 0] [--stroke 0] [--periods 16] [--settle 6]
        [--offset D] [--resolution 16] [--policy mpc]

--offset starts the bell D d0 right of the centreline (a bell beside one wall: a wide corridor and a
large offset).

A width is wall to wall in d0; 0 is open water (a room 12 d0 wide). The corridor is closed at both ends
(round caps) and long enough that the bell does not reach its far end; the fluid box is fitted to it
as for any cave (solver.box: auto).
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import shapely

from jellymission.controllers.base import Controller
from jellymission.mission import Mission
from jellymission.scales import D0
from jellymission.swimmer.state import COL

OPEN = 12.0  # d0: the room standing for open water


class Stroke(Controller):
    """Always the same stroke."""

    def __init__(self, action: int):
        self.action, self.name = action, f"A{action}"

    def act(self, rows, target, path=None, clearance=None, nearest=None) -> int:
        return self.action


def run(width: float, stroke: int, periods: int, settle: int, offset: float = 0.0, resolution: int = 16,
        policy: str | None = None) -> dict:
    w = (width or OPEN) * D0
    length = (0.7 * periods + 4) * D0 if stroke == 0 else w + 4 * D0
    start = np.array([offset * D0, 0.0])
    side = max(w, 6 * D0)
    if stroke == 0:
        cave = shapely.LineString([(0, -1.5 * D0), (0, length)]).buffer(w / 2, cap_style="round")
    else:  # a turn needs room all round: a square room of side max(w, 6 d0); the target behind, off the circle
        cave = shapely.box(-side / 2, -side / 2, side / 2, side / 2)
    document = {"name": "corridor", "kind": "navigate", "swimmer": {"start": start.tolist(), "heading": 90},
                "solver": {"resolution": resolution},
                "target": [start[0], float(length) - D0] if stroke == 0 else [0.0, -(side / 2 - D0)],
                "limits": {"periods": periods}, "output": {"record": False, "map": False}}
    if policy is not None:  # the controller follows the planner's path to the corridor's far end
        document["policy"] = policy
    controller = None if policy is not None else [Stroke(stroke)]
    summary, episode = Mission.from_dict(document, cave=cave).swim(controller=controller)
    rows = np.array(episode.log.rows)[::4]
    centre = rows[:, [COL["centre_x"], COL["centre_y"]]]
    axis = rows[:, [COL["apex_x"], COL["apex_y"]]] - centre
    heading = np.unwrap(np.arctan2(axis[:, 1], axis[:, 0]))
    speed = np.hypot(*np.diff(centre, axis=0).T) / D0
    turn = np.degrees(np.diff(heading))
    return {"width_d0": width, "offset_d0": offset, "resolution": resolution, "stroke": policy or f"A{stroke}", "status": summary["status"], "periods": len(speed),
            "speed_d0_per_T": np.round(speed, 3).tolist(), "turn_deg_per_T": np.round(turn, 2).tolist(),
            "settled_speed": round(float(speed[settle:].mean()), 3), "settled_turn": round(float(turn[settle:].mean()), 2),
            "gap_d0": summary["min_bell_wall_gap_d0"], "contact_steps": summary["contact_steps"],
            "actions": summary["chosen_actions"], "weave_d0": round(float(np.std(centre[settle:, 0]) / D0), 3)}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--widths", type=float, nargs="+", default=[2.3, 3, 4, 6, 0], help="wall to wall, d0 (0: open water)")
    p.add_argument("--stroke", type=int, default=0, choices=(0, 1), help="0: A0 straight on; 1: A1, a right turn")
    p.add_argument("--offset", type=float, default=0.0, help="the start's distance right of the centreline, d0")
    p.add_argument("--resolution", type=int, default=16, help="cells per d0")
    p.add_argument("--policy", default=None, help="a controller (mpc, route-mpc-near, ...) that swims the planner's path "
                   "down the corridor instead of one stroke")
    p.add_argument("--periods", type=int, default=16)
    p.add_argument("--settle", type=int, default=6, help="periods left out of the means (the start from rest)")
    args = p.parse_args()
    for width in args.widths:
        print(json.dumps(run(width, args.stroke, args.periods, args.settle, args.offset, args.resolution,
                                  args.policy)), flush=True)


if __name__ == "__main__":
    main()
