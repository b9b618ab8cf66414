"""Rerun the shipped missions and rewrite what the docs show of them.

    python tools/shipped_missions.py [--only NAME ...] [--runs K] [--workers N] [--out DIR]
    python tools/shipped_missions.py --check        # exit 1 if README.md or docs/results.md is not current

For each mission file in missions/ (or those named by --only), K runs: run 0 from the file's own start
and heading (what `jellymission run missions/NAME.yaml` repeats), runs 1..K-1 from a start moved by up
to 0.05 d0 and a heading turned by up to 2 degrees, drawn from `np.random.default_rng(k)` (the library's
jitter, jellymission/mission/jitter.py, as `jellymission evaluate --runs` repeats). A long
mission is chaotic (a decision that flips sends the track elsewhere), so one run is one sample; with
K > 1 the tables give the median and range of the K runs.

It writes docs/missions/NAME.summary.json and NAME.png (run 0's summary and map), NAME.runs.json (every
run's numbers, the commit, the command and the machine), then the shipped-missions table of README.md
and docs/results.md (between their `shipped-missions` markers) from every NAME.runs.json. A mission
this tool has not run yet is shown from its committed summary, with the commit that committed it.
Outputs of the runs go to DIR/NAME/run-K (default out/shipped), which the tool replaces.

With --policy P the runs swim controller P in place of the mission's own, from the same K starts (so
that they pair with the mission's runs), and only NAME.P.runs.json is written: the tables show what
the mission files say.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

import yaml

from jellymission.mission.jitter import JITTER_D0, JITTER_DEG, jittered

ROOT = Path(__file__).resolve().parents[1]
MISSIONS = ROOT / "missions"
DOCS = ROOT / "docs" / "missions"
TABLES = {"README.md": "short", "docs/results.md": "full"}
BEGIN, END = "<!-- shipped-missions: begin", "<!-- shipped-missions: end -->"
# What each shipped mission shows, for the tables; a mission not named here shows its file's first line.
SHOWS = {
    "quickstart": "past one obstacle to a target 8 d0 away",
    "single_obstacle": "the paper's figure 8: a target straight behind a cylinder 3 d0 across",
    "external_flow": "the paper's figure 11: a seeded field of unknown obstacles, target 15 d0 away",
    "cave_exploration": "the paper's figure 13: explore the fork cave and come home",
    "cave_exploration_kinematic": "the same as a kinematic preview (no fluid)",
    "cave_loop": "explore the loop cave (a corridor round a pillar) and come home",
    "cave_team": "three bells in one fluid explore the fork cave together and come home",
    "cave_team_kinematic": "the same as a kinematic preview (no fluid)",
}
KEPT = ("status", "reached", "t_over_T", "explored_at_T", "coverage_T90", "coverage", "returned_home", "path_length_d0",
        "min_wall_distance_d0", "min_bell_wall_gap_d0", "contact_steps", "min_bell_spacing_d0", "wall_seconds")


def git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()


def commit() -> str:
    """The commit the code ran at, with `+changes` when the package, solver or missions differ from it."""
    changed = git("status", "--porcelain", "--", "jellymission", "solvers", "missions")
    return git("rev-parse", "--short", "HEAD") + ("+changes" if changed else "")


def run_one(item: tuple[str, int, str, str | None]) -> dict:
    """Run k of mission `name` into OUT/NAME/run-K, and its record (a job for a process pool); `policy`
    replaces the mission's controller."""
    from jellymission.mission import Mission

    name, k, out, policy = item
    path = MISSIONS / f"{name}.yaml"
    document = yaml.safe_load(path.read_text())
    if policy is not None:
        document["policy"] = policy
    shipped = Mission.from_yaml(path)
    folder = Path(out) / name / f"run-{k}"
    shutil.rmtree(folder, ignore_errors=True)  # this tool's own scratch folder
    mission = Mission.from_dict(jittered(document, shipped.scene.starts, [b.heading for b in shipped.spec.bells], k),
                                base_dir=path.parent)
    cpu, wall = time.process_time(), time.perf_counter()
    summary = mission.run(out=folder, progress=False)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    team = mission.spec.swimmers is not None
    record = {"run": k, "start": [[float(v) for v in s] for s in mission.scene.starts] if team
              else [float(v) for v in mission.scene.start],
              "heading": [b.heading for b in mission.spec.bells] if team else float(mission.spec.swimmer.heading),
              **{key: summary.get(key) for key in KEPT}, "cpu_seconds": cpu}
    print(f"{name} run {k}: {outcome(record)} ({cpu:.0f} s CPU, {wall:.0f} s wall)", flush=True)
    return record


