"""A mission's decision under both implicit couplings and in two boxes, timed in one process.

    PYTHONPATH=. python tools/coupling_cost.py [--mission missions/cave_exploration.yaml] [--against-box 3.2]

Builds the bell as the mission's run does (`bench_decision_mission`'s swimmer) in its own box and in
`--against-box`, each with the two-solve ("implicit") and one-solve ("predicted") coupling, and times
decisions alternating between the four, so that a slow spell of a shared machine falls on all. Prints
each one's median seconds and its ratio to the other box's two-solve decision (the cost before tight
boxes and the one-solve step).
"""

from __future__ import annotations

import argparse
import dataclasses
import json

from jellymission.studies.bench import alternating_medians, mission_swimmer
from jellymission.swimmer.swimmer import Swimmer
from solvers import RigidBoundary


def swimmer(mission: str, box, coupling: str) -> Swimmer:
    _, scene = mission_swimmer(mission, box)
    flow = dataclasses.replace(scene.flow, coupling=coupling)
    return Swimmer(scene.start - scene.origin, scene.heading, flow, rigids=[RigidBoundary("world", scene.markers)])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mission", default="missions/cave_exploration.yaml")
    p.add_argument("--against-box", type=float, default=3.2)
    p.add_argument("--decisions", type=int, default=6)
    a = p.parse_args()
    runs = {(box, c): swimmer(a.mission, None if box == "own" else a.against_box, c)
            for box in ("own", a.against_box) for c in ("implicit", "predicted")}
    median = alternating_medians(runs, a.decisions)
    base = median[(a.against_box, "implicit")]
    for (box, coupling), s in median.items():
        grid = runs[(box, coupling)].sim.grid.shape
        print(json.dumps({"box": box, "grid": list(grid), "coupling": coupling, "seconds_per_decision": round(s, 3),
                          "ratio": round(s / base, 3)}))


if __name__ == "__main__":
    main()
