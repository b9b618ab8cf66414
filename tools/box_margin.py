"""How much rock a closed cave's tight box needs: the bell swims the same decisions in the fork cave
with the tight box's wall margin varied, against the 3.2 box (512^2) as the reference.

    PYTHONPATH=. python tools/box_margin.py [--decisions 4] [--margins 0 0.25 0.5 1.0]

Prints, per margin (d0), the grid, and the differences from the 3.2 box in the bell's centre (d0),
heading (degrees) and quarter-averaged skin force (relative) after the decisions.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from jellymission.mission import scene as scenes
from jellymission.mission.mission import Mission
from jellymission.scales import D0
from jellymission.swimmer.actions import Action
from jellymission.swimmer.swimmer import Swimmer
from solvers import RigidBoundary

MISSION = Path(__file__).resolve().parents[1] / "missions" / "cave_exploration.yaml"


def swim(box, margin: float | None, decisions: int) -> dict:
    document = Mission.from_yaml(MISSION).spec.model_dump(mode="json")
    document["solver"]["box"] = box
    old = scenes.WALL_MARGIN
    if margin is not None:
        scenes.WALL_MARGIN = margin * D0
    try:
        scene = Mission.from_dict(document, base_dir=MISSION.parent).scene
    finally:
        scenes.WALL_MARGIN = old
    swimmer = Swimmer(scene.start - scene.origin, scene.heading, scene.flow,
                      rigids=[RigidBoundary("world", scene.markers)])
    for _ in range(decisions):
        record = swimmer.decide(Action.FORWARD)
    grid = scene.flow.grid()
    return {"grid": [grid.nx, grid.ny], "centre": (record.centre + scene.origin).tolist(),
            "heading_deg": float(np.degrees(swimmer.bell.heading())), "skin": record.pressure_skin.tolist()}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--decisions", type=int, default=4)
    p.add_argument("--margins", type=float, nargs="+", default=[0.0, 0.25, 0.5, 1.0])
    a = p.parse_args()
    reference = swim(3.2, None, a.decisions)
    rows = []
    for m in a.margins:
        r = swim("auto", m, a.decisions)
        r["margin_d0"] = m
        r["d_centre_d0"] = float(np.linalg.norm(np.subtract(r["centre"], reference["centre"])) / D0)
        r["d_heading_deg"] = r["heading_deg"] - reference["heading_deg"]
        r["d_skin_rel"] = float(np.linalg.norm(np.subtract(r["skin"], reference["skin"])) / np.linalg.norm(reference["skin"]))
        rows.append(r)
        print(json.dumps({k: r[k] for k in ("margin_d0", "grid", "d_centre_d0", "d_heading_deg", "d_skin_rel")}), flush=True)
    print(json.dumps({"reference": reference}))


if __name__ == "__main__":
    main()
