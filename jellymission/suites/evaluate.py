"""`jellymission evaluate CONTROLLER...`, the one evaluator: every instance of a suite's chosen families
(missions/suites/navigation.yaml unless --suite names another; its single_obstacle family, the paper's
figure 8, unless --suite or --families say otherwise), each controller on each, as missions through the
one episode loop (Mission.swim: the loop `run` uses, without its outputs), then a summary per family and
controller. The settings are one declared model, `Evaluation`; the command's flags are made from it.

Each finished (family, seed, controller) run is kept at once in DIR/runs/ with a checksum sidecar
(rundir.write_verified), so a second call runs only what is missing (or damaged, or whose mission has
changed). A run under way checkpoints in DIR/unfinished/KEY/ every `output.checkpoint_every` periods (5),
as `run` does, and a second call continues it from there: a stopped evaluation loses minutes of an
hour-long exploration, not the hour. (On a Dask cluster the folder is the worker's: shared storage
makes the checkpoints follow the run, and without it a run moved to another worker begins afresh.)
A run ends as its mission ends: at contact only in a family whose template sets `limits.contact_ends`.

A long trip in the fluid is chaotic (a decision that flips sends the bell elsewhere), so one run is one
sample of it. `runs` K > 1 repeats every instance K times, repeat 0 as the suite draws it and the others
from starts moved and turned a little (mission/jitter.py), and each instance then counts by the median of
its repeats: its time (a failure at the family's limit), T_90, T_total, home time and pace; it is reached
when that median is within the limit, which is when most of its repeats reached. Every statistic below is
over instances, so repeats narrow the intervals without counting one cave as three.

The summary is made from whatever runs are there:

- success rate (navigate: arrived; explore: home with the whole boundary seen);
- mean time with every failure counted at the family's period limit; the median over successes with
  a 95% bootstrap interval;
- the paired difference against the baseline (`heading`): over the instances both reached, and over
  all instances both ran with failures at the limit, each with its 95% bootstrap interval;
- contacts: runs in which the bell came within 2 cells of a boundary (the log's gaps) and how many
  states it spent there; the path length;
- explore families: T_90 (90% of the boundary seen), T_total (all of it), home time, coverage, and the pace:
  each fluid run's home time over that of the instance's kinematic preview (the planner's own plan, swum by
  a point at the bell's speeds; made beside each run, a few seconds), per instance and its mean and worst.
  Runs recorded before the preview was kept with them are paced against the preview of the summarising code.

summary.md (one table per family), summary.json, runs.csv (one row per run) and one figure per family
(every controller's track on the same instance, the family's first seed all have run).
"""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

import numpy as np

from .. import controllers
from ..episode import CONTACT_CELLS
from ..errors import ConfigError
from ..files import write_csv, write_text
from ..mission.jitter import repeat
from ..mission.summary import passed_target
from ..rundir import check_out, hold, read_verified, write_verified
from ..runs import run_jobs
from ..stats import bootstrap, median_cell, paired, paired_cell, table
from ..swimmer.state import COL
from .schema import Suite, load_suite
from .settings import Evaluation


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", name)


def run_key(family: str, seed: int, controller: str, run: int = 0) -> str:
    """Repeat 0 keeps the key it had before repeats existed, so that old folders gain repeats beside it."""
    return f"{family}__{seed}__{_safe(controller)}" + (f"__run{run}" if run else "")


def _plain(document: dict) -> dict:
    return json.loads(json.dumps(document))


