"""Two decisions side by side: what a data campaign on two workers gets from two cores.

Times `jellymission bench --decision` in one worker process alone, then in two worker
processes at once, and prints each one's seconds per decision and the ratio to the lone run
(the goal is at most 1.2). Run it on an otherwise idle machine: any other load lands on the
pair and not on the lone run.

    python tools/bench_side_by_side.py [--box 1.6] [--stepping fast] [--decisions 8] [--json]
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

from jellymission.studies.bench import bench_decision


def _one(args: tuple[float, str, int]) -> dict:
    return bench_decision(*args)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--box", type=float, default=1.6)
    p.add_argument("--stepping", default="fast")
    p.add_argument("--decisions", type=int, default=8)
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    job = (a.box, a.stepping, a.decisions)
    with ProcessPoolExecutor(2, mp_context=get_context("spawn")) as pool:
        list(pool.map(_one, [(a.box, a.stepping, 1)] * 2))  # both workers start, load kernels and plans
        alone = pool.submit(_one, job).result()
        pair = list(pool.map(_one, [job, job]))
    result = {"box": a.box, "stepping": a.stepping, "alone_s": alone["seconds_per_decision"],
              "side_by_side_s": [r["seconds_per_decision"] for r in pair],
              "ratio": max(r["seconds_per_decision"] for r in pair) / alone["seconds_per_decision"],
              "alone_in_fft_pairs": alone["decision_in_fft_pairs"],
              "side_by_side_in_fft_pairs": [r["decision_in_fft_pairs"] for r in pair]}
    print(json.dumps(result) if a.json else "\n".join(f"{k:>26}: {v}" for k, v in result.items()))


if __name__ == "__main__":
    main()
