"""One decision with 1 and with 2 FFTW threads, alternating in one process (ratios survive a busy machine).

    python tools/threads.py [--mission missions/cave_exploration.yaml] [--decisions 10]

Both swimmers swim the same scene (`bench --decision`'s 1.6 box, or the mission's) with the same actions;
each decision is followed by a block of yardstick pairs. Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import jellymission.studies.bench as bench
from jellymission.swimmer.swimmer import Swimmer
from solvers import RigidBoundary


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mission", default=None)
    p.add_argument("--decisions", type=int, default=10)
    a = p.parse_args()
    bench.steady_allocator()
    one = bench.mission_swimmer(a.mission)[0] if a.mission else bench.decision_scene(1.6, "fast")
    two = Swimmer(one.bell.centre(), np.pi / 2, one.flow, threads=2,
                  rigids=[RigidBoundary(w.name, w.points) for w in one.sim.rigids])
    for swimmer in (one, two):
        for _ in range(2):
            swimmer.decide(0)
    pair = bench.yardstick(*one.sim.grid.shape)
    t1, t2, pair_ms = [], [], []
    for k in range(a.decisions):
        t0 = time.perf_counter()
        one.decide(k % 4)
        t_mid = time.perf_counter()
        two.decide(k % 4)
        t_end = time.perf_counter()
        t1.append(t_mid - t0)
        t2.append(t_end - t_mid)
        pair_ms += bench._interleaved_medians_ms([pair], 10, block=10)
    fft = float(np.median(pair_ms))
    print(json.dumps({"scene": a.mission or "bench --decision --box 1.6", "fft_pair_ms": fft,
                      "threads1_ms": 1e3 * float(np.median(t1)), "threads2_ms": 1e3 * float(np.median(t2)),
                      "threads1_fft_pairs": 1e3 * float(np.median(t1)) / fft,
                      "threads2_fft_pairs": 1e3 * float(np.median(t2)) / fft,
                      "ratio_2_to_1": float(np.median(np.array(t2) / np.array(t1)))}))


if __name__ == "__main__":
    main()
