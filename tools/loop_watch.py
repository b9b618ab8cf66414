"""A pilot of a loop watch for `mpc-walls-exact`: where the bell goes round in circles, the rule's strokes.

At each period's choice the watch looks for the bell back within 0.5 d0 of where it was 8 to 50 periods
before, moving the same way (the cosine between the two periods' directions of travel above 0.7), having
swum 3 to 20 d0 in between (tools/loops.py's loop, `returned`, read once a period). While it fires, and for `--hold`
periods after, the controller takes the heading rule's stroke (its plans' row 0) instead of the search's.
The runs of the explore family's tuning caves, each as `jellymission evaluate --runs 3` draws repeat K,
one JSON line per run (home T, how often the watch fired); `--hold 0` runs without the watch.

    python tools/loop_watch.py 20005:0 20004:1 ... [--hold 6]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from loops import returned  # tools/, beside this file

from jellymission import controllers
from jellymission.mission import Mission
from jellymission.mission.jitter import repeat
from jellymission.suites.schema import load_suite

ROOT = Path(__file__).resolve().parents[1]


def watched(hold: int):
    """mpc-walls-exact whose choices go through the watch, and the watch's count of firings."""
    c = controllers.load("mpc-walls-exact")
    search = c.choose_many
    where: list[np.ndarray] = []  # the centre at each period's choice
    watch = {"hold": 0, "fired": 0}

    def choose_many(motion, past, psi, centre, target, path=None, clearance=None, nearest=None, along=None):
        where.append(np.asarray(centre[0], dtype=float))
        p = np.array(where)
        step = np.diff(p, axis=0)
        way = np.vstack([[np.nan, np.nan], step / (np.hypot(*step.T)[:, None] + 1e-12)])  # over the period before
        swum = np.concatenate([[0.0], np.cumsum(np.hypot(*step.T))])
        if hold > 0 and returned(p, way, swum, len(p) - 1, per_T=1) is not None:
            watch["fired"] += watch["hold"] == 0
            watch["hold"] = hold
        if watch["hold"] > 0:
            watch["hold"] -= 1
            rule = np.full((1, c.search.free), -1)
            _, first = c.rollout(motion, past, psi, centre, target, rule, path, clearance, nearest, along)
            return first[:, 0].astype(int)
        return search(motion, past, psi, centre, target, path, clearance, nearest, along)

    c.choose_many = choose_many
    return c, watch


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", help="SEED:K, the explore family's cave SEED as repeat K")
    p.add_argument("--hold", type=int, default=6, help="periods of the rule's strokes after the watch fires (0: no watch)")
    args = p.parse_args()
    suite = load_suite(ROOT / "missions" / "suites" / "navigation.yaml")
    for run in args.runs:
        seed, k = (int(x) for x in run.split(":"))
        document = {**repeat(suite.mission("explore", seed), k, suite.base_dir), "policy": "mpc-walls-exact"}
        controller, watch = watched(args.hold)
        summary, _ = Mission.from_dict(document, base_dir=suite.base_dir).swim(controller=[controller])
        print(json.dumps({"seed": seed, "k": k, "hold": args.hold, "status": summary["status"],
                          "home_T": summary["t_over_T"], "explored_at_T": summary["explored_at_T"],
                          "fired": watch["fired"], "contact_steps": summary["contact_steps"]}), flush=True)


if __name__ == "__main__":
    main()
