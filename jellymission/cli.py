"""The `jellymission` command line (DESIGN section 7). Bad input exits 2 with one line naming the field."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from solvers import BlowUpError, SolverInputError

from .errors import ConfigError, GeometryError

BAD_INPUT = (SolverInputError, GeometryError, ConfigError)


def _bench(args: argparse.Namespace) -> int:
    from .studies.bench import bench, bench_decision, bench_decision_mission

    if args.mission is not None and not args.decision:
        raise ConfigError("--mission: only with --decision")
    if args.decision and args.mission is not None:
        _print(bench_decision_mission(args.mission, decisions=args.decisions, against=args.against_box), args.json)
    elif args.decision:
        _print(bench_decision(args.box, args.stepping, decisions=args.decisions), args.json)
    else:
        if len(args.grid) > 2:
            raise ConfigError(f"--grid: give N or NX NY, got {len(args.grid)} numbers")
        ny = args.grid[1] if len(args.grid) == 2 else None
        _print(bench(args.grid[0], threads=args.threads, steps=args.steps, ny=ny), args.json)
    return 0


def _print(result: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(result))
        return
    for key, value in result.items():
        print(f"{key:>24}: {value:.4g}" if isinstance(value, float) else f"{key:>24}: {value}")


def _progress_bar(label: str, enabled: bool, unit: str):
    if not enabled:
        return None
    from tqdm import tqdm

    bar = {}

    def update(done: int, total: int) -> None:
        if "bar" not in bar:
            bar["bar"] = tqdm(total=total, desc=label, unit=unit, file=sys.stderr, leave=False)
        bar["bar"].update(done - bar["bar"].n)
        if done == total:
            bar["bar"].close()

    return update


def _swim(args: argparse.Namespace) -> int:
    from .studies.swim import swim
    from .swimmer.actions import Action
    from .swimmer.bell import BellParameters

    action = Action.parse(args.action)
    result = swim(action, args.periods, args.resolution, args.re, regulation=not args.no_regulation,
                  bell=BellParameters(self_propelled=args.self_propelled), coupling=args.coupling, dt=args.dt,
                  stepping=args.stepping, progress=_progress_bar(f"swim A{int(action)}", not args.no_progress, "decision"))
    _print(result, args.json)
    return 0


def _wall_study(args: argparse.Namespace) -> int:
    from .studies.wall_study import run_study

    summary = run_study(args.out, reynolds=args.re, distances=args.dw, periods=args.periods,
                        resolution=args.resolution, coupling=args.coupling, dt=args.dt, workers=args.workers,
                        cluster=args.cluster, stepping=args.stepping,
                        progress=_progress_bar("wall study", not args.no_progress, "case"))
    print(json.dumps({"out": str(args.out), "fig2b": summary["fig2b"]}, indent=1))
    return 0


def _collect(args: argparse.Namespace) -> int:
    from .learning.campaign import collect

    out = collect(args.campaign, args.out, workers=args.workers, cluster=args.cluster, resume=args.resume,
                  progress=None if args.no_progress else _campaign_bar())
    from .learning.dataset import load

    data = load(out)
    print(json.dumps({"out": str(out), "episodes": len(data.episodes), "decisions": data.decisions,
                      "bytes": out.stat().st_size}))
    return 0


def _train(args: argparse.Namespace) -> int:
    from .learning.augment import Augmentation
    from .learning.training import config_from_args, train_policy
    from .swimmer.state import RewardConstants

    config = config_from_args(args)
    if args.gamma is not None and not 0 < args.gamma < 1:
        raise ConfigError(f"--gamma: must lie between 0 and 1, got {args.gamma}")
    if args.done_distance is not None and not args.done_distance > 0:
        raise ConfigError(f"--done-distance: must be positive, got {args.done_distance}")
    if args.pilot_radius is not None and not args.pilot_radius > 0:
        raise ConfigError(f"--pilot-radius: must be positive, got {args.pilot_radius}")
    if not args.relabel_width > 0:
        raise ConfigError(f"--relabel-width: must be positive, got {args.relabel_width}")
    if args.prior_alpha is not None and not args.prior_alpha > 0:
        raise ConfigError(f"--prior-alpha: must be positive, got {args.prior_alpha}")
    if args.prior_epsilon is not None and not 0 < args.prior_epsilon < 1:
        raise ConfigError(f"--prior-epsilon: must lie between 0 and 1, got {args.prior_epsilon}")
    if not args.heading_weight >= 0:
        raise ConfigError(f"--heading-weight: must be non-negative, got {args.heading_weight}")
    reward = RewardConstants(heading=args.heading_weight,
                             **({} if args.done_distance is None else {"done_distance": args.done_distance}))
    aug = Augmentation(relabels=args.relabels, half_width=args.relabel_width, mirror=not args.no_mirror,
                       rotate=args.rotate, pilot_radius=args.pilot_radius, to_choice=args.to_choice,
                       prior=args.prior, seed=config.seed)
    card = train_policy(args.dataset, args.state, args.sensor, args.out, aug=aug, config=config, reward=reward,
                        progress=_progress_bar("train", not args.no_progress, "step"))
    print(json.dumps({k: card[k] for k in ("state", "sensor", "transitions", "gradient_steps", "train_seconds")}))
    return 0


def _fit_map(args: argparse.Namespace) -> int:
    from .learning.mpc import Search
    from .learning.period_map import MapConfig
    from .learning.training import fit_period_map

    config = MapConfig(history=args.history, unroll=args.unroll, members=args.members, steps=args.steps, seed=args.seed)
    card = fit_period_map(args.dataset, args.out, config, Search(horizon=args.horizon, free=args.free))
    measured = card["held_out"]
    print(f"wrote {args.out} ({card['periods']} periods from {card['episodes']} episodes, {card['fit_seconds']} s); "
          f"held out: R^2 turn {measured['r2']['dpsi']:.3f}, travel {measured['r2']['forward']:.3f}; "
          f"12-period turn error median {measured['rollout_12'].get('turn_error_deg_median', float('nan')):.1f} deg")
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from .learning.evaluate import evaluate

    summary = evaluate(args.policies, args.out, layouts=args.layouts, periods=args.periods,
                       resolution=args.resolution, first_seed=args.first_seed, workers=args.workers,
                       cluster=args.cluster, baseline=args.baseline,
                       progress=_progress_bar("evaluate", not args.no_progress, "run"))
    print(json.dumps(summary["controllers"], indent=1))
    return 0


def _campaign_bar():
    """Progress of a campaign on stderr: episodes done, decisions per minute of this run, ETA."""
    import time

    from tqdm import tqdm

    state = {"bar": None, "decisions": 0, "start": time.perf_counter()}

    def update(done: int, total: int, decisions: int) -> None:
        if state["bar"] is None:
            state["bar"] = tqdm(total=total, initial=done, desc="collect", unit="episode", file=sys.stderr)
        state["decisions"] += decisions
        rate = 60 * state["decisions"] / max(time.perf_counter() - state["start"], 1e-9)
        state["bar"].set_postfix_str(f"{rate:.0f} decisions/min", refresh=False)
        state["bar"].update(done - state["bar"].n)
        if done == total:
            state["bar"].close()

    return update


def _mission(path: Path):
    from .mission import Mission

    return Mission.from_yaml(path)


def _validate(args: argparse.Namespace) -> int:
    mission = _mission(args.mission).validate()
    scene = mission.scene
    flow = scene.flow
    if flow is None:
        where = ""
    else:
        from .scales import QUARTER
        from .studies.bench import estimate_cpu_seconds
        from .swimmer.bell import body_frame_points

        grid = flow.grid()
        lx, ly = flow.lengths
        box = f"{lx:g}" if flow.square else f"{lx:g} x {ly:g}"
        cells = f"{grid.nx}^2" if grid.square else f"{grid.nx} x {grid.ny}"
        markers = len(scene.markers) + len(body_frame_points(grid.h))
        cpu = estimate_cpu_seconds(grid.nx * grid.ny, markers, int(round(QUARTER / flow.step)), mission.spec.limits.periods)
        where = (f", box {box} ({cells} at d0/{flow.resolution}, {scene.box_rule}); "
                 f"about {cpu / 60:.3g} CPU minutes for {mission.spec.limits.periods:g} periods at most")
    print(f"{args.mission}: valid {mission.spec.kind} mission '{mission.spec.name}' ({mission.spec.dynamics}{where})")
    return 0


def _schema(args: argparse.Namespace) -> int:
    from .mission import json_schema

    print(json.dumps(json_schema(), indent=1))
    return 0


def _run(args: argparse.Namespace) -> int:
    mission = _mission(args.mission)
    if args.seed is not None:
        mission = mission.with_seed(args.seed)
    summary = mission.validate().run(args.out, resume=args.resume, progress=not args.no_progress)
    keys = ("mission", "status", "reached", "t_over_T", "path_length_d0", "min_wall_distance_d0", "coverage",
            "returned_home", "actions", "wall_seconds")
    print(json.dumps({k: summary[k] for k in keys}))
    if summary["status"] == "blew_up":
        print(f"error: {summary.get('message', 'the fluid blew up')}", file=sys.stderr)
        return 1
    return 0


def _box_value(text: str):
    sides = [float(v) for v in text.split(",")]
    return sides[0] if len(sides) == 1 else sides


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="jellymission", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    b = sub.add_parser("bench", help="solver throughput against the yardstick FFT pair")
    b.add_argument("--grid", type=int, nargs="+", default=[512],
                   help="grid points per side, or NX NY for a rectangle (each 2^a 3^b 5^c 7^d)")
    b.add_argument("--threads", type=int, default=1, help="FFTW threads (the solver's default is 1)")
    b.add_argument("--steps", type=int, default=60, help="timed steps (the median is reported)")
    b.add_argument("--decision", action="store_true",
                   help="time one decision (T/4) of the bell with sensors and rigid markers instead of a step")
    b.add_argument("--box", type=float, default=1.6, help="with --decision: 1.6 (a wall, 256^2) or 3.2 (a cave, 512^2)")
    b.add_argument("--stepping", default="fast", help="with --decision: the stepping preset, reference or fast")
    b.add_argument("--decisions", type=int, default=6, help="with --decision: timed decisions (the median is reported)")
    b.add_argument("--mission", type=Path, default=None,
                   help="with --decision: time a decision in this mission's scene (its box, grid and markers)")
    b.add_argument("--against-box", type=_box_value, default=None,
                   help="with --mission: also time the mission in this solver.box (3.2, or LX,LY) in the same process")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.set_defaults(func=_bench)

    s = sub.add_parser("swim", help="swim in open water with one fixed action")
    s.add_argument("--action", default="A0", help="A0 forward, A1 right, A2 left, A3 drift")
    s.add_argument("--periods", type=float, default=10.0)
    s.add_argument("--resolution", type=int, default=16, help="grid cells per bell diameter (16 or 32)")
    s.add_argument("--re", type=float, default=100.0, help="Reynolds number f d0^2 / nu")
    s.add_argument("--no-regulation", action="store_true", help="apply the action in every quarter")
    s.add_argument("--self-propelled", action="store_true",
                   help="take the muscle loads' net force and torque back over the bell (the paper's loads tow it)")
    s.add_argument("--stepping", default="reference", help="reference or fast: a (coupling, dt) preset per resolution")
    s.add_argument("--coupling", default=None, help="explicit or implicit (default: the preset's)")
    s.add_argument("--dt", type=float, default=None, help="time step (default: the preset's)")
    s.add_argument("--no-progress", action="store_true")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_swim)

    w = sub.add_parser("wall-study", help="swimming beside a wall: the paper's figures 2(b), 6 and 7")
    w.add_argument("--re", type=float, nargs="+", default=[10.0, 100.0, 1000.0])
    w.add_argument("--dw", type=float, nargs="+", default=[1.0, 1.5, 2.0, 2.5, 3.0], help="wall distances in d0")
    w.add_argument("--periods", type=float, default=10.0)
    w.add_argument("--resolution", type=int, default=16)
    w.add_argument("--stepping", default="reference", help="reference or fast: a (coupling, dt) preset per resolution")
    w.add_argument("--coupling", default=None, help="explicit or implicit (default: the preset's)")
    w.add_argument("--dt", type=float, default=None, help="time step (default: the preset's)")
    w.add_argument("--out", type=Path, default=Path("out/wall-study"))
    w.add_argument("--workers", type=int, default=None, help="local processes (default: one per core)")
    w.add_argument("--cluster", default=None, help="address of a Dask scheduler to run the cases on")
    w.add_argument("--no-progress", action="store_true")
    w.set_defaults(func=_wall_study)

    c = sub.add_parser("collect", help="run a random-action CFD data campaign into an HDF5 dataset")
    c.add_argument("campaign", type=Path, help="campaign YAML file (missions/campaigns/)")
    c.add_argument("--out", type=Path, required=True, help="dataset file (.h5); finished episodes go to OUT.parts/")
    where = c.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, help="local processes (default: one per core)")
    where.add_argument("--cluster", default=None, help="address of a Dask scheduler to run the episodes on")
    c.add_argument("--resume", action="store_true", help="continue (or grow) a campaign already on disk")
    c.add_argument("--no-progress", action="store_true")
    c.set_defaults(func=_collect)

    r = sub.add_parser("run", help="run a mission file: summary.json, trajectory.csv, recording.rrd, map.png")
    r.add_argument("mission", type=Path, help="the mission YAML file")
    r.add_argument("--out", type=Path, default=None, help="output folder (default: out/<mission name>)")
    r.add_argument("--seed", type=int, default=None, help="replace the mission's seed")
    r.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    r.add_argument("--resume", action="store_true", help="continue the run checkpointed in --out")
    r.set_defaults(func=_run)

    v = sub.add_parser("validate", help="check a mission file: exit 0, or 2 with one 'field.path: message' line each")
    v.add_argument("mission", type=Path)
    v.set_defaults(func=_validate)

    sc = sub.add_parser("schema", help="print the JSON schema of mission files")
    sc.set_defaults(func=_schema)

    t = sub.add_parser("train", help="train an offline discrete SAC policy on a campaign dataset")
    t.add_argument("dataset", type=Path, nargs="+", help="one dataset file or several (their episodes together)")
    t.add_argument("--state", required=True, choices=["force15", "baseline12"])
    t.add_argument("--sensor", default="pressure_skin", choices=["lagrangian", "pressure_skin"])
    t.add_argument("--out", type=Path, required=True, help="policy file (.pt); curves and card go beside it")
    t.add_argument("--relabels", type=int, default=10, help="targets drawn per episode")
    t.add_argument("--no-mirror", action="store_true", help="leave out the left-right mirrored episodes")
    t.add_argument("--relabel-width", type=float, default=0.5,
                   help="targets lie within a square of this half width about a path point (default 0.5, the authors')")
    t.add_argument("--rotate", action="store_true", help="turn each relabelled episode by a random angle")
    t.add_argument("--pilot-radius", type=float, default=None,
                   help="the state sees targets through a pilot at most this far away (domain units; "
                        "the evaluation's is 0.4, 4 d0); default: the target itself")
    t.add_argument("--to-choice", action="store_true",
                   help="each transition runs to the next state whose action matters (a choice's spans its period)")
    t.add_argument("--steps", type=int, default=None, help="gradient steps (default 50000)")
    t.add_argument("--seed", type=int, default=None)
    t.add_argument("--threads", type=int, default=None, help="torch threads (default 1)")
    t.add_argument("--cql", type=float, default=None, help="weight of the conservative (CQL) term (default 0)")
    t.add_argument("--target-entropy-ratio", type=float, default=None,
                   help="target entropy as a fraction of log 4 (default 0.3)")
    t.add_argument("--gamma", type=float, default=None, help="discount per decision (default 0.99, the authors')")
    t.add_argument("--done-distance", type=float, default=None,
                   help="arrival radius of the relabelled targets, domain units (default 0.03, the authors')")
    t.add_argument("--heading-weight", type=float, default=1.0,
                   help="weight w of the reward's heading term -w min(theta^2, 3) (default 1, the authors')")
    t.add_argument("--dueling", action="store_true", default=None,
                   help="critics as V(s) + A(s, a) - mean A: resolves small action gaps")
    t.add_argument("--symmetric", action="store_true", default=None,
                   help="policy and critics exactly left-right symmetric (not only trained on mirrored data)")
    t.add_argument("--prior", choices=["heading"], default=None,
                   help="learn on top of the heading rule: KL to it instead of entropy (residual learning)")
    t.add_argument("--prior-alpha", type=float, default=None,
                   help="with --prior: the fixed weight of KL(pi || rule) (default 0.1)")
    t.add_argument("--prior-epsilon", type=float, default=None,
                   help="with --prior: the probability the prior leaves to the rule's other actions (default 0.1)")
    t.add_argument("--no-progress", action="store_true")
    t.set_defaults(func=_train)

    m = sub.add_parser("fit-map", help="fit the period map of the mpc controller on campaign datasets")
    m.add_argument("dataset", type=Path, nargs="+", help="one dataset file or several (their episodes together)")
    m.add_argument("--out", type=Path, required=True, help="map file (.pt, a controller for evaluate and missions); "
                   "its card goes beside it")
    for name, default, text in (("history", 3, "periods of motion and strokes the map reads"),
                                ("unroll", 6, "periods each training window is rolled out through"),
                                ("members", 5, "ensemble size"), ("steps", 4000, "gradient steps per member"),
                                ("seed", 0, "seed of the fit"), ("horizon", 24, "periods the controller rolls out"),
                                ("free", 2, "periods whose strokes the controller searches exhaustively")):
        m.add_argument(f"--{name}", type=int, default=default, help=f"{text} (default {default})")
    m.set_defaults(func=_fit_map)

    e = sub.add_parser("evaluate", help="controllers on the single-obstacle task (paper figure 8), seeded layouts")
    e.add_argument("policies", nargs="+", help="policy files (.pt), shipped names (force15, baseline12, ...) or heading")
    e.add_argument("--layouts", type=int, default=10)
    e.add_argument("--out", type=Path, default=Path("out/evaluation"),
                   help="runs go to OUT/runs/, summary and figures to OUT/ (default out/evaluation)")
    e.add_argument("--periods", type=float, default=60.0, help="period limit of a run")
    e.add_argument("--resolution", type=int, default=16)
    e.add_argument("--first-seed", type=int, default=1000, help="layout k has seed first_seed + k")
    e.add_argument("--baseline", default="baseline12", help="controller name the paired differences are against")
    where = e.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, help="local processes (default 1)")
    where.add_argument("--cluster", default=None, help="address of a Dask scheduler")
    e.add_argument("--no-progress", action="store_true")
    e.set_defaults(func=_evaluate)
    return p


def main(argv: list[str] | None = None) -> int:
    from .mission.mission import MissionError

    args = _parser().parse_args(argv)
    try:
        return args.func(args)
    except MissionError as e:  # one line per problem, each naming the field or the file
        for line in e.lines:
            print(line, file=sys.stderr)
        return 2
    except BAD_INPUT as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BlowUpError as e:  # not bad input, but a run that cannot go on: say where, no traceback
        print(f"error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # a mission keeps its last checkpoint; say how to go on
        print("interrupted" + (f"; continue with: jellymission run {args.mission} --resume"
                               + (f" --out {args.out}" if args.out else "") if args.command == "run" else ""),
              file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and the like: stop quietly, as Unix tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":
    sys.exit(main())
