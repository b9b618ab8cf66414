"""The single-obstacle evaluation (the paper's figure 8) of controllers on seeded layouts, on the real solver.

Layout k has seed FIRST_SEED + k = 1000 + k (campaigns draw from (campaign seed, episode index) and
the heading rule was tuned on seeds 10000-10003, so evaluation meets neither). It puts a cylinder
between the start and the target, as missions/single_obstacle.yaml does, with everything jittered: start (0.8 +- 0.1, 0.25), heading 90 +- 10 degrees, cylinder
centre (0.8 +- 0.1, 0.72 +- 0.05) of radius 1 to 1.5 d0, target (0.8 +- 0.15, 1.25), in the 1.6 box.
The target is known and the A* pilot of planning.Navigator (sensing range 4 d0, replanned every
decision) gives the point the controller steers to, as in the paper. A run succeeds when the
navigator declares arrival (within 1 d0 of the target) before the period limit; it fails at the
limit, at contact with the cylinder (the bell within 2 cells), or at the box edge.

Each finished (controller, layout) run is written at once to DIR/runs/ (atomically, with a checksum),
so an interrupted evaluation resumes where it stopped and a damaged run file is run again; the summary
is made from whatever runs are there, with one compact table of them (runs.csv) beside it.
Time to target is summarised over successful runs (median, 95% bootstrap interval), and over all
runs as a mean with each failure counted at the period limit; the paired difference against the
baseline is over the layouts both reached.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .. import controllers, seeds
from ..episode import Episode, bell_in
from ..errors import ConfigError
from ..files import write_csv, write_text
from ..geometry import World, circle
from ..planning.navigator import Navigator
from ..rundir import check_out, hold, read_verified, write_verified
from ..runs import flow_provenance, run_jobs
from ..scales import D0, PERIOD
from ..stats import bootstrap, median_cell, paired, paired_cell, table
from ..swimmer.state import COL
from ..swimmer.swimmer import FlowParameters

FIRST_SEED = seeds.TEST.start


@dataclass(frozen=True)
class Layout:
    seed: int
    start: tuple[float, float]
    heading_deg: float
    centre: tuple[float, float]
    radius: float
    target: tuple[float, float]

    def world(self, box: float) -> World:
        return World(domain=(0.0, 0.0, box, box), obstacles=[circle(self.centre, self.radius)],
                     start=self.start, target=self.target, source=f"layout {self.seed}")


def layout(seed: int) -> Layout:
    rng = np.random.default_rng(seed)
    start = (0.8 + rng.uniform(-0.1, 0.1), 0.25)
    heading = 90.0 + rng.uniform(-10, 10)
    centre = (0.8 + rng.uniform(-0.1, 0.1), 0.72 + rng.uniform(-0.05, 0.05))
    radius = rng.uniform(1.0, 1.5) * D0
    target = (0.8 + rng.uniform(-0.15, 0.15), 1.25)
    return Layout(seed, tuple(map(float, start)), float(heading), tuple(map(float, centre)), float(radius),
                  tuple(map(float, target)))


def _key(name: str, seed: int) -> str:
    return f"{name}__{seed}"


def run_one(job: tuple[str, str, dict, dict, float]) -> dict:
    """One controller on one layout: (name, spec, layout, flow fields, period limit) -> the run's record."""
    name, spec, layout_fields, flow_fields, periods = job
    lay = Layout(**{k: tuple(v) if isinstance(v, list) else v for k, v in layout_fields.items()})
    flow = FlowParameters(**flow_fields)
    world = lay.world(flow.box)
    start, target = np.array(lay.start), np.array(lay.target)
    body, watch = bell_in(world, start, np.radians(lay.heading_deg), flow)
    episode = Episode(body, controllers.load(spec), Navigator(world, start, target), watch=watch, periods=periods)
    started = time.perf_counter()
    end = episode.start().run()
    log = episode.log
    rows = np.array(log.rows)
    return {"name": name, "spec": spec, "layout": asdict(lay), "end": end, "success": end == "arrived",
            "t_over_T": float(rows[-1, COL["time"]] / PERIOD), "closest_d0": float(min(log.gaps) / D0),
            "rows": rows.tolist(), "pilots": np.array(log.pilots[:len(rows) - 1]).tolist(),
            "seconds": time.perf_counter() - started, "periods_limit": periods, **flow_provenance(flow)}


