"""The learning curves of docs/learning-results.md: success against real CFD decisions consumed, offline SAC
against model-based SAC (the route policy), and the route policy's curve in the period map's world.

    python tools/learning_curves.py [--suite-runs docs/suite-runs/test-1] [--finetuned CARD.json ...]
                                    [--finetuned-runs docs/suite-runs/test-ft]
                                    [--on-mpc-runs docs/suite-runs/test-route-mpc-near] [--out docs/learning-curves.png]

Left: each shipped learned controller's success on the single-obstacle test layouts 1000-1019 (its mean
time, failures at the 50 T limit, in the legend), against the real decisions behind it (its card): the
offline SAC policies from their runs by the earlier evaluator (docs/learning-eval-r4/test), the route policy and mpc from the suite's test split
(`--suite-runs`), heading as a line; the route policy fine-tuned in the fluid (`--finetuned`, their cards;
their runs in `--finetuned-runs`) at the real decisions each consumed, joined to the route policy they came
from; `route-mpc` and the shipped `route-mpc-near`, SAC on top of mpc distilled, from their test runs
(`--on-mpc-runs`). Right: the route policies' greedy success from the courses' starts in the map, against
simulated periods (their curves files), with the rule on the route in the map as a line.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "jellymission" / "controllers" / "shipped"


def suite_success(folder: Path, controller: str, family: str = "single_obstacle") -> tuple[int, int, float] | None:
    """Successes, runs and the mean time with failures at the limit."""
    runs = [json.loads(p.read_text()) for p in sorted((folder / "runs").glob(f"{family}__*__{controller}.json"))]
    if not runs:
        return None
    mean = sum(r["t_over_T"] if r["success"] else r["periods_limit"] for r in runs) / len(runs)
    return sum(r["success"] for r in runs), len(runs), mean


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite-runs", type=Path, default=ROOT / "docs" / "suite-runs" / "test-1")
    parser.add_argument("--finetuned", type=Path, nargs="*", default=[ROOT / "docs" / "finetune-1" / "route-ft.json",
                                                                      ROOT / "docs" / "finetune-2" / "route-ft2.json"])
    parser.add_argument("--finetuned-runs", type=Path, default=ROOT / "docs" / "suite-runs" / "test-ft")
    parser.add_argument("--on-mpc-runs", type=Path, default=ROOT / "docs" / "suite-runs" / "test-route-mpc-near")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "learning-curves.png")
    args = parser.parse_args()

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
    points = []
    # the offline SAC policies' single-obstacle test runs, by the earlier evaluator (docs/learning.md)
    offline = json.loads((ROOT / "docs" / "learning-eval-r4" / "test" / "summary.json").read_text())["controllers"]
    for name, evaluated_as in (("baseline12", "b12-prior-a0.03-s0"),
                               ("force15-pressure_skin", "f15-pressure_skin-prior-a0.03-s0"),
                               ("force15-lagrangian", "f15-lagrangian-prior-a0.03-s0")):
        card = json.loads((SHIPPED / f"{name}.json").read_text())
        e = offline[evaluated_as]
        points.append((f"{name} (offline SAC)", card["decisions"], e["successes"], e["runs"], e["time_capped_mean_T"], "o"))
    route = json.loads((SHIPPED / "route.json").read_text())
    for name, marker, label in (("route", "s", "route (SAC in the map)"), ("mpc", "^", "mpc (rollouts in the map)")):
        got = suite_success(args.suite_runs, name)
        if got is not None:
            points.append((label, route["real_decisions"], *got, marker))
    for name, marker, label, card in (
            ("route-mpc", "v", "route-mpc (SAC in the map on mpc distilled)",
             ROOT / "docs" / "suite-runs" / "tuning-route-mpc" / "policies" / "route-mpc.json"),
            ("route-mpc-near", "*", "route-mpc-near (the same, arriving with a margin)", SHIPPED / "route-mpc-near.json")):
        got = suite_success(args.on_mpc_runs, name)
        if got is not None:
            points.append((label, json.loads(card.read_text())["real_decisions"], *got, marker))
    curve = [(route["real_decisions"], suite_success(args.suite_runs, "route"))]
    for card in args.finetuned:
        got = suite_success(args.finetuned_runs, card.stem) if card.exists() else None
        if got is not None:
            decisions = json.loads(card.read_text())["real_decisions"]
            points.append((f"{card.stem} (route fine-tuned in the fluid)", decisions, *got, "D"))
            curve.append((decisions, got))
    if len(curve) > 1 and curve[0][1] is not None:
        left.plot([d for d, _ in curve], [g[0] / g[1] for _, g in curve], color="grey", lw=0.8)
    heading = suite_success(args.suite_runs, "heading")
    for label, decisions, successes, runs, mean, marker in points:
        left.scatter([decisions], [successes / runs], marker=marker, s=60,
                     label=f"{label}: {successes}/{runs}, {mean:.2f} T")
    if heading is not None:
        left.axhline(heading[0] / heading[1], color="grey", ls=":",
                     label=f"heading: {heading[0]}/{heading[1]}, {heading[2]:.2f} T")
    left.set_xlabel("real CFD decisions consumed")
    left.set_ylabel("success, single-obstacle test layouts 1000-1019")
    left.set_ylim(0.5, 1.02)
    left.legend(fontsize=7, loc="lower right")
    left.set_title("success in the fluid")

    for name, marker, label in (("route", "s-", "route, arrived within 1 d0"),
                                ("route-mpc-near", "*-", "route-mpc-near, arrived within 0.5 d0")):
        rows = list(csv.DictReader((SHIPPED / f"{name}.curves.csv").open()))
        right.plot([float(r["simulated"]) for r in rows], [float(r["arrived"]) for r in rows], marker, label=label)
    right.axhline(route.get("prior_in_map", route.get("rule_in_map"))["arrived"], color="grey", ls=":",
                  label="the rule on the route, within 1 d0")
    right.set_xlabel("simulated periods (model transitions)")
    right.set_ylabel("share of the 72 courses reached in the map")
    right.set_ylim(0.5, 1.0)
    right.legend(fontsize=8)
    right.set_title("the route policy in the period map")
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(args.out)


if __name__ == "__main__":
    main()