def swim_instance(job: tuple):
    """One controller on one instance: (controller name, spec, family, split, index, seed, repeat, mission
    dict, suite folder, checkpoint folder or None) -> (the run's record, the MissionRun with its episode's log)."""
    name, spec, family, split, index, seed, k, document, base_dir, checkpoints = job
    from ..mission import Mission

    started = time.perf_counter()
    mission = Mission.from_dict({**document, "policy": spec}, base_dir=base_dir)
    summary, run = mission.swim(checkpoints)
    log = run.log
    rows = np.array(log.rows)
    # a team's bells each count: a state in which any bell is within two cells of a wall is a contact state
    gaps = np.min([np.array(t.gaps, dtype=float) for t in log.tracks], axis=0) if log.gaps else np.zeros(0)
    h = mission.scene.flow.grid().h if mission.scene.flow is not None else float("nan")
    contact = int(np.sum(gaps <= CONTACT_CELLS * h)) if len(gaps) else 0
    # a team's bells within two cells of each other: the bell-bell contact states, as the walls' above
    between = int(np.sum(np.array(log.spacing) <= CONTACT_CELLS * h)) if log.spacing else None
    explore = mission.spec.kind == "explore"
    record = {
        "controller": name, "spec": spec, "family": family, "split": split, "index": index, "seed": seed,
        "run": k, "kind": mission.spec.kind, "status": summary["status"], "success": bool(summary["reached"]),
        "t_over_T": float(summary["t_over_T"]), "periods_limit": float(mission.spec.limits.periods),
        "path_length_d0": float(summary["path_length_d0"]),
        "min_bell_wall_gap_d0": summary.get("min_bell_wall_gap_d0"),
        "contact_states": contact, "contact": contact > 0, "contact_steps": summary.get("contact_steps"),
        "min_bell_spacing_d0": summary.get("min_bell_spacing_d0"), "bell_contact_states": between,
        "between_bells_steps": summary.get("between_bells_steps"),
        "contact_steps_per_bell": [b["contact_steps"] for b in summary["swimmers"]] if summary.get("swimmers") else None,
        "coverage": float(summary["coverage"]),
        "passed_target": summary["passed_target"],
        "t90_T": summary["coverage_T90"] if explore else None,
        "explored_at_T": summary["explored_at_T"] if explore else None,
        "home_T": float(summary["t_over_T"]) if explore and summary["status"] == "home" else None,
        "preview_home_T": preview_home(document, base_dir) if explore else None,
        "actions": summary.get("actions"),
        "message": summary.get("message"),
        "track": np.round(rows[:, [COL["centre_x"], COL["centre_y"]]], 6).tolist(),
        "bells": summary["bells"],
        "tracks": [np.round(np.array(t.rows)[:, [COL["centre_x"], COL["centre_y"]]], 6).tolist()
                   for t in log.tracks[1:]] or None,  # a team's other bells
        "seconds": time.perf_counter() - started, "wall_seconds": summary["wall_seconds"],
        "solver": {k: summary["solver"][k] for k in ("box", "grid", "resolution", "stepping", "coupling", "dt")}
        | {"contact": summary["solver"]["flow"]["contact"]}
        if summary.get("solver") else None,
        "mission": _plain(document),
    }
    return record, run


def preview_home(document: dict, base_dir) -> float | None:
    """When the kinematic preview of an explore mission is home (None where it is not)."""
    from ..mission import Mission

    summary, _ = Mission.from_dict({**document, "dynamics": "kinematic"}, base_dir=base_dir).swim()
    return float(summary["t_over_T"]) if summary["status"] == "home" else None


def run_instance(job: tuple) -> dict:
    """swim_instance's record alone: what a worker sends back."""
    return swim_instance(job)[0]


def read_run(path: Path) -> dict | None:
    data = read_verified(path)
    return None if data is None else json.loads(data)


