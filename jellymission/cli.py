"""The `jellymission` command line (DESIGN section 7). Bad input exits 2 with one line naming the field."""

from __future__ import annotations

import argparse
import json
import sys

from solvers import SolverInputError


def _bench(args: argparse.Namespace) -> int:
    from .bench import bench

    result = bench(args.grid, threads=args.threads, steps=args.steps)
    if args.json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key:>24}: {value:.4g}" if isinstance(value, float) else f"{key:>24}: {value}")
    return 0


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="jellymission", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    b = sub.add_parser("bench", help="solver throughput against the yardstick FFT pair")
    b.add_argument("--grid", type=int, default=512, help="grid points per side (power of two)")
    b.add_argument("--threads", type=int, default=1, help="FFTW threads (the solver's default is 1)")
    b.add_argument("--steps", type=int, default=60, help="timed steps (the median is reported)")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.set_defaults(func=_bench)
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return args.func(args)
    except SolverInputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