def run_mission(name: str, runs: int, out: Path, workers: int = 1, policy: str | None = None) -> dict:
    from jellymission.runs import run_jobs

    made_at = commit()  # the code the runs start from, whatever changes while they go
    records = []
    run_jobs(run_one, [(name, k, str(out), policy) for k in range(runs)], records.append, workers=workers)
    records.sort(key=lambda r: r["run"])
    DOCS.mkdir(parents=True, exist_ok=True)
    if policy is None:
        shutil.copyfile(out / name / "run-0" / "summary.json", DOCS / f"{name}.summary.json")
        if (out / name / "run-0" / "map.png").exists():
            shutil.copyfile(out / name / "run-0" / "map.png", DOCS / f"{name}.png")
    command = "python tools/shipped_missions.py --only " + name + (f" --runs {runs}" if runs > 1 else "")
    command += (f" --workers {workers}" if workers > 1 else "") + (f" --policy {policy}" if policy else "")
    entry = {"mission": name, "commit": made_at, "command": command,
             "date": datetime.now(timezone.utc).strftime("%Y-%m-%d"),
             "machine": f"{platform.machine()}, {os.cpu_count()} cores",
             "jitter": {"start_d0": JITTER_D0, "heading_deg": JITTER_DEG, "seed": "numpy default_rng(run)"},
             "runs": records}
    entry["policy"] = policy or yaml.safe_load((MISSIONS / f"{name}.yaml").read_text()).get("policy", "mpc")
    (DOCS / (f"{name}.runs.json" if policy is None else f"{name}.{policy}.runs.json")).write_text(
        json.dumps(entry, indent=1) + "\n")
    return entry


def committed(name: str) -> dict | None:
    """The record of a mission this tool has not run, from its committed summary.json."""
    path = DOCS / f"{name}.summary.json"
    if not path.exists():
        return None
    summary = json.loads(path.read_text())
    made = git("log", "-1", "--format=%h", "--", str(path.relative_to(ROOT))) or "uncommitted"
    return {"mission": name, "commit": f"committed in {made}", "command": f"jellymission run missions/{name}.yaml",
            "runs": [{"run": 0, **{key: summary.get(key) for key in KEPT}, "cpu_seconds": None}]}


def outcome(run: dict) -> str:
    if run["status"] == "home":
        seen = f"all seen at {run['explored_at_T']:g} T, " if run["explored_at_T"] is not None else ""
        return f"{seen}home at {run['t_over_T']:g} T"
    return f"{run['status']} at {run['t_over_T']:g} T"


def spread(lengths: list[float]) -> str:
    """Run 0's path length in d0, and the range of all runs'."""
    text = f"{lengths[0]:.1f} d0"
    return text if len(lengths) == 1 else f"{text} ({min(lengths):.1f}-{max(lengths):.1f})"


def result(entry: dict) -> str:
    runs = entry["runs"]
    if not runs:
        return "no run committed"
    text = outcome(runs[0])
    if len(runs) > 1:
        times = [r["t_over_T"] for r in runs if r["status"] == runs[0]["status"]]
        others = [f"{r['status']} at {r['t_over_T']:g} T" for r in runs if r["status"] != runs[0]["status"]]
        text += (f"; {len(runs)} runs: {len(times)} {runs[0]['status']}, median {statistics.median(times):g} T, "
                 f"range {min(times):g}-{max(times):g}" + "".join(f"; {o}" for o in others))
    return text


def cpu(entry: dict) -> str:
    seconds = [r["cpu_seconds"] for r in entry["runs"] if r["cpu_seconds"] is not None]
    if not seconds:
        return "-"
    median = statistics.median(seconds)
    return f"{median:.0f} s" if median < 600 else f"{median / 60:.0f} min"


def gap(entry: dict) -> str:
    gaps = [r["min_bell_wall_gap_d0"] for r in entry["runs"] if r.get("min_bell_wall_gap_d0") is not None]
    return f"{min(gaps):.2f} d0" if gaps else "-"


