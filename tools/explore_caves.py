"""Kinematic exploration of the shipped caves and of 20 seeded random caves: a table, or JSON with --json.

Per cave: time until the boundary was fully seen and until the swimmer was back within d0 of the start
(periods T), path length (d0), coverage, refused moves (crossings must be 0; contacts = the body
pressed against a wall) and the closest approach of the centre to a wall (d0).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from jellymission.geometry import World, random_cave
from jellymission.planning.trip import kinematic_trip

ROOT = Path(__file__).resolve().parents[1]


def caves(count: int):
    for name in ("fork", "loop"):
        yield name, World.from_file(ROOT / "missions" / "caves" / f"{name}.geojson")
    for seed in range(count):
        cave = random_cave(seed, loop=seed % 2 == 0)
        yield f"random {seed}", World(domain=cave.domain, cave=cave.polygon, start=cave.start)


def main() -> None:
    parser = argparse.ArgumentParser(description="kinematic cave exploration")
    parser.add_argument("--random", type=int, default=20, help="number of seeded random caves")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows = []
    for name, world in caves(args.random):
        r = kinematic_trip(world, world.start)
        rows.append({"cave": name, "explored_T": r.explored_at_T, "home_T": r.t_over_T,
                     "returned_home": r.reached, "path_length_d0": r.path_length_d0, "coverage": r.coverage,
                     "crossings": r.crossings, "contacts": r.contacts,
                     "min_wall_distance_d0": r.min_wall_distance_d0,
                     "boundary_length_d0": world.boundary_length / 0.1})
    random_rows = [r for r in rows if r["cave"].startswith("random")]
    def values(key):  # a cave never fully seen counts as never (inf)
        return [np.inf if r[key] is None else r[key] for r in random_rows]

    summary = {key: {"min": float(np.min(values(key))), "median": float(np.median(values(key))),
                     "max": float(np.max(values(key)))}
               for key in ("explored_T", "home_T", "path_length_d0")} if random_rows else {}
    summary["all_complete_and_home"] = all(r["coverage"] == 1.0 and r["returned_home"] for r in rows)
    if args.json:
        print(json.dumps({"caves": rows, "random_summary": summary}, indent=1))
        return
    print(f"{'cave':10s} {'seen at T':>9s} {'home at T':>9s} {'path d0':>8s} {'coverage':>8s} "
          f"{'cross':>5s} {'contact':>7s} {'min wall d0':>11s}")
    for r in rows:
        print(f"{r['cave']:10s} {r['explored_T'] or np.inf:9.2f} {r['home_T']:9.2f} {r['path_length_d0']:8.1f} "
              f"{r['coverage']:8.4f} {r['crossings']:5d} {r['contacts']:7d} {r['min_wall_distance_d0']:11.3f}")
    for key, stats in summary.items():
        print(f"random caves {key}: {stats}")


if __name__ == "__main__":
    main()