def evaluate(specs: list[str], out: str | Path, layouts: int = 10, periods: float = 60.0, resolution: int = 16,
             first_seed: int = FIRST_SEED, workers: int | None = None, cluster: str | None = None,
             baseline: str = "baseline12", progress=None) -> dict:
    """Run every controller on every layout (skipping runs already in DIR/runs), then summarise all runs there."""
    if layouts < 1:
        raise ConfigError(f"layouts: must be at least 1, got {layouts}")
    out = check_out(Path(out))
    flow = FlowParameters(resolution=resolution, box=1.6, stepping="fast")
    names = {}
    for spec in specs:
        controller = controllers.load(spec)  # a bad file or name fails here, before any run
        names[spec] = controller.name
    with hold(out, "jellymission evaluate " + " ".join(specs)):
        (out / "runs").mkdir(parents=True, exist_ok=True)
        lays = [layout(first_seed + k) for k in range(layouts)]
        # layout by layout, every controller on each, so an evaluation stopped half way holds paired runs
        jobs = [(names[s], s, asdict(l), asdict(flow), float(periods)) for l in lays for s in specs
                if _read_run(out / "runs" / f"{_key(names[s], l.seed)}.json") is None]
        def store(result: dict) -> None:
            path = out / "runs" / f"{_key(result['name'], result['layout']['seed'])}.json"
            write_verified(path, json.dumps(result).encode())

        run_jobs(run_one, jobs, store, workers or 1, cluster, progress, done=len(specs) * len(lays) - len(jobs))
        return summarise(out, baseline)


def _read_run(path: Path) -> dict | None:
    """A stored run, or None where there is none or it is damaged (its sidecar checksum fails)."""
    data = read_verified(path)
    return None if data is None else json.loads(data)


def summarise(out: str | Path, baseline: str = "baseline12") -> dict:
    """Per controller: success, time to target, closest approach, paired difference against the baseline;
    with the action histograms and one trajectory figure per controller."""
    out = Path(out)
    runs = [r for r in (_read_run(p) for p in sorted((out / "runs").glob("*.json"))) if r is not None]
    if not runs:
        raise ConfigError(f"out: no runs in {out / 'runs'}")
    by_name: dict[str, dict[int, dict]] = {}
    for r in runs:
        by_name.setdefault(r["name"], {})[r["layout"]["seed"]] = r
    entries = {}
    for name, rs in sorted(by_name.items()):
        ok = np.array([r["t_over_T"] for r in rs.values() if r["success"]])
        applied = np.zeros(4, int)
        decided = np.zeros(4, int)
        for r in rs.values():
            rows = np.array(r["rows"])[1:]
            applied += np.bincount(rows[:, COL["action"]].astype(int), minlength=4)
            decided += np.bincount(rows[rows[:, COL["quarter"]] == 0, COL["chosen"]].astype(int), minlength=4)
        entry = {"runs": len(rs), "successes": int(len(ok)), "success_rate": len(ok) / len(rs),
                 "time_median_T": float(np.median(ok)) if len(ok) else None,
                 "time_ci95_T": bootstrap(ok) if len(ok) else None,
                 # one number for success and speed together: a failure costs the whole limit
                 "time_capped_mean_T": float(np.mean([r["t_over_T"] if r["success"] else r["periods_limit"]
                                                      for r in rs.values()])),
                 "closest_median_d0": float(np.median([r["closest_d0"] for r in rs.values()])),
                 "closest_min_d0": float(min(r["closest_d0"] for r in rs.values())),
                 "ends": {e: sum(r["end"] == e for r in rs.values()) for e in sorted({r["end"] for r in rs.values()})},
                 "applied_actions": applied.tolist(), "quarter0_choices": decided.tolist()}
        if baseline in by_name and name != baseline:
            both = [s for s in rs if s in by_name[baseline] and rs[s]["success"] and by_name[baseline][s]["success"]]
            entry["paired_vs_" + baseline] = paired({s: rs[s]["t_over_T"] for s in both},
                                                    {s: by_name[baseline][s]["t_over_T"] for s in both}, both)
        entries[name] = entry
    summary = {"controllers": entries, "layouts": sorted({r["layout"]["seed"] for r in runs}),
               "stepping": {k: runs[0][k] for k in ("stepping", "coupling", "dt", "grid")},
               "periods_limit": runs[0]["periods_limit"]}
    write_text(out / "summary.json", json.dumps(summary, indent=1))
    write_text(out / "summary.md", markdown(summary, baseline))
    write_csv(out / "runs.csv", run_table(runs))
    _figures(out, by_name, entries)
    return summary


