"""What `mpc` priced at each period's choice, in the fluid, on one instance of a suite family: for each
first stroke, the cost of its best plan, with the berth (as swum) and without it (the same plans priced
with no clearance). Then how often each stroke was swum, and how often the berth changed the choice.

    python tools/mpc_prices.py --family explore --seed 10000 --periods 80 [--policy mpc-walls]
        [--out out/mpc-prices/explore-10000.jsonl]

One line of JSON per period's choice: the period, the centre and axis angle, the speed over the last
period (d0/T), the clearance (d0), the pilot, the route's
end, the stroke swum, the rule's stroke, and the two cost rows (A0..A3).
Read-only: the run's strokes are the controller's own, and the second pricing does not feed back.
Every bell of a team is logged, each line naming its bell.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from jellymission import controllers  # noqa: E402
from jellymission.controllers.mpc import MPCController  # noqa: E402
from jellymission.mission import Mission  # noqa: E402
from jellymission.scales import D0  # noqa: E402
from jellymission.suites.schema import load_suite  # noqa: E402

STROKES = ("A0", "A1", "A2", "A3")


class PricedMPC(MPCController):
    """mpc, unchanged, that also prices every choice's plans without the berth and keeps both rows."""

    def __init__(self, inner: MPCController):
        super().__init__(inner.model, inner.search, inner.name, inner.base)
        self.lines: list[dict] = []
        self._swum = None  # the rollout the choice was made on: (cost, first)

    def rollout(self, motion, past, psi, centre, target, plans, path=None, clearance=None, nearest=None,
                along=None):
        self._swum = super().rollout(motion, past, psi, centre, target, plans, path, clearance, nearest, along)
        return self._swum

    def choose_many(self, motion, past, psi, centre, target, path=None, clearance=None, nearest=None, along=None):
        chosen = super().choose_many(motion, past, psi, centre, target, path, clearance, nearest, along)
        plans = np.vstack([np.full((1, self.search.free), -1), self.plans])
        swum = self._swum
        priced = [swum, MPCController.rollout(self, motion, past, psi, centre, target, plans, path, None, nearest,
                                              along)]
        room = clearance(np.asarray(centre, float)) if clearance is not None else np.full(len(centre), np.inf)
        for b in range(len(centre)):
            rows = [[float(np.min(cost[b][first[b] == a])) for a in range(4)] for cost, first in priced]
            self.lines.append({
                "centre": np.round(centre[b], 4).tolist(), "psi_deg": round(float(np.degrees(psi[b])), 1),
                "speed_d0_per_T": round(float(np.hypot(*motion[b, -1, 1:])) / D0, 4),
                "clearance_d0": round(float(room[b]) / D0, 3), "swum": STROKES[int(chosen[b])],
                "pilot": np.round(target[b], 4).tolist(),
                "route_end": None if path is None else np.round(path[-1], 4).tolist(),
                "rule": STROKES[int(priced[0][1][b, 0])], "cost": np.round(rows[0], 3).tolist(),
                "cost_no_berth": np.round(rows[1], 3).tolist()})
        return chosen


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default=str(ROOT / "missions/suites/navigation.yaml"))
    parser.add_argument("--family", default="explore")
    parser.add_argument("--seed", type=int, required=True, help="the instance's seed")
    parser.add_argument("--periods", type=float, default=80.0, help="period limit of the run")
    parser.add_argument("--policy", default="mpc-walls", help="an mpc controller: mpc, mpc-walls or a map file")
    parser.add_argument("--out", help="the JSON lines (default out/mpc-prices/FAMILY-SEED-POLICY.jsonl)")
    args = parser.parse_args(argv)
    suite = load_suite(args.suite)
    # a map file named here is relative to here, not to the suite file (as evaluate reads it)
    policy = str(Path(args.policy).resolve()) if args.policy.endswith(".pt") else args.policy
    document = suite.mission(args.family, args.seed)
    document = {**document, "policy": policy, "limits": {**document.get("limits", {}), "periods": args.periods}}
    mission = Mission.from_dict(document, base_dir=suite.base_dir)
    priced = []
    for _ in mission.spec.bells:
        inner = controllers.load(policy)
        if not isinstance(inner, MPCController):
            parser.error(f"--policy: {args.policy} is not an mpc controller")
        priced.append(PricedMPC(inner))
    summary, _ = mission.swim(controller=priced)
    out = Path(args.out or ROOT / "out" / "mpc-prices" / f"{args.family}-{args.seed}-{Path(args.policy).stem}.jsonl")
    out.parent.mkdir(parents=True, exist_ok=True)
    lines = [{"bell": k, "period": i, **line} for k, c in enumerate(priced) for i, line in enumerate(c.lines)]
    out.write_text("".join(json.dumps(line) + "\n" for line in lines))
    swum = Counter(line["swum"] for line in lines)
    unberthed = [STROKES[int(np.argmin(line["cost_no_berth"]))] for line in lines]
    unpriced = Counter(unberthed)
    turned = sum(u != line["swum"] for u, line in zip(unberthed, lines))
    drifts = sum(line["swum"] == "A3" for line in lines)
    held = sum(u != "A3" for u, line in zip(unberthed, lines) if line["swum"] == "A3")
    print(f"{args.family} {args.seed} {args.policy}: {summary['status']} at {summary['t_over_T']} T, "
          f"{len(lines)} choices, one a period")
    print("  swum:            " + ", ".join(f"{s} {swum[s]}" for s in STROKES))
    print("  best unberthed:  " + ", ".join(f"{s} {unpriced[s]}" for s in STROKES))
    print(f"  the berth changed {turned} choices; of {drifts} drifts, {held} would not have drifted without it")
    print(f"  -> {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