def table(entries: list[dict], form: str) -> str:
    if form == "short":
        lines = ["| mission | what it shows | result | made at, by |", "|---|---|---|---|"]
        for e in entries:
            by = "the tool" if e["command"].startswith("python tools/") else f"`{e['command'].split(' missions/')[0]}`"
            made = "-" if not e["runs"] else f"{e['commit']}, {by}"
            lines.append(f"| `{e['mission']}` | {shows(e['mission'])} | {result(e)} | {made} |")
    else:
        lines = ["| mission | result | path | closest bell-wall gap | CPU per run | made at | command |",
                 "|---|---|---|---|---|---|---|"]
        for e in entries:
            path = spread([r["path_length_d0"] for r in e["runs"]]) if e["runs"] else "-"
            lines.append(f"| `{e['mission']}` | {result(e)} | {path} | {gap(e)} | {cpu(e)} | {e['commit']} "
                         f"| `{e['command']}` |")
    return "\n".join(lines)


def shows(name: str) -> str:
    if name in SHOWS:
        return SHOWS[name]
    first = (MISSIONS / f"{name}.yaml").read_text().splitlines()[0]
    return first.split(":", 1)[-1].strip()


def entries() -> list[dict]:
    names = sorted((p.stem for p in MISSIONS.glob("*.yaml")), key=lambda n: (list(SHOWS).index(n) if n in SHOWS
                                                                             else len(SHOWS), n))
    found = []
    for name in names:
        record = DOCS / f"{name}.runs.json"
        entry = json.loads(record.read_text()) if record.exists() else committed(name)
        found.append(entry or {"mission": name, "commit": "-", "command": f"jellymission run missions/{name}.yaml",
                               "runs": []})
    return found


def rewrite(text: str, body: str, where: str) -> str:
    begin, end = text.find(BEGIN), text.find(END)
    if begin < 0 or end < begin:
        sys.exit(f"error: {where} has no '{BEGIN} ... -->' and '{END}' markers")
    head = text.index("-->", begin) + 3
    return text[:head] + "\n" + body + "\n" + text[end:]


def mismatched(entries: list[dict]) -> list[str]:
    """The missions whose record was made with a controller other than the one their file names: a table
    would show another controller's runs as the mission's."""
    wrong = []
    for e in entries:
        path = MISSIONS / f"{e['mission']}.yaml"
        if "policy" in e and path.exists():
            policy = yaml.safe_load(path.read_text()).get("policy", "mpc")
            if e["policy"] != policy:
                wrong.append(f"docs/missions/{e['mission']}.runs.json swam {e['policy']}, "
                             f"missions/{e['mission']}.yaml names {policy}")
    return wrong


def tables(check: bool) -> int:
    made = entries()
    wrong = mismatched(made)
    if wrong:
        print("error: " + "; ".join(wrong), file=sys.stderr)
        return 1
    stale = []
    for name, form in TABLES.items():
        path = ROOT / name
        text = path.read_text()
        new = rewrite(text, table(made, form), name)
        if new != text:
            stale.append(name)
            if not check:
                path.write_text(new)
    if check and stale:
        print(f"stale shipped-missions table in {', '.join(stale)}: run python tools/shipped_missions.py --tables",
              file=sys.stderr)
        return 1
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--only", nargs="+", metavar="NAME", help="missions to rerun (default: every file in missions/)")
    p.add_argument("--runs", type=int, default=1, help="runs per mission; run 0 as written, the others jittered")
    p.add_argument("--workers", type=int, default=1, help="runs at once, each in its own process (bits as one by one)")
    p.add_argument("--out", type=Path, default=ROOT / "out" / "shipped", help="where the runs' outputs go")
    p.add_argument("--policy", help="swim this controller instead of the mission's (records only, no tables)")
    p.add_argument("--tables", action="store_true", help="only rewrite the tables from the committed records")
    p.add_argument("--check", action="store_true", help="exit 1 if a table is not what the records give")
    args = p.parse_args(argv)
    if args.runs < 1:
        p.error("--runs must be at least 1")
    if not (args.check or args.tables):
        names = args.only or [path.stem for path in sorted(MISSIONS.glob("*.yaml"))]
        for name in names:
            if not (MISSIONS / f"{name}.yaml").exists():
                p.error(f"--only: no mission missions/{name}.yaml")
        for name in names:
            run_mission(name, args.runs, args.out, args.workers, args.policy)
        if args.policy:
            return 0
    return tables(args.check)


if __name__ == "__main__":
    sys.exit(main())