def evaluate(specs: list[str], out: str | Path, settings: Evaluation = Evaluation(), progress=None) -> dict:
    """Run every controller on every chosen instance (keeping finished runs), then summarise."""
    out = check_out(Path(out))
    suite_path = settings.suite_path()
    if not Path(suite_path).is_file():
        raise ConfigError(f"--suite: no suite file {suite_path} (run from the repository's root, or name one)")
    suite = load_suite(suite_path)
    chosen = settings.chosen(suite)
    seeds = {family: settings.seeds(suite, family) for family in chosen}
    # a policy file named on the command line is relative to here, not to the suite file
    specs = ["+".join(str(Path(p).resolve()) if p.endswith(".pt") else p for p in spec.split("+")) for spec in specs]
    loaded = {spec: controllers.load(spec) for spec in specs}
    names = {spec: c.name for spec, c in loaded.items()}
    # a force15 policy feels through the sensor it was trained on: its missions measure that one
    sensors = {spec: c.sensor if getattr(c, "state_kind", None) == "force15" else None for spec, c in loaded.items()}
    with hold(out, "jellymission evaluate --suite " + " ".join([str(suite_path), settings.split, *specs])):
        (out / "runs").mkdir(parents=True, exist_ok=True)
        jobs, total = [], 0
        # instance by instance and repeat by repeat, every controller on each, so that a stopped evaluation
        # holds paired runs
        for family in chosen:
            for index, seed in enumerate(seeds[family]):
                for k in range(settings.runs):
                    plain = repeat(settings.mission(suite, family, seed), k, suite.base_dir)
                    for spec in specs:
                        document = plain if sensors[spec] is None else {
                            **plain, "swimmer": {**plain.get("swimmer", {}), "sensor": sensors[spec]}}
                        total += 1
                        key = run_key(family, seed, names[spec], k)
                        kept = read_run(out / "runs" / f"{key}.json")
                        if kept is not None and kept["mission"] == document and kept["spec"] == spec:
                            continue
                        jobs.append((names[spec], spec, family, settings.split, index, seed, k, document,
                                     str(suite.base_dir), str(out / "unfinished" / key)))
        def store(record: dict) -> None:
            key = run_key(record["family"], record["seed"], record["controller"], record["run"])
            write_verified(out / "runs" / f"{key}.json", json.dumps(record).encode())

        run_jobs(run_instance, jobs, store, settings.workers, settings.cluster, progress, done=total - len(jobs))
        try:
            (out / "unfinished").rmdir()  # every run finished and took its checkpoints away
        except OSError:
            pass
        wanted = {(family, seed, names[spec], k) for family in chosen for seed in seeds[family]
                  for spec in specs for k in range(settings.runs)}
        return summarise(out, suite, settings.baseline, wanted, ran=len(jobs))


def near_pass(record: dict) -> bool | None:
    """Whether a run passed its target (summary.json's passed_target); for runs recorded before the key was, from
    the track kept in the record. None for explore."""
    if record["kind"] != "navigate":
        return None
    if record.get("passed_target") is not None:
        return record["passed_target"]
    return passed_target(record["track"], record["mission"]["target"])


def _median(values) -> float | None:
    values = [v for v in values if v is not None]
    return float(np.median(values)) if values else None


def _median_of_repeats(values) -> float | None:
    """The median of one instance's repeats, a missing value (never happened) counting as later than any;
    None when the median is missing."""
    median = float(np.median([np.inf if v is None else v for v in values]))
    return None if np.isinf(median) else median


def instance(repeats: list[dict]) -> dict:
    """One instance of one controller from its repeats (a single run: that run's own numbers)."""
    capped = [r["t_over_T"] if r["success"] else r["periods_limit"] for r in repeats]
    paces = [None if r.get("home_T") is None else r["home_T"] / r["preview_home_T"]
             for r in repeats if r.get("preview_home_T")]
    return {"success": 2 * sum(r["success"] for r in repeats) > len(repeats), "capped_T": float(np.median(capped)),
            "path_length_d0": float(np.median([r["path_length_d0"] for r in repeats])),
            "path_length_success_d0": _median([r["path_length_d0"] for r in repeats if r["success"]]),
            "t90_T": _median_of_repeats([r.get("t90_T") for r in repeats]),
            "explored_at_T": _median_of_repeats([r.get("explored_at_T") for r in repeats]),
            "home_T": _median_of_repeats([r.get("home_T") for r in repeats]),
            "preview_home_T": repeats[0].get("preview_home_T"),
            "pace": _median_of_repeats(paces) if paces else None,
            "homes_T": [r.get("home_T") for r in repeats]}


