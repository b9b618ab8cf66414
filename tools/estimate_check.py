"""`jellymission validate`'s CPU-time estimate against the CPU time of real runs.

    PYTHONPATH=. python tools/estimate_check.py [--out out/estimate-check] [--only NAME ...] [--fit]

Runs each case below (a shipped mission, its period limit cut to a few periods, some in another box)
with `jellymission run` as a child process, one at a time, and measures the child's CPU time (user +
sys, from getrusage of the children: the machine may be shared, so wall time would measure the
neighbours). Each case's record (the model's inputs from `mission_cost_terms`, the decisions swum, the
CPU seconds) is appended to OUT/runs.jsonl; the table (Markdown) compares each case's median CPU time
with `estimate_cpu_seconds`. With --fit, the model's coefficients are refitted on the records by least squares
and printed, to be copied into jellymission/studies/bench.py.

A navigate case whose bell arrives before its limit is compared with the estimate for the periods it
swam, which is what validate's figure becomes for a run that ends early.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]

# (name, mission file, overrides): a spread of lengths, boxes and marker counts
CASES = [
    ("quickstart-4T", "missions/quickstart.yaml", {"limits": {"periods": 4}}),
    ("quickstart-6T", "missions/quickstart.yaml", {"limits": {"periods": 6}}),
    ("quickstart-12T", "missions/quickstart.yaml", {"limits": {"periods": 12}}),
    ("quickstart-box0.8-8T", "missions/quickstart.yaml",
     {"limits": {"periods": 8}, "solver": {"box": 0.8}, "swimmer": {"start": [0.4, 0.15]},
      "world": {"obstacles": [{"circle": {"centre": [0.36, 0.5], "radius": 0.06}}]}, "target": [0.45, 0.7]}),
    ("quickstart-box3.2-4T", "missions/quickstart.yaml", {"limits": {"periods": 4}, "solver": {"box": 3.2}}),
    ("single_obstacle-6T", "missions/single_obstacle.yaml", {"limits": {"periods": 6}}),
    ("external_flow-8T", "missions/external_flow.yaml", {"limits": {"periods": 8}}),
    ("cave_loop-4T", "missions/cave_loop.yaml", {"limits": {"periods": 4}}),
    ("cave_loop-8T", "missions/cave_loop.yaml", {"limits": {"periods": 8}}),
    ("cave_exploration-3T", "missions/cave_exploration.yaml", {"limits": {"periods": 3}}),
    ("cave_exploration-6T", "missions/cave_exploration.yaml", {"limits": {"periods": 6}}),
    ("quickstart", "missions/quickstart.yaml", {}),
    ("single_obstacle", "missions/single_obstacle.yaml", {}),
    ("external_flow", "missions/external_flow.yaml", {}),
    ("kinematic-60T", "missions/cave_exploration_kinematic.yaml", {"limits": {"periods": 60}}),
    ("kinematic-full", "missions/cave_exploration_kinematic.yaml", {}),
]


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for key, value in over.items():
        out[key] = _merge(out.get(key) or {}, value) if isinstance(value, dict) else value
    return out


def case_file(folder: Path, name: str, mission: str, overrides: dict) -> Path:
    source = ROOT / mission
    document = _merge(yaml.safe_load(source.read_text()), overrides)
    document["name"] = name
    if document.get("world", {}).get("cave"):
        document["world"]["cave"] = str((source.parent / document["world"]["cave"]).resolve())
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def measure(path: Path, out: Path) -> dict:
    from jellymission.mission import Mission
    from jellymission.studies.bench import mission_cost_terms

    mission = Mission.from_yaml(path).validate()
    terms = mission_cost_terms(mission.scene)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "jellymission.cli", "run", str(path), "--out", str(out), "--no-progress",
                    "--force"], check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    summary = json.loads((out / "summary.json").read_text())
    return {**terms, "limit_periods": mission.spec.limits.periods, "periods": summary["t_over_T"],
            "decisions": summary["decisions"], "status": summary["status"], "cpu_seconds": cpu, "wall_seconds": wall}


def fit(records: list[dict]) -> dict:
    """Least squares on relative error (each run weighs alike, short or long): cpu = start + decisions x
    (steps x (cells x cell_ns + markers x marker_ns) 1e-9 + decision_s), kinematic runs sharing the start."""
    from jellymission.studies.bench import KINEMATIC_DECISION_S  # noqa: F401  (the constant being refitted)

    rows, y = [], []
    for r in records:
        d = r["decisions"]
        fluid = r["cells"] > 0
        rows.append([1.0, d * r["steps_per_decision"] * r["cells"] * 1e-9, d * r["steps_per_decision"] * r["markers"] * 1e-9,
                     d if fluid else 0.0, 0.0 if fluid else d])
        y.append(r["cpu_seconds"])
    a, y = np.array(rows), np.array(y)
    coef, *_ = np.linalg.lstsq(a / y[:, None], np.ones_like(y), rcond=None)
    return dict(zip(["START_S", "CELL_NS", "MARKER_NS", "DECISION_S", "KINEMATIC_DECISION_S"], coef.tolist()))


def table(records: list[dict]) -> str:
    from jellymission.studies.bench import estimate_cpu_seconds

    lines = ["| case | box (cells) | markers | periods | CPU measured (runs: range) | estimate | error |",
             "|---|---|---|---|---|---|---|"]
    for r in records:
        est = estimate_cpu_seconds(r["cells"], r["markers"], r["steps_per_decision"], r["periods"])
        cells = f"{r['grid'][0]} x {r['grid'][1]}" if r["cells"] else "kinematic"
        spread = f" ({r['runs']}: {r['cpu_range'][0]:.1f}-{r['cpu_range'][1]:.1f} s)" if r.get("runs", 1) > 1 else ""
        lines.append(f"| {r['case']} | {cells} | {r['markers']} | {r['periods']:g} | {r['cpu_seconds']:.1f} s{spread} "
                     f"| {est:.1f} s | {100 * (est / r['cpu_seconds'] - 1):+.0f}% |")
    return "\n".join(lines)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=ROOT / "out" / "estimate-check")
    p.add_argument("--only", nargs="*", default=None, help="case names to run (default all)")
    p.add_argument("--table", action="store_true", help="run nothing: print the table of OUT/runs.jsonl")
    p.add_argument("--fit", action="store_true", help="also refit the coefficients on OUT/runs.jsonl")
    a = p.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    log = a.out / "runs.jsonl"
    if not a.table:
        with tempfile.TemporaryDirectory() as tmp:
            for name, mission, overrides in CASES:
                if a.only is not None and name not in a.only:
                    continue
                record = {"case": name, **measure(case_file(Path(tmp), name, mission, overrides), a.out / name)}
                with log.open("a") as fh:
                    fh.write(json.dumps(record) + "\n")
                print(json.dumps(record), flush=True)
    runs: dict[str, list[dict]] = {}
    for line in log.read_text().splitlines():
        r = json.loads(line)
        runs.setdefault(r["case"], []).append(r)
    # a case run more than once: the median CPU time (a shared machine moves it by a fifth either way)
    records = [{**rs[-1], "cpu_seconds": float(np.median([r["cpu_seconds"] for r in rs])),
                "cpu_range": [min(r["cpu_seconds"] for r in rs), max(r["cpu_seconds"] for r in rs)], "runs": len(rs)}
               for rs in runs.values()]
    print(table(records))
    if a.fit:
        print(json.dumps(fit(records), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
