"""Copy evaluated policies into the package (jellymission/controllers/shipped/) with their evaluation on the card.

    python tools/ship_policies.py EVAL_DIR NAME=POLICY.pt [NAME=POLICY.pt ...] [--note TEXT]

The card also names the recipe the file was made with, missions/recipes/NAME.yaml (it must exist).

NAME is the shipped name (force15-pressure_skin, force15-lagrangian, baseline12, mpc); POLICY.pt was
evaluated in EVAL_DIR under its file stem (or NAME, for a shipped file). The policy file, its curves and
its card are copied (a shipped policy's own file: its card only; a period-map file has no curves, and
its card is the one it carries, with its search settings); the card gains `evaluation` (that controller's entry of
EVAL_DIR/summary.json, with the layouts, period limit, stepping and where the runs are) and an
optional `note`.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "jellymission" / "controllers" / "shipped"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("eval_dir", type=Path)
    p.add_argument("policies", nargs="+", help="NAME=POLICY.pt")
    p.add_argument("--note", default=None)
    a = p.parse_args()
    summary = json.loads((a.eval_dir / "summary.json").read_text())
    for item in a.policies:
        name, _, path = item.partition("=")
        src = Path(path)
        evaluated = src.stem if src.stem in summary["controllers"] else name
        entry = summary["controllers"][evaluated]
        if src.with_suffix(".json").exists():
            card = json.loads(src.with_suffix(".json").read_text())
        else:  # a period-map file (jellymission.controllers.period_map) carries its card and search settings
            import torch

            payload = torch.load(src, weights_only=True)
            card = {**json.loads(payload["card"]), "search": payload["search"]}
        card["evaluation"] = {**entry, "layouts": summary["layouts"], "periods_limit": summary["periods_limit"],
                              "stepping": summary["stepping"], "where": str(a.eval_dir), "evaluated_as": evaluated}
        recipe = Path("missions") / "recipes" / f"{name}.yaml"
        if not (ROOT / recipe).exists():
            raise SystemExit(f"{name}: no recipe {recipe}; write the recipe the file was made with first")
        card["recipe"] = str(recipe)
        if a.note:
            card["note"] = a.note
        else:
            card.pop("note", None)
        if src.resolve() != (SHIPPED / f"{name}.pt").resolve():  # a shipped policy re-evaluated: its card only
            shutil.copyfile(src, SHIPPED / f"{name}.pt")
            for suffix in (".curves.csv", ".curves.png"):
                if src.with_suffix(suffix).exists():
                    shutil.copyfile(src.with_suffix(suffix), SHIPPED / f"{name}{suffix}")
        (SHIPPED / f"{name}.json").write_text(json.dumps(card, indent=1) + "\n")
        print(f"{name}: {entry['successes']}/{entry['runs']} reached, median {entry['time_median_T']} T")


if __name__ == "__main__":
    main()