def family_entry(runs: dict[int, list[dict]], base: dict[int, list[dict]] | None) -> dict:
    """The numbers of one controller on one family (each seed's repeats, repeat 0 first); `base`: the
    baseline's. Times, successes and paired differences are by instance (the median of its repeats);
    contacts, near passes and ends count every run."""
    rs = [r for repeats in runs.values() for r in repeats]
    one = {s: instance(repeats) for s, repeats in runs.items()}
    ok = np.array([i["capped_T"] for i in one.values() if i["success"]])
    capped = {s: i["capped_T"] for s, i in one.items()}
    entry = {
        "runs": len(one), "successes": len(ok), "success_rate": len(ok) / len(one),
        "repeats": max(len(repeats) for repeats in runs.values()),
        "repeat_runs": len(rs), "repeat_successes": int(sum(r["success"] for r in rs)),
        "time_capped_mean_T": float(np.mean(list(capped.values()))),
        "time_median_T": float(np.median(ok)) if len(ok) else None,
        "time_ci95_T": bootstrap(ok) if len(ok) else None,
        "contact_runs": int(sum(r["contact"] for r in rs)),
        "near_passes": int(sum(bool(near_pass(r)) for r in rs)),
        "contact_states": int(sum(r["contact_states"] for r in rs)),
        "path_length_median_d0": _median([i["path_length_d0"] for i in one.values()]),
        "path_length_median_success_d0": _median([i["path_length_success_d0"] for i in one.values() if i["success"]]),
        "min_gap_d0": min((r["min_bell_wall_gap_d0"] for r in rs if r["min_bell_wall_gap_d0"] is not None),
                          default=None),
        "ends": {e: sum(r["status"] == e for r in rs) for e in sorted({r["status"] for r in rs})},
        "seeds": sorted(runs),
    }
    if any(r.get("bells", 1) > 1 for r in rs):  # a team: how near its bells came to each other
        spacing = [r["min_bell_spacing_d0"] for r in rs if r.get("min_bell_spacing_d0") is not None]
        entry.update({"min_bell_spacing_d0": min(spacing) if spacing else None,
                      "bell_contact_runs": sum(bool(r.get("bell_contact_states")) for r in rs),
                      "bell_contact_states": sum(r.get("bell_contact_states") or 0 for r in rs),
                      "kept_spacing_runs": len(spacing)})
    if all(r.get("actions") for r in rs):  # A0..A3 applied, summed over the runs (the paper's figure 10)
        entry["actions"] = {a: sum(r["actions"][a] for r in rs) for a in rs[0]["actions"]}
    if rs[0]["kind"] == "explore":
        entry.update({"t90_median_T": _median([i["t90_T"] for i in one.values()]),
                      "t_total_median_T": _median([i["explored_at_T"] for i in one.values()]),
                      "home_median_T": _median([i["home_T"] for i in one.values()]),
                      "coverage_mean": float(np.mean([r["coverage"] for r in rs]))})
        pace = {s: i["pace"] for s, i in one.items() if i["pace"] is not None}
        entry.update({"preview_home_T": {s: i["preview_home_T"] for s, i in one.items()},
                      "home_T": {s: i["homes_T"] for s, i in one.items()},
                      "pace": pace, "pace_mean": float(np.mean(list(pace.values()))) if pace else None,
                      "pace_max": float(np.max(list(pace.values()))) if pace else None})
    if base is not None:
        base_one = {s: instance(repeats) for s, repeats in base.items()}
        both = [s for s in one if s in base_one and one[s]["success"] and base_one[s]["success"]]
        entry["paired"] = paired(capped, {s: i["capped_T"] for s, i in base_one.items()}, both)
        common = [s for s in one if s in base_one]
        entry["paired_capped"] = paired(capped, {s: base_one[s]["capped_T"] for s in common}, common)
    return entry


