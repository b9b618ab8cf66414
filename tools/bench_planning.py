"""Benchmark of sensing and replanning per decision (never a test): prints a table, or JSON with --json.

replan = Navigator.plan (goal, A* on the 64 x 64 maze of the 3.2 x 3.2 domain, pilot), timed at every
decision of kinematic trips: exploration of the shipped fork cave, and target runs through five seeded
random obstacle fields (start and target at opposite corners, obstacles unknown at the start); plus
the longest replan there is in the fork cave once mapped (from the far branch tip home).
sense = Navigator.sense (occluded sighting of boundary markers and free-space probes within R, map update),
timed at every decision of the fork exploration with markers at d0/20 and at dx/2 = 0.0015625.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from jellymission.geometry import World, random_obstacles
from jellymission.geometry.sensing import SensingConfig
from jellymission.planning import NavigationConfig, Navigator
from jellymission.planning.kinematic import KinematicSwimmer

ROOT = Path(__file__).resolve().parents[1]
FIELD = (0.0, 0.0, 3.2, 3.2)


def timed_trip(world: World, start, target=None, navigation=NavigationConfig(), decisions=2400):
    """Per-decision wall times (ms) of sense and plan along a kinematic trip."""
    navigator = Navigator(world, start, target, navigation)
    body = KinematicSwimmer(world, navigator.start, heading=0.0 if target is not None else np.pi / 2)
    sense, plan = [], []
    for _ in range(decisions):
        t0 = time.perf_counter()
        navigator.sense(body.position)
        t1 = time.perf_counter()
        decision = navigator.plan(body.position)
        t2 = time.perf_counter()
        sense.append((t1 - t0) * 1e3)
        plan.append((t2 - t1) * 1e3)
        if decision.pilot is None:
            break
        body.advance(decision.pilot)
    return np.array(sense), np.array(plan), navigator


def field(seed: int) -> World:
    obstacles = random_obstacles(seed, FIELD, 25, keep_clear=[(0.3, 0.3), (2.9, 2.9)], min_gap=0.1)
    return World(domain=FIELD, obstacles=obstacles)


def row(name, values, extra=""):
    return {"case": name, "decisions": int(len(values)), "median_ms": float(np.median(values)),
            "p95_ms": float(np.percentile(values, 95)), "max_ms": float(values.max()), "note": extra}


def main() -> None:
    parser = argparse.ArgumentParser(description="sensing and replanning time per decision")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    args = parser.parse_args()
    rows = []

    fork = World.from_file(ROOT / "missions" / "caves" / "fork.geojson")
    sense, plan, navigator = timed_trip(fork, fork.start)
    maze = f"{navigator.maze.nx}x{navigator.maze.ny}"
    rows.append(row("first decision (builds grid graph)", plan[:1], "once per maze size"))
    rows.append(row("replan, fork cave exploration", plan[1:], f"maze {maze}"))
    # Longest replan: the mapped cave, home from the tip of the far branch (the whole cave to search).
    navigator.mode = "home"
    tip = np.array([2.2, 2.5])
    longest = []
    for _ in range(20):
        t0 = time.perf_counter()
        decision = navigator.plan(tip)
        longest.append((time.perf_counter() - t0) * 1e3)
    rows.append(row("replan, far tip -> start, mapped", np.array(longest), f"path {len(decision.path)} cells"))
    rows.append(row("sense, fork cave, markers d0/20", sense, f"{len(navigator.sensor.markers.points)} markers"))

    fine = NavigationConfig(sensing=SensingConfig(marker_spacing=0.0015625))
    sense, _, navigator = timed_trip(fork, fork.start, navigation=fine)
    rows.append(row("sense, fork cave, markers dx/2", sense, f"{len(navigator.sensor.markers.points)} markers"))

    plans = []
    for seed in range(5):
        _, plan, navigator = timed_trip(field(seed), (0.3, 0.3), (2.9, 2.9))
        plans.append(plan)
    rows.append(row("replan, obstacle fields to target", np.concatenate(plans),
                    f"maze {navigator.maze.nx}x{navigator.maze.ny}, 5 fields x 25 obstacles"))

    if args.json:
        print(json.dumps({"rows": rows}, indent=1))
        return
    print(f"{'case':36s} {'decisions':>9s} {'median ms':>10s} {'p95 ms':>8s} {'max ms':>8s}  note")
    for r in rows:
        print(f"{r['case']:36s} {r['decisions']:9d} {r['median_ms']:10.2f} {r['p95_ms']:8.2f} "
              f"{r['max_ms']:8.2f}  {r['note']}")


if __name__ == "__main__":
    main()
