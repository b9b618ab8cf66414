"""Passage runs by the gap's width: where a controller is slow.

    python tools/passage_gaps.py DIR [DIR ...] [--runs]

For each evaluation folder, every `passage` record's gap (between two box obstacles or two wall ends,
in d0) and the start's offset from the gap's centre, then per controller the mean time (failures at
the period limit) on gaps narrower than 3 d0 and on the others. --runs lists the runs too.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from jellymission.scales import D0
from jellymission.suites.evaluate import read_run

NARROW_D0 = 3.0


def gap(world: dict) -> tuple[float, float]:
    """Width of the passage (domain units) and the x of its centre."""
    boxes = sorted(o["box"] for o in world.get("obstacles", []) if "box" in o)
    if len(boxes) == 2:
        left, right = boxes
        return right[0] - left[2], (right[0] + left[2]) / 2
    (_, left_end), (right_start, _) = sorted(world["walls"])
    return right_start[0] - left_end[0], (right_start[0] + left_end[0]) / 2


def _cell(times: list[float]) -> str:
    return f"{len(times)}, {np.mean(times):.1f}" if times else "0"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+")
    parser.add_argument("--runs", action="store_true")
    args = parser.parse_args()
    for folder in args.folders:
        records = [r for r in (read_run(p) for p in sorted(Path(folder, "runs").glob("passage__*.json"))) if r]
        print(f"## {folder}\n")
        print("| controller | gaps < 3 d0: runs, mean t/T | wider: runs, mean t/T |\n|---|---|---|")
        by: dict[str, list] = {}
        for r in records:
            width, centre = gap(r["mission"]["world"])
            time = r["t_over_T"] if r["success"] else r["periods_limit"]
            by.setdefault(r["controller"], []).append((r["seed"], width / D0, (r["mission"]["swimmer"]["start"][0] - centre) / D0, time))
        for name, rows in sorted(by.items()):
            narrow = [t for _, w, _, t in rows if w < NARROW_D0]
            wide = [t for _, w, _, t in rows if w >= NARROW_D0]
            print(f"| {name} | {_cell(narrow)} | {_cell(wide)} |")
        if args.runs:
            print("\n| controller | seed | gap / d0 | start - gap centre / d0 | t/T |\n|---|---|---|---|---|")
            for name, rows in sorted(by.items()):
                for seed, w, offset, t in sorted(rows):
                    print(f"| {name} | {seed} | {w:.2f} | {offset:+.2f} | {t:.2f} |")
        print()


if __name__ == "__main__":
    main()
