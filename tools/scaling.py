"""Cost of one solver step against grid size and against marker count, as printed tables.

Grid scaling uses the benchmark scene (jellymission.bench) from 128^2 to 1024^2; marker
scaling adds a rigid marker cloud of 1e2 to 1e5 points to the 512^2 scene. Both report the
step against the yardstick FFT pair of the same grid, timed in the same process.

    python tools/scaling.py [--threads 1] [--json]
"""

from __future__ import annotations

import argparse
import json

from jellymission.studies.bench import bench


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--threads", type=int, default=1, help="FFTW threads")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    grids = [bench(n, a.threads, steps=40 if n < 1024 else 15) for n in (128, 256, 512, 1024)]
    base = bench(512, a.threads, steps=30)
    clouds = [base] + [bench(512, a.threads, steps=30, extra_markers=m) for m in (100, 1000, 10000, 100000)]
    if a.json:
        print(json.dumps({"grid": grids, "markers": clouds}))
        return
    print("grid scaling (bench scene)")
    print(f"{'grid':>6} {'markers':>8} {'step ms':>9} {'fft pair ms':>12} {'ratio':>6} {'ns/cell-step':>13} {'s/period':>9}")
    for r in grids:
        print(f"{r['grid']:>6} {r['markers']:>8} {r['step_ms']:>9.3f} {r['fft_pair_ms']:>12.3f} "
              f"{r['ratio_step_to_fft_pair']:>6.2f} {r['ns_per_cell_step']:>13.1f} {r['seconds_per_period']:>9.2f}")
    print("\nmarker scaling (512^2 scene plus a rigid cloud)")
    print(f"{'extra':>7} {'markers':>8} {'step ms':>9} {'ratio':>6} {'us per 1k extra markers':>24}")
    for r in clouds:
        extra = r["markers"] - base["markers"]
        per_k = (r["step_ms"] - base["step_ms"]) * 1e3 / (extra / 1e3) if extra else float("nan")
        print(f"{extra:>7} {r['markers']:>8} {r['step_ms']:>9.3f} {r['ratio_step_to_fft_pair']:>6.2f} {per_k:>24.1f}")


if __name__ == "__main__":
    main()
