"""Period maps compared on the episodes a recipe's fit held out: how well each predicts a period's turn
and travel, per campaign and near the boundary, with the logged strokes.

The recipe fixes the data and the held-out draw (map.seed, map.holdout over its datasets' episodes, as
`fit-map` draws it), so a map fitted by another recipe, or a shipped one, is measured on the same
episodes; a map that never saw a campaign has all of that campaign's episodes unseen, the held-out ones
among them. Per map and campaign: R^2 of a period's turn, forward and sideways travel over the held-out
periods, the same within 1 d0 of the boundary, and the 6-period open-loop errors of the turn (degrees)
and of the position (d0), median and 90th percentile.

    python tools/map_errors.py missions/recipes/mpc-walls-sectors.yaml MAP.pt [MAP2.pt ...] [--json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from jellymission.controllers.period_map import load
from jellymission.learning import fit_map
from jellymission.learning.campaign import nearest_boundary
from jellymission.learning.recipe import load as load_recipe
from jellymission.learning.training import load_data
from jellymission.scales import D0


def held_out(recipe_path: str) -> tuple[list[np.ndarray], list[dict], list[str]]:
    """The held-out episodes of the recipe's fit: rows, worlds and the campaign each came from."""
    recipe = load_recipe(recipe_path, "map")
    config = recipe.sections["map"]
    _, rows, held, worlds = load_data(recipe.datasets)
    source = [h["campaign"] for h in held for _ in range(h["episodes"])]
    whole = [k for k, r in enumerate(rows) if len(fit_map.tables_of([r]))]  # the episodes fit() keeps
    out = np.random.default_rng(config.seed).random(len(whole)) < config.holdout
    keep = [k for k, o in zip(whole, out) if o]
    return [rows[k] for k in keep], [worlds[k] for k in keep], [source[k] for k in keep]


def measure(path: str, rows: list[np.ndarray], worlds: list[dict]) -> dict:
    model, _ = load(path)
    near = [nearest_boundary(w) for w in worlds]
    tables = fit_map.tables_of(rows, near, model.config.sectors)
    reach = np.concatenate([t[:, 4] for t in tables])
    if not model.walls:
        tables = [t[:, :4] for t in tables]
    x, y, _ = fit_map.samples(tables, model.config.history, mirror=False)
    within = reach > np.exp(-1.0)
    out = {"periods": len(y), "r2": fit_map._scores(model, x, y), "within_1_d0": int(within.sum()),
           "r2_within_1_d0": fit_map._scores(model, x[within], y[within]) if within.sum() > 10 else None}
    roll = fit_map.rollout_errors(model, tables)
    if roll.get("starts"):
        out["rollout_6"] = {"turn_deg": [round(roll["turn_error_deg_median"], 2), round(roll["turn_error_deg_p90"], 2)],
                            "position_d0": [round(roll["position_error_median"] / D0, 3),
                                            round(roll["position_error_p90"] / D0, 3)]}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("recipe")
    parser.add_argument("maps", nargs="+")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows, worlds, source = held_out(args.recipe)
    results = {}
    for path in args.maps:
        results[path] = {}
        for campaign in sorted(set(source)):
            pick = [k for k, s in enumerate(source) if s == campaign]
            results[path][campaign] = measure(path, [rows[k] for k in pick], [worlds[k] for k in pick])
    if args.json:
        print(json.dumps(results, indent=1))
        return
    print("| map | campaign | periods | R^2 turn, forward, sideways | within 1 d0: periods, R^2 | 6 periods: turn deg, "
          "position d0 (median, p90) |")
    print("|---|---|---|---|---|---|")
    for path, per in results.items():
        for campaign, r in per.items():
            r2 = ", ".join(f"{v:.3f}" for v in r["r2"].values())
            near = (f"{r['within_1_d0']}, " + ", ".join(f"{v:.3f}" for v in r["r2_within_1_d0"].values())
                    if r["r2_within_1_d0"] else f"{r['within_1_d0']}")
            roll = r.get("rollout_6", {})
            print(f"| {Path(path).stem} | {campaign} | {r['periods']} | {r2} | {near} | "
                  f"{roll.get('turn_deg')}, {roll.get('position_d0')} |")


if __name__ == "__main__":
    main()
