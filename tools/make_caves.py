"""Writes the shipped caves (missions/caves/*.geojson) from corridor centre lines; rerun after editing them.

fork: modelled on the paper's figure 13 cave - a narrow entrance passage (2.3 d0) from the start, a
chamber, and a fork into two bent branches that end blind.
loop: a corridor ring around a rock pillar (a hole in the cave polygon) with three blind branches.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import shapely
from shapely.geometry import LineString, mapping

# (centre line, half width) per corridor; lengths in the paper's units (d0 = 0.1).
CAVES = {
    "fork": {
        "start": (0.5, 0.45),
        "corridors": [
            ([(0.5, 0.3), (0.5, 1.3)], 0.115),
            ([(0.5, 1.3), (0.85, 1.65)], 0.18),
            ([(0.85, 1.65), (0.5, 2.3), (0.65, 2.8)], 0.15),
            ([(0.85, 1.65), (1.6, 1.85), (2.3, 2.6)], 0.15),
        ],
    },
    "loop": {
        "start": (0.8, 0.8),
        "corridors": [
            ([(0.8, 0.8), (2.0, 0.8), (2.0, 1.8), (0.8, 1.8), (0.8, 0.8)], 0.15),
            ([(2.0, 0.8), (2.7, 0.45)], 0.14),
            ([(2.0, 1.8), (2.6, 2.6)], 0.14),
            ([(0.8, 1.8), (0.45, 2.75)], 0.14),
        ],
    },
}
DOMAIN = [0.0, 0.0, 3.2, 3.2]


def build(spec: dict) -> dict:
    parts = [LineString(line).buffer(half, quad_segs=8) for line, half in spec["corridors"]]
    cave = shapely.simplify(shapely.union_all(parts), 5e-4)
    cave = shapely.set_precision(cave, 1e-4)
    return {
        "type": "FeatureCollection",
        "bbox": DOMAIN,
        "features": [
            {"type": "Feature", "properties": {"role": "cave"}, "geometry": mapping(cave)},
            {"type": "Feature", "properties": {"role": "start"},
             "geometry": {"type": "Point", "coordinates": list(spec["start"])}},
        ],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "missions" / "caves")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for name, spec in CAVES.items():
        path = args.out / f"{name}.geojson"
        path.write_text(json.dumps(build(spec), indent=1) + "\n")
        print(path)


if __name__ == "__main__":
    main()