def summarise(out: str | Path, suite: Suite | None = None, baseline: str = "heading",
              wanted: set | None = None, ran: int | None = None) -> dict:
    """The summary of the runs in DIR/runs (those of `wanted` (family, seed, controller, repeat) keys, if given)."""
    out = Path(out)
    runs = [r for r in (read_run(p) for p in sorted((out / "runs").glob("*.json"))) if r is not None]
    if wanted is not None:
        runs = [r for r in runs if (r["family"], r["seed"], r["controller"], r.get("run", 0)) in wanted]
    if not runs:
        raise ConfigError(f"out: no runs in {out / 'runs'}")
    previews: dict[str, float | None] = {}
    for r in runs:  # runs recorded before their preview was kept: the summarising code's preview
        if r["kind"] == "explore" and "preview_home_T" not in r and suite is not None:
            key = json.dumps(r["mission"], sort_keys=True)
            if key not in previews:
                previews[key] = preview_home(r["mission"], suite.base_dir)
            r["preview_home_T"] = previews[key]
    by: dict[str, dict[str, dict[int, list[dict]]]] = {}
    for r in sorted(runs, key=lambda r: r.get("run", 0)):
        by.setdefault(r["family"], {}).setdefault(r["controller"], {}).setdefault(r["seed"], []).append(r)
    order = suite.families if suite is not None else []
    by = dict(sorted(by.items(), key=lambda kv: (order.index(kv[0]) if kv[0] in order else len(order), kv[0])))
    families = {}
    for family, controllers_ in by.items():
        base = controllers_.get(baseline)
        families[family] = {
            "kind": next(iter(next(iter(controllers_.values())).values()))[0]["kind"],
            "periods_limit": max(r["periods_limit"] for rs in controllers_.values() for repeats in rs.values()
                                 for r in repeats),
            "controllers": {name: family_entry(rs, base if name != baseline else None)
                            for name, rs in sorted(controllers_.items())}}
    first = runs[0]
    summary = {"suite": None if suite is None else suite.spec.name, "split": first["split"], "baseline": baseline,
               "families": families, "solver": first["solver"], "runs": len(runs), "ran_now": ran}
    write_text(out / "summary.json", json.dumps(summary, indent=1))
    write_text(out / "summary.md", markdown(summary))
    write_csv(out / "runs.csv", run_table(runs))
    for family in by:
        figure(out / f"trajectories_{family}.png", family, by[family], suite)
    return summary


def run_table(runs: list[dict]) -> dict[str, list]:
    runs = sorted(runs, key=lambda r: (r["family"], r["seed"], r["controller"], r.get("run", 0)))
    runs = [{"run": 0, **r} for r in runs]  # records made before repeats were repeat 0
    keys = ("family", "split", "index", "seed", "run", "controller", "status", "success", "t_over_T", "periods_limit",
            "path_length_d0", "min_bell_wall_gap_d0", "contact_states", "passed_target", "coverage", "t90_T", "explored_at_T",
            "home_T", "seconds")
    return {k: ["" if r.get(k) is None else r.get(k) for r in runs] for k in keys}


def markdown(summary: dict) -> str:
    base = summary["baseline"]
    parts = [f"# Suite {summary['suite']}, split {summary['split'].replace('_', '-')}\n"]
    for family, f in summary["families"].items():
        header = ["controller", "reached", f"mean t/T, failures at {f['periods_limit']:g}", "median t/T (95% CI)",
                  f"vs {base}, both reached (95% CI, n)", f"vs {base}, failures at the limit (95% CI, n)",
                  "contacts: runs, states", "near passes", "path / d0 (median)", "ends"]
        explore = f["kind"] == "explore"
        if explore:
            header[5:5] = ["T_90", "T_total", "home", "coverage", "home / preview's, mean (worst)"]
        team = any("min_bell_spacing_d0" in e for e in f["controllers"].values())
        if team:
            header.insert(len(header) - 2, "bells within 2 cells of each other: runs, states (least gap / d0)")
        rows = []
        for name, e in f["controllers"].items():
            reached = f"{e['successes']}/{e['runs']}"
            if e.get("repeats", 1) > 1:
                reached += f" ({e['repeat_successes']}/{e['repeat_runs']} runs)"
            row = [name, reached, f"{e['time_capped_mean_T']:.2f}",
                   median_cell(e["time_median_T"], e["time_ci95_T"]), paired_cell(e.get("paired")),
                   paired_cell(e.get("paired_capped")), f"{e['contact_runs']}, {e['contact_states']}",
                   "-" if explore else str(e["near_passes"]),
                   "-" if e["path_length_median_d0"] is None else f"{e['path_length_median_d0']:.1f}",
                   ", ".join(f"{k} {v}" for k, v in e["ends"].items())]
            if explore:
                def cell(v): return "-" if v is None else f"{v:.1f}"
                row[5:5] = [cell(e["t90_median_T"]), cell(e["t_total_median_T"]), cell(e["home_median_T"]),
                            f"{e['coverage_mean']:.2f}",
                            "-" if e["pace_mean"] is None else f"{e['pace_mean']:.2f} ({e['pace_max']:.2f})"]
            if team:
                # runs recorded before the gap between bells was kept say so
                known = e.get("kept_spacing_runs", 0)
                cell = "not recorded" if not known else (
                    f"{e['bell_contact_runs']}, {e['bell_contact_states']} ({e['min_bell_spacing_d0']:.3f})"
                    + ("" if known == e["repeat_runs"] else f"; {known} of {e['repeat_runs']} runs recorded it"))
                row.insert(len(row) - 2, cell)
            rows.append(row)
        repeats = max(e.get("repeats", 1) for e in f["controllers"].values())
        note = "" if repeats == 1 else (f"Each instance counts by the median of its {repeats} runs (repeat 0 as "
                                        "drawn, the others jittered); contacts, near passes and ends count every run.\n\n")
        parts.append(f"## {family}\n\n" + note + table(header, rows))
        if explore:
            parts.append(pace_table(f["controllers"]))
    return "\n".join(parts)