def run_table(runs: list[dict]) -> dict[str, list]:
    """One row per run, no trajectories: what a results page keeps of an evaluation."""
    runs = sorted(runs, key=lambda r: (r["name"], r["layout"]["seed"]))
    def quarter0(rows: np.ndarray) -> np.ndarray:
        return np.bincount(rows[rows[:, COL["quarter"]] == 0, COL["chosen"]].astype(int), minlength=4)

    chosen = [quarter0(np.array(r["rows"])[1:]) for r in runs]
    return {"controller": [r["name"] for r in runs], "layout": [r["layout"]["seed"] for r in runs],
            "end": [r["end"] for r in runs], "success": [r["success"] for r in runs],
            "t_over_T": [r["t_over_T"] for r in runs], "closest_d0": [r["closest_d0"] for r in runs],
            "periods_limit": [r["periods_limit"] for r in runs], "seconds": [r["seconds"] for r in runs],
            **{f"chosen_A{a}": [int(c[a]) for c in chosen] for a in range(4)}}


def markdown(summary: dict, baseline: str = "baseline12") -> str:
    """The summary as a Markdown table (what the README quotes)."""
    header = ["controller", "reached", "median t/T (95% CI)", "mean t/T, failures at the limit",
              "closest approach / d0 (median, min)", f"t - t({baseline}) / T, paired (95% CI, layouts)",
              "quarter-0 choices A0/A1/A2/A3"]
    rows = [[name, f"{e['successes']}/{e['runs']}", median_cell(e["time_median_T"], e["time_ci95_T"]),
             f"{e['time_capped_mean_T']:.2f}", f"{e['closest_median_d0']:.2f}, {e['closest_min_d0']:.2f}",
             paired_cell(e.get("paired_vs_" + baseline)), "/".join(map(str, e["quarter0_choices"]))]
            for name, e in summary["controllers"].items()]
    return table(header, rows)


def _figures(out: Path, by_name: dict, table: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = sorted(by_name)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    width = 0.8 / len(names)
    for i, name in enumerate(names):
        for ax, key in zip(axes, ("quarter0_choices", "applied_actions")):
            counts = np.array(table[name][key], float)
            ax.bar(np.arange(4) + i * width, counts / max(counts.sum(), 1), width, label=name)
    for ax, title in zip(axes, ("choice at quarter 0 (the one that matters)", "action applied (after regulation)")):
        ax.set_xticks(np.arange(4) + 0.4 - width / 2, ["A0", "A1", "A2", "A3"])
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("fraction")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "action_histograms.png", dpi=120)
    plt.close(fig)

    common = set.intersection(*(set(rs) for rs in by_name.values()))
    if not common:
        return
    seed = min(common)
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:grey"]
    for name in names:
        r = by_name[name][seed]
        lay = r["layout"]
        rows = np.array(r["rows"])
        fig, ax = plt.subplots(figsize=(4.2, 5))
        ax.add_patch(plt.Circle(lay["centre"], lay["radius"], color="0.6"))
        ax.add_patch(plt.Circle(lay["centre"], lay["radius"] + 2 * D0, fill=False, ls=":", color="tab:blue"))
        x, y = rows[:, COL["centre_x"]], rows[:, COL["centre_y"]]
        ax.plot(x, y, "-", color="red", lw=1)
        for a in range(4):
            m = rows[1:, COL["action"]] == a
            ax.plot(x[1:][m], y[1:][m], ".", ms=3, color=colours[a], label=f"A{a}")
        if r["pilots"]:
            p = np.array(r["pilots"])
            ax.plot(p[:, 0], p[:, 1], ".", ms=1.5, color="0.3", alpha=0.5, label="pilot")
        ax.plot(*lay["start"], "ks", ms=5)
        ax.plot(*lay["target"], "k*", ms=9)
        ax.set_aspect("equal")
        ax.set_xlim(0.2, 1.4)
        ax.set_ylim(0.1, 1.45)
        ax.set_title(f"{name}, layout {seed}: {r['end']} at t/T = {r['t_over_T']:.1f}", fontsize=8)
        ax.legend(fontsize=6, loc="upper left")
        fig.tight_layout()
        fig.savefig(out / f"trajectory_{name}.png", dpi=120)
        plt.close(fig)
