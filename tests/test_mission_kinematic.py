"""A cave nobody here explored before, given only as a GeoJSON polygon and a start in the mission file,
is explored with the kinematic preview to full coverage and home, with no code change."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import shapely
from mission_helpers import write

from jellymission.cli import main
from jellymission.geometry import World
from jellymission.mission.summary import SUMMARY

DATA = Path(__file__).resolve().parent / "data"


def test_hand_drawn_u_cave_is_explored_and_the_swimmer_comes_home(tmp_path, capsys):
    mission = {
        "name": "u-cave",
        "kind": "explore",
        "dynamics": "kinematic",
        "swimmer": {"start": [0.5, 1.2], "heading": 90},
        "world": {"cave": str(DATA / "u_cave.geojson")},
        "limits": {"periods": 600},
        "output": {"record": False, "checkpoint_every": 50},
    }
    path = write(tmp_path / "u.yaml", mission)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["preview_only"] is True and "kinematic" in summary["note"]
    assert summary["coverage"] == 1.0 and summary["returned_home"] is True and summary["reached"] is True
    assert summary["status"] == "home" and summary["crossings"] == 0
    assert summary["explored_at_T"] < summary["t_over_T"] < 600
    final = np.array(summary["final_position"])
    assert np.hypot(*(final - [0.5, 1.2])) <= 0.1
    # the track stays inside the cave
    world = World.from_file(DATA / "u_cave.geojson")
    xy = np.loadtxt(tmp_path / "out" / "trajectory.csv", delimiter=",", skiprows=1, usecols=(2, 3))
    assert world.free.contains(shapely.LineString(xy))
    assert not (tmp_path / "out" / "recording.rrd").exists()


def test_a_mission_built_in_python_around_a_shapely_polygon(tmp_path):
    from jellymission.mission import Mission

    cave = shapely.LineString([(0.5, 0.5), (2.0, 0.5), (2.0, 1.8)]).buffer(0.2, cap_style="square")
    mission = Mission.from_dict({"name": "my_cave", "kind": "explore", "dynamics": "kinematic",
                                 "swimmer": {"start": [0.5, 0.5], "heading": 0}, "limits": {"periods": 400},
                                 "output": {"record": False, "map": False}}, cave=cave)
    summary = mission.run(out=tmp_path / "out")
    assert summary["reached"] and summary["coverage"] == 1.0 and summary["returned_home"]
    # the keys of a fluid run's summary, those of the fluid only null
    assert list(summary) == list(SUMMARY)
    assert summary["min_bell_wall_gap_d0"] is None and summary["contact_steps"] is None and summary["solver"] is None
    # the cave is kept beside the outputs, and the resolved mission reruns from the files alone
    assert (tmp_path / "out" / "cave.wkt").is_file()
    assert main(["validate", str(tmp_path / "out" / "mission.resolved.yaml")]) == 0


def test_with_short_sight_the_swimmer_feels_its_way_round_the_cylinder(tmp_path):
    """Sight of 0.5 d0, shorter than the bell's reach: the cylinder is found by touch only, and the path
    goes round what was felt. Before `touch` the preview stopped 0.5 d0 short of the cylinder for ever."""
    from jellymission.mission import Mission

    mission = Mission.from_dict({
        "name": "short_sight", "kind": "navigate", "dynamics": "kinematic",
        "swimmer": {"start": [0.8, 0.25], "heading": 90}, "sensing": {"radius": 0.05},
        "world": {"obstacles": [{"circle": {"centre": [0.8, 0.72], "radius": 0.15}}]},
        "target": [0.8, 1.25], "limits": {"periods": 90}, "output": {"record": False, "map": False}})
    summary = mission.run(out=tmp_path / "out")
    assert summary["status"] == "arrived" and summary["t_over_T"] < 60
    assert 0.05 < summary["coverage"] < 0.5  # only the side it touched
    assert summary["min_wall_distance_d0"] >= 0.5 - 1e-6