def pace_table(entries: dict[str, dict]) -> str:
    """Per instance of an explore family: the kinematic preview's home time (repeat 0's), and each
    controller's home time with its ratio to the preview's (with repeats: their medians, then every
    repeat's home time, '-' where it was not home)."""
    seeds = sorted({int(s) for e in entries.values() for s in e["seeds"]})
    previews = {}
    for e in entries.values():
        for s, v in e["preview_home_T"].items():
            previews.setdefault(int(s), v)
    rows = []
    for seed in seeds:
        row = [str(seed), "-" if previews.get(seed) is None else f"{previews[seed]:g}"]
        for e in entries.values():
            pace = {int(s): v for s, v in e["pace"].items()}
            homes = {int(s): v for s, v in e.get("home_T", {}).items()}.get(seed, [None])
            cell = "-"
            if seed in pace and len(homes) == 1:
                cell = f"{homes[0]:g} ({pace[seed]:.2f})"
            elif len(homes) > 1:
                median = _median_of_repeats(homes)
                cell = ("-" if median is None else f"{median:g}") + \
                    ("" if seed not in pace else f" ({pace[seed]:.2f})") + \
                    "; " + "/".join("-" if h is None else f"{h:g}" for h in homes)
            row.append(cell)
        rows.append(row)
    return table(["seed", "preview home", *(f"{name}: home (/ preview)" for name in entries)], rows)


def figure(path: Path, family: str, controllers_: dict[str, dict[int, dict]], suite: Suite | None) -> None:
    """Every controller's track on the family's first instance that all of them ran, over its world."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    common = set.intersection(*(set(rs) for rs in controllers_.values()))
    seed = min(common) if common else min(next(iter(controllers_.values())))
    some = next(repeats[0] for rs in controllers_.values() for s, repeats in rs.items() if s == seed)
    fig, ax = plt.subplots(figsize=(5, 5))
    try:
        from ..mission import Mission

        base_dir = suite.base_dir if suite is not None else "."
        scene = Mission.from_dict(some["mission"], base_dir=base_dir).scene
        for line in scene.world.boundary_lines:
            ax.plot(*np.asarray(line.coords).T, color="0.4", lw=1)
        xmin, ymin, xmax, ymax = scene.world.domain
        if scene.flow is not None:
            ox, oy = scene.origin
            ax.add_patch(plt.Rectangle((ox, oy), scene.flow.box, scene.flow.box, fill=False, ls=":", color="0.6"))
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)
        start, target = scene.start, scene.target
    except (ConfigError, OSError, ValueError):  # a world that cannot be rebuilt here (a moved cave file): the tracks alone
        start, target = np.array(some["track"][0]), None
    for name, rs in sorted(controllers_.items()):
        if seed not in rs:
            continue
        r = rs[seed][0]  # repeat 0: the instance as drawn
        track = np.array(r["track"])
        line, = ax.plot(track[:, 0], track[:, 1], "-", lw=1.2,
                        label=f"{name}: {r['status']} at {r['t_over_T']:.1f} T")
        for other in r.get("tracks") or ():  # a team's other bells, in the same colour, dashed
            other = np.array(other)
            ax.plot(other[:, 0], other[:, 1], "--", lw=1.0, color=line.get_color())
    ax.plot(*start, "ks", ms=5)
    if target is not None:
        ax.plot(*target, "k*", ms=10)
    ax.set_aspect("equal")
    ax.set_title(f"{family}, seed {seed}", fontsize=9)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
