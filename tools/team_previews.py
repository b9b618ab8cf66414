"""Kinematic previews of teams on the explore family's caves: one bell (`explore`), two (`explore_team`) and
three (`explore_team3`) on the same seeds, as a markdown table (or JSON with --json).

Per cave and team size: the time the whole boundary was seen and the time every bell was home (periods T),
and the team's home time over one bell's. A preview is the planner's plan, not a swimmer's: the points
swim at the bell's speed for the channel they are in and turn at most 3.2 degrees a decision, and they
never meet.

    python tools/team_previews.py [--split test] [--seeds 10000 10001 20000-20006] [--json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from jellymission.mission import Mission
from jellymission.suites.schema import load_suite

ROOT = Path(__file__).resolve().parents[1]
FAMILIES = {1: "explore", 2: "explore_team", 3: "explore_team3"}


def preview(suite, family: str, seed: int) -> dict:
    document = {**suite.mission(family, seed), "dynamics": "kinematic"}
    summary, _ = Mission.from_dict(document, base_dir=suite.base_dir).swim()
    return {"status": summary["status"], "explored_at_T": summary["explored_at_T"], "home_T": summary["t_over_T"]}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--split", default="test", choices=["tuning", "held-out", "test"])
    p.add_argument("--seeds", nargs="+", help="these cave seeds instead of the split's (a range as FIRST-LAST)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    suite = load_suite(ROOT / "missions" / "suites" / "navigation.yaml")
    rows = []
    seeds = suite.seeds("explore", args.split) if not args.seeds else [
        s for word in args.seeds for s in (range(int(word.split("-")[0]), int(word.split("-")[-1]) + 1))]
    for seed in seeds:
        rows.append({"seed": seed, **{n: preview(suite, family, seed) for n, family in FAMILIES.items()}})
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    print("| cave (seed) | 1 bell: all seen, home | 2 bells | 3 bells | home, 2 / 1 | home, 3 / 1 |")
    print("|---|---|---|---|---|---|")
    ratios = {2: [], 3: []}
    for row in rows:
        cells = [f"{row[n]['explored_at_T']:g}, {row[n]['home_T']:g}" if row[n]["status"] == "home"
                 else f"{row[n]['status']} at {row[n]['home_T']:g}" for n in FAMILIES]
        for n in (2, 3):
            ratios[n].append(row[n]["home_T"] / row[1]["home_T"])
        print(f"| {row['seed']} | " + " | ".join(cells) + f" | {ratios[2][-1]:.2f} | {ratios[3][-1]:.2f} |")
    mean = {n: sum(r) / len(r) for n, r in ratios.items()}
    print(f"| mean | | | | {mean[2]:.2f} | {mean[3]:.2f} |")


if __name__ == "__main__":
    main()
