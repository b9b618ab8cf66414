"""A closed cave's decision in its tight box against the 1.6 box's bench decision, timed in one process.

    PYTHONPATH=. python tools/cave_box_cost.py [--size 1.9] [--seed 3] [--corridors 6] [--decisions 8]

The cave is `world.random_cave` (drawn in a square of `size`), in the box `solver.box: auto` gives it;
the yardstick is `jellymission bench --decision --box 1.6`'s scene (the bell beside a straight wall,
256^2). Decisions alternate between the two so that a slow spell of a shared machine falls on both.
Prints the cave's bounds, both grids and marker counts, and the ratio of their median decisions.
"""

from __future__ import annotations

import argparse
import json

from jellymission.mission import Mission
from jellymission.mission.run import make_body
from jellymission.studies.bench import alternating_medians, decision_scene


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", type=float, default=1.9)
    p.add_argument("--seed", type=int, default=3)
    p.add_argument("--corridors", type=int, default=6)
    p.add_argument("--decisions", type=int, default=8)
    a = p.parse_args()
    mission = Mission.from_dict({"name": "cave", "kind": "explore", "dynamics": "fluid",
                                 "solver": {"resolution": 16, "reynolds": 100, "stepping": "fast"},
                                 "world": {"random_cave": {"seed": a.seed, "size": a.size, "corridors": a.corridors}}})
    scene = mission.scene
    runs = {"cave": make_body(scene).swimmer, "1.6 box": decision_scene(1.6, "fast")}
    median = alternating_medians(runs, a.decisions)
    xmin, ymin, xmax, ymax = scene.world.cave.bounds
    print(json.dumps({"cave_extent": [round(xmax - xmin, 3), round(ymax - ymin, 3)],
                      **{f"{k} grid": list(s.sim.grid.shape) for k, s in runs.items()},
                      **{f"{k} markers": int(sum(len(r.points) for r in s.sim.rigids)) for k, s in runs.items()},
                      **{f"{k} seconds": round(v, 3) for k, v in median.items()},
                      "ratio": round(median["cave"] / median["1.6 box"], 3)}))


if __name__ == "__main__":
    main()
