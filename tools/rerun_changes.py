"""What a rerun changed: the runs of one suite folder set against the same runs in another.

    python tools/rerun_changes.py docs/suite-runs/test-1 docs/suite-runs/test-2 [--controllers heading mpc]

For every (family, seed, controller) run in NEW that OLD holds too, one markdown row: OLD's and NEW's end,
time, closest bell-wall gap and contact states, NEW's contact steps (time steps in which the walls'
repulsion pushed the bell, where NEW's records have them) and whether the track repeated bit for bit.
Rows whose record is the same file in both folders (carried over, not rerun) are counted, not listed.
Then, per family and controller, the count of runs that changed their end or time.
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

from jellymission.suites.evaluate import read_run


def records(folder: Path) -> dict[str, dict]:
    """The folder's run records by key, read as `evaluate` reads them (a damaged one is left out)."""
    runs = {p.stem: read_run(p) for p in sorted((folder / "runs").glob("*.json"))}
    return {k: r for k, r in runs.items() if r is not None}


def gap(record: dict) -> str:
    g = record["min_bell_wall_gap_d0"]
    return "-" if g is None else f"{g:.3f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--controllers", nargs="*", default=None)
    args = ap.parse_args()
    old, new = records(args.old), records(args.new)
    carried, rows, changed, rerun = 0, [], Counter(), Counter()
    for key, n in new.items():
        o = old.get(key)
        if o is None or (args.controllers and n["controller"] not in args.controllers):
            continue
        if o == n:
            carried += 1
            continue
        same = o["track"] == n["track"]
        k = (n["family"], n["controller"])
        rerun[k] += 1
        changed[k] += (o["status"], o["t_over_T"]) != (n["status"], n["t_over_T"])
        rows.append(f"| {n['family']} | {n['seed']} | {n['controller']} | {o['status']} {o['t_over_T']:g} | "
                    f"{n['status']} {n['t_over_T']:g} | {gap(o)} | {gap(n)} | {o['contact_states']} | "
                    f"{n['contact_states']} | {n.get('contact_steps', '-')} | {'yes' if same else 'no'} |")
    print("| family | seed | controller | old end, T | new end, T | old gap d0 | new gap d0 | old contact states "
          "| new contact states | contact steps | same track |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    print(f"\n{carried} runs carried over unchanged (not rerun).\n")
    print("| family | controller | rerun | end or time changed |\n|---|---|---|---|")
    for k in sorted(rerun):
        print(f"| {k[0]} | {k[1]} | {rerun[k]} | {changed[k]} |")


if __name__ == "__main__":
    main()
