"""The `fast` stepping preset against `reference` on d0/16: the checks of the stepping table.

Open water: A0 speed over 10 T, A1 and A2 turns over 4 T (within 1%). Beside a wall (the wall
study at Re = 10 and 100, d_w = 1, 1.5, 2, 3 d0): deflection after 10 T at d_w = 1 and 1.5
(within 3%) and the pressure-skin torque ratio of figure 7 at d_w = 1, 2, 3 (within 5%). Each
run is stored under OUT as it finishes, so a rerun resumes; the table goes to OUT/check.json
and stdout.

The reference wall study is the committed one (docs/wall-study, `jellymission wall-study` with
the reference preset; rerunning its cases gives the same bits), unless --rerun-reference.

    python tools/stepping_check.py [--out docs/stepping] [--workers 2] [--rerun-reference] [--dt DT] [--coupling C]
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

from jellymission.files import write_text
from jellymission.studies.swim import swim
from jellymission.studies.wall_study import run_study
from jellymission.swimmer.actions import Action
from jellymission.swimmer.stepping import PRESETS

PRESET_NAMES = ("reference", "fast")
SWIMS = ((Action.FORWARD, 10.0, "speed_d0_per_period"), (Action.RIGHT, 4.0, "heading_change_deg"),
         (Action.LEFT, 4.0, "heading_change_deg"))
RE, DW = (10.0, 100.0), (1.0, 1.5, 2.0, 3.0)
TOLERANCE = {"open water": 0.01, "deflection": 0.03, "torque ratio": 0.05}


def _swim(job: tuple[str, float | None, str | None, int, float, Path]) -> None:
    stepping, dt, coupling, action, periods, path = job
    if not path.exists():
        write_text(path, json.dumps(swim(Action(action), periods, stepping=stepping, dt=dt, coupling=coupling)))


def run(out: Path, workers: int, reference_study: Path | None, dt: float | None = None,
        coupling: str | None = None) -> list[dict]:
    """`dt` and `coupling` try another step or coupling for the fast preset without editing it."""
    out.mkdir(parents=True, exist_ok=True)
    fast_tag = "fast" + ("" if coupling is None else f"_{coupling}") + ("" if dt is None else f"_{dt:g}")
    tag = {"reference": "reference", "fast": fast_tag}
    steps = {"reference": None, "fast": dt}
    couplings = {"reference": None, "fast": coupling}
    jobs = [(s, steps[s], couplings[s], int(a), p, out / f"swim_{tag[s]}_A{int(a)}.json")
            for s in PRESET_NAMES for a, p, _ in SWIMS]
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
        list(pool.map(_swim, jobs))
    studies = {s: run_study(out / f"wall_{tag[s]}", reynolds=RE, distances=DW, periods=10.0, workers=workers,
                            stepping=s, dt=steps[s], coupling=couplings[s])
               for s in PRESET_NAMES if s != "reference" or reference_study is None}
    if reference_study is not None:
        studies["reference"] = json.loads((reference_study / "summary.json").read_text())
        flow = studies["reference"]["provenance"]["flow"]
        assert flow["resolution"] == 16 and flow.get("stepping", "reference") == "reference" and flow["dt"] is None

    rows = []

    def add(check: str, case: str, ref: float, fast: float) -> None:
        rel = (fast - ref) / abs(ref)
        rows.append({"check": check, "case": case, "reference": ref, "fast": fast, "relative": rel,
                     "tolerance": TOLERANCE[check], "passes": abs(rel) <= TOLERANCE[check]})

    for action, periods, key in SWIMS:
        ref, fast = (json.loads((out / f"swim_{tag[s]}_A{int(action)}.json").read_text())[key] for s in PRESET_NAMES)
        add("open water", f"A{int(action)} {periods:g} T, {key}", ref, fast)
    for re in RE:
        for dw in (1.0, 1.5):
            ref, fast = ({(r["re"], r["dw_d0"]): r["deflection_deg"] for r in studies[s]["fig2b"]}[(re, dw)]
                         for s in PRESET_NAMES)
            add("deflection", f"Re {re:g}, d_w {dw:g} d0, degrees after 10 T", ref, fast)
    for re in RE:
        for dw in (1.0, 2.0, 3.0):
            ref, fast = ({(r["re"], r["dw_d0"]): r["torque_over_free_force_d0"] for r in studies[s]["fig7"]
                          if r["sensor"] == "pressure_skin"}[(re, dw)] for s in PRESET_NAMES)
            add("torque ratio", f"Re {re:g}, d_w {dw:g} d0, pressure skin at t/T = 0.1", ref, fast)
    presets = {s: {str(k): list(v) for k, v in PRESETS[s].items()} for s in PRESET_NAMES}
    write_text(out / f"check_{tag['fast']}.json",
               json.dumps({"presets": presets, "fast_dt": dt, "fast_coupling": coupling, "rows": rows}, indent=1))
    return rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("docs/stepping"))
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--rerun-reference", action="store_true", help="rerun the reference wall study instead of reading it")
    p.add_argument("--dt", type=float, default=None, help="try this step for the fast preset instead of its own")
    p.add_argument("--coupling", default=None, help="try this coupling (implicit, predicted) for the fast preset")
    a = p.parse_args()
    rows = run(a.out, a.workers, None if a.rerun_reference else Path(__file__).parents[1] / "docs" / "wall-study", a.dt,
               a.coupling)
    print("| check | case | reference | fast | difference | tolerance |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        mark = "" if r["passes"] else " **fails**"
        print(f"| {r['check']} | {r['case']} | {r['reference']:.4g} | {r['fast']:.4g} | {100 * r['relative']:+.2f}%{mark} "
              f"| {100 * r['tolerance']:g}% |")


if __name__ == "__main__":
    main()
