"""A decision's cost against another commit's, in one process: decisions alternate between the two
codes, so a slow spell of a shared machine falls on both and their ratio survives it.

    python tools/decision_against.py a1102b0 [--mission missions/cave_exploration.yaml] [--decisions 12]
    python tools/decision_against.py a1102b0 --threads 2   # this code with 2 FFTW threads against REV with 1

The other commit's `solvers` and `jellymission` are exported with `git archive` into a temporary folder
and imported as `base_solvers` and `base_jellymission` (their imports renamed). Both swim the bench
scene of `bench --decision` (or the mission's scene) with the same actions; the tool says whether
the two gave the same bits, and prints the medians and the median of the per-decision ratios.
"""

from __future__ import annotations

import argparse
import importlib
import json
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def export(rev: str, into: Path) -> None:
    """REV's two packages under new names in `into`, every absolute import of them renamed."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "solvers", "jellymission"],
                             check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    for old, new in (("solvers", "base_solvers"), ("jellymission", "base_jellymission")):
        (into / old).rename(into / new)
    pattern = re.compile(r"\b(from|import) (solvers|jellymission)\b")
    for path in into.rglob("*.py"):
        text = path.read_text()
        path.write_text(pattern.sub(lambda m: f"{m.group(1)} base_{m.group(2)}", text))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("rev", help="the commit to measure against (a1102b0, say)")
    p.add_argument("--mission", default=None, help="a mission file: its scene instead of the bench's 1.6 box")
    p.add_argument("--decisions", type=int, default=12)
    p.add_argument("--threads", type=int, default=1, help="FFTW threads of this code's solver (REV keeps 1)")
    a = p.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="against-"))
    export(a.rev, tmp)
    sys.path.insert(0, str(tmp))
    old_bench = importlib.import_module("base_jellymission.studies.bench")
    import jellymission.studies.bench as new_bench
    from jellymission.swimmer.actions import Action

    new_bench.steady_allocator()
    if a.mission:
        old = old_bench.mission_swimmer(a.mission)[0]
        new = new_bench.mission_swimmer(a.mission)[0]
    else:
        old = old_bench.decision_scene(1.6, "fast")
        new = new_bench.decision_scene(1.6, "fast")
    if a.threads != 1:  # the same scene with more FFTW threads
        from jellymission.swimmer.swimmer import Swimmer
        new = Swimmer(new.bell.centre(), np.pi / 2, new.flow, rigids=new.sim.rigids, threads=a.threads)
    same = True
    for _ in range(2):
        same &= np.array_equal(old.decide(Action.FORWARD).as_row(), new.decide(Action.FORWARD).as_row())
    pair = new_bench.yardstick(*new.sim.grid.shape)
    t_old, t_new, pair_ms = [], [], []
    for k in range(a.decisions):
        action = k % 4
        t0 = time.perf_counter()
        r_old = old.decide(action)
        t1 = time.perf_counter()
        r_new = new.decide(action)
        t2 = time.perf_counter()
        t_old.append(t1 - t0)
        t_new.append(t2 - t1)
        same &= np.array_equal(r_old.as_row(), r_new.as_row())
        pair_ms += new_bench._interleaved_medians_ms([pair], 10, block=10)
    same &= np.array_equal(old.sim.u, new.sim.u) and np.array_equal(old.bell.points, new.bell.points)
    fft = float(np.median(pair_ms))
    out = {"against": a.rev, "scene": a.mission or "bench --decision --box 1.6", "grid": list(new.sim.grid.shape),
           "threads": a.threads, "decisions": a.decisions, "bit_identical": bool(same), "fft_pair_ms": fft,
           "old_ms": 1e3 * float(np.median(t_old)), "new_ms": 1e3 * float(np.median(t_new)),
           "old_fft_pairs": 1e3 * float(np.median(t_old)) / fft, "new_fft_pairs": 1e3 * float(np.median(t_new)) / fft,
           "ratio_new_to_old": float(np.median(np.array(t_new) / np.array(t_old)))}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
