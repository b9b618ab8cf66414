"""The `jellymission` command line (docs/design.md has the contract). Bad input exits 2 with one line naming the field."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from solvers import BlowUpError, SolverInputError

from . import config
from .errors import ConfigError, GeometryError
from .rundir import Terminated, exit_code, terminate_as_interrupt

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


def _recipe(args: argparse.Namespace, kind: str):
    """The recipe the command runs: --recipe FILE (or the defaults) with the command line's values on top."""
    from .learning import recipe as recipes

    sections = recipes.SECTIONS[kind]
    given = {name: config.given(args, name) for name in sections}
    if args.recipe is not None:
        base = recipes.load(args.recipe, kind)
        recipe = recipes.override(base, given, args.dataset or None, getattr(args, "state", None),
                                  getattr(args, "sensor", None), args.seed)
        if kind == "route" and (args.map or args.suite):
            recipe = recipes.make("route", recipe.datasets, {k: vars(v) for k, v in recipe.sections.items()},
                                  seed=recipe.seed, source=recipe.source, map=args.map or recipe.map,
                                  suite=args.suite or recipe.suite, families=args.families or recipe.families)
        return recipe
    if not args.dataset:
        raise ConfigError("dataset: name a dataset file, or give --recipe")
    state = getattr(args, "state", None)
    if kind == "policy" and state is None:
        raise ConfigError("--state: required without --recipe (force15, baseline12 or route)")
    if kind == "route":
        return recipes.make("route", args.dataset, given, seed=0 if args.seed is None else args.seed,
                            map=args.map, suite=args.suite, families=args.families)
    return recipes.make(kind, args.dataset, given, state, getattr(args, "sensor", None) or "pressure_skin",
                        0 if args.seed is None else args.seed)


def _route_kind(args: argparse.Namespace) -> bool:
    """Whether `train` trains a route policy: --state route, or a route recipe."""
    if getattr(args, "state", None) == "route":
        return True
    if args.recipe is None:
        return False
    from .learning import recipe as recipes

    try:
        return recipes.kind_of(args.recipe) == "route"
    except ConfigError:
        return False  # recipes.load names the problem


def _train(args: argparse.Namespace) -> int:
    from .learning.training import train_policy, train_route

    if _route_kind(args):
        card = train_route(_recipe(args, "route"), args.out,
                           progress=_progress_bar("train", not args.no_progress, "period"))
        print(json.dumps({k: card[k] for k in ("state", "real_decisions", "simulated_periods", "gradient_steps",
                                               "train_seconds")}))
        return 0

    card = train_policy(_recipe(args, "policy"), args.out, progress=_progress_bar("train", not args.no_progress, "step"))
    print(json.dumps({k: card[k] for k in ("state", "sensor", "transitions", "gradient_steps", "train_seconds")}))
    return 0


def _finetune(args: argparse.Namespace) -> int:
    from .learning.finetune import FinetuneConfig, finetune

    settings = config.given(args, "finetune")
    if args.decisions is not None:
        settings["decisions"] = args.decisions
    result = finetune(args.policy, args.suite, args.out, config.build(FinetuneConfig, settings, "finetune"),
                      args.families, args.workers, args.cluster, args.resume,
                      progress=_progress_bar("finetune", not args.no_progress, "decision"))
    print(json.dumps({k: result[k] for k in ("fluid_episodes", "fluid_decisions", "arrived", "real_decisions",
                                             "gradient_steps_more", "seconds", "decisions_per_minute")}))
    return 0


def _fit_map(args: argparse.Namespace) -> int:
    from .learning.training import fit_period_map

    card = fit_period_map(_recipe(args, "map"), args.out)
    measured = card["held_out"]
    print(f"wrote {args.out} ({card['periods']} periods from {card['episodes']} episodes, {card['fit_seconds']} s); "
          f"held out: R^2 turn {measured['r2']['dpsi']:.3f}, travel {measured['r2']['forward']:.3f}; "
          f"12-period turn error median {measured['rollout_12'].get('turn_error_deg_median', float('nan')):.1f} deg")
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    if args.suite is not None:
        from .suites.evaluate import evaluate_suite

        summary = evaluate_suite(args.suite, args.split or "test", args.policies, args.out, families=args.families,
                                 workers=args.workers, cluster=args.cluster, baseline=args.baseline or "heading",
                                 progress=_progress_bar("evaluate", not args.no_progress, "run"))
        print(json.dumps({family: {name: {k: e[k] for k in ("successes", "runs", "time_capped_mean_T",
                                                             "time_median_T", "contact_runs")}
                                          for name, e in f["controllers"].items()}
                          for family, f in summary["families"].items()}, indent=1))
        return 0
    if args.families or args.split is not None:
        raise ConfigError("--split and --families: only with --suite")
    from .learning.evaluate import evaluate

    summary = evaluate(args.policies, args.out, layouts=args.layouts, periods=args.periods,
                       resolution=args.resolution, first_seed=args.first_seed, workers=args.workers,
                       cluster=args.cluster, baseline=args.baseline or "baseline12",
                       progress=_progress_bar("evaluate", not args.no_progress, "run"))
    print(json.dumps(summary["controllers"], indent=1))
    return 0


def _suite(args: argparse.Namespace) -> int:
    import yaml

    from .suites import load_suite

    suite = load_suite(args.suite)
    if args.family is None:  # the families and their seed ranges
        for family in suite.families:
            ranges = ", ".join(f"{split.replace('_', '-')} {r.start}-{r.stop - 1}"
                               for split in ("tuning", "held_out", "test") for r in [suite.seeds(family, split)])
            print(f"{family} ({suite.spec.families[family].generator}): {ranges}")
        return 0
    document = suite.instance(args.family, args.split, args.index)
    if args.check:
        suite.build(document).validate()
    print(yaml.safe_dump(document, sort_keys=False, default_flow_style=None), end="")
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
    from .studies.bench import estimate_cpu_seconds, format_seconds, mission_cost_terms

    mission = _mission(args.mission).validate()
    scene, periods = mission.scene, mission.spec.limits.periods
    flow = scene.flow
    terms = mission_cost_terms(scene)
    cpu = estimate_cpu_seconds(terms["cells"], terms["markers"], terms["steps_per_decision"], periods)
    where = ""
    if flow is not None:
        lx, ly = flow.lengths
        nx, ny = terms["grid"]
        box = f"{lx:g}" if flow.square else f"{lx:g} x {ly:g}"
        cells = f"{nx}^2" if nx == ny else f"{nx} x {ny}"
        where = f", box {box} ({cells} at d0/{flow.resolution}, {scene.box_rule})"
    print(f"{args.mission}: valid {mission.spec.kind} mission '{mission.spec.name}' ({mission.spec.dynamics}{where}); "
          f"about {format_seconds(cpu)} of CPU time for {periods:g} periods at most")
    return 0


def _schema(args: argparse.Namespace) -> int:
    from .mission import json_schema

    print(json.dumps(json_schema(), indent=1))
    return 0


def _run(args: argparse.Namespace) -> int:
    mission = _mission(args.mission)
    if args.seed is not None:
        mission = mission.with_seed(args.seed)
    summary = mission.validate().run(args.out, resume=args.resume, force=args.force, progress=not args.no_progress)
    from .mission.summary import STDOUT

    print(json.dumps({k: summary[k] for k in STDOUT}))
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
    for add in (_bench_parser, _swim_parser, _wall_study_parser, _collect_parser, _run_parser, _validate_parser, _schema_parser, _train_parser, _fit_map_parser, _finetune_parser, _evaluate_parser, _suite_parser):
        add(sub)
    return p


def _bench_parser(sub) -> None:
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


def _swim_parser(sub) -> None:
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


def _wall_study_parser(sub) -> None:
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


def _collect_parser(sub) -> None:
    c = sub.add_parser("collect", help="run a random-action CFD data campaign into an HDF5 dataset")
    c.add_argument("campaign", type=Path, help="campaign YAML file (missions/campaigns/)")
    c.add_argument("--out", type=Path, required=True, help="dataset file (.h5); finished episodes go to OUT.parts/")
    where = c.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, help="local processes (default: one per core)")
    where.add_argument("--cluster", default=None, help="address of a Dask scheduler to run the episodes on")
    c.add_argument("--resume", action="store_true", help="continue (or grow) a campaign already on disk: finished "
                   "episodes are kept, the rest run; without it an OUT that exists is refused")
    c.add_argument("--no-progress", action="store_true")
    c.set_defaults(func=_collect)


def _run_parser(sub) -> None:
    r = sub.add_parser("run", help="run a mission file: summary.json, trajectory.csv, recording.rrd, map.png")
    r.add_argument("mission", type=Path, help="the mission YAML file")
    r.add_argument("--out", type=Path, default=None, help="output folder (default: out/<mission name>)")
    r.add_argument("--seed", type=int, default=None, help="replace the mission's seed")
    r.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    r.add_argument("--resume", action="store_true", help="continue the run checkpointed in --out")
    r.add_argument("--force", action="store_true", help="replace the run (finished or not) in --out; without it "
                   "a folder holding a finished run is refused")
    r.set_defaults(func=_run)


def _validate_parser(sub) -> None:
    v = sub.add_parser("validate", help="check a mission file: exit 0, or 2 with one 'error: field.path: message' line per problem")
    v.add_argument("mission", type=Path)
    v.set_defaults(func=_validate)


def _schema_parser(sub) -> None:
    sc = sub.add_parser("schema", help="print the JSON schema of mission files")
    sc.set_defaults(func=_schema)


def _learning_parser(sub, command: str, kind: str, help: str, out_help: str) -> None:
    from .learning.recipe import SECTIONS

    t = sub.add_parser(command, help=help, description=f"{help}. Settings come from --recipe (missions/recipes/) "
                       "or their defaults; each flag below overrides one.")
    t.add_argument("dataset", type=Path, nargs="*", help="dataset files (their episodes together); default: the recipe's")
    t.add_argument("--recipe", type=Path, default=None, help=f"a {kind} recipe file (missions/recipes/*.yaml)")
    if kind == "policy":
        t.add_argument("--state", default=None, choices=["force15", "baseline12", "route"],
                       help="the policy's state; route: trained in the period map's world (--map, --suite)")
        t.add_argument("--map", type=Path, default=None, help="route: the period map file (default the shipped mpc's)")
        t.add_argument("--suite", type=Path, default=None, help="route: the suite whose families give the courses")
        t.add_argument("--families", nargs="+", default=None, help="route: the suite's families (default all navigate ones)")
        t.add_argument("--sensor", default=None, choices=["lagrangian", "pressure_skin"],
                       help="the force sensor a force15 state reads (default pressure_skin)")
    t.add_argument("--out", type=Path, required=True, help=out_help)
    t.add_argument("--seed", type=int, default=None, help="seed of every section that has one (default 0)")
    t.add_argument("--no-progress", action="store_true")
    extra = {k: v for k, v in SECTIONS["route"].items() if k not in SECTIONS[kind]} if kind == "policy" else {}
    for section, cls in {**SECTIONS[kind], **extra}.items():
        config.add_flags(t, cls, section, skip=("seed",))
    t.set_defaults(func=_train if kind == "policy" else _fit_map)


def _train_parser(sub) -> None:
    _learning_parser(sub, "train", "policy", "train an offline discrete SAC policy on campaign datasets",
                     "policy file (.pt); curves and card go beside it")


def _finetune_parser(sub) -> None:
    from .learning.finetune import FinetuneConfig

    f = sub.add_parser("finetune", help="fine-tune a route policy in the real fluid on a suite's missions",
                       description="fine-tune a route policy in the real fluid: suite missions swum by the policy, "
                       "their transitions in OUT.fluid.h5, SAC going on in the period map with them mixed in")
    f.add_argument("policy", type=Path, help="the route policy file (.pt), e.g. jellymission/controllers/shipped/route.pt")
    f.add_argument("--suite", type=Path, required=True, help="the suite whose navigate families give the missions")
    f.add_argument("--families", nargs="+", default=None, help="the suite's families (default the policy's)")
    f.add_argument("--decisions", type=int, default=None, help="real solver decisions to collect (finetune.decisions)")
    f.add_argument("--out", type=Path, required=True, help="the fine-tuned policy file (.pt)")
    f.add_argument("--workers", type=int, default=None, help="worker processes (default finetune.episodes)")
    f.add_argument("--cluster", default=None, help="a Dask scheduler address instead of local workers")
    f.add_argument("--resume", action="store_true", help="go on from OUT.fluid.h5 and OUT.state.pt")
    f.add_argument("--no-progress", action="store_true")
    config.add_flags(f, FinetuneConfig, "finetune", skip=("decisions",))
    f.set_defaults(func=_finetune)


def _fit_map_parser(sub) -> None:
    _learning_parser(sub, "fit-map", "map", "fit the period map of the mpc controller on campaign datasets",
                     "map file (.pt, a controller for evaluate and missions); its card goes beside it")


def _evaluate_parser(sub) -> None:
    e = sub.add_parser("evaluate", help="controllers on the single-obstacle task (paper figure 8), seeded layouts, "
                       "or on a suite's families (--suite)")
    e.add_argument("policies", nargs="+", help="policy files (.pt), shipped names (force15, baseline12, ...) or heading")
    e.add_argument("--layouts", type=int, default=10)
    e.add_argument("--out", type=Path, default=Path("out/evaluation"),
                   help="runs go to OUT/runs/, summary and figures to OUT/ (default out/evaluation); the same "
                   "command again keeps the finished runs there and runs only the missing ones, so an interrupted "
                   "evaluation continues; another OUT starts afresh")
    e.add_argument("--periods", type=float, default=60.0, help="period limit of a run")
    e.add_argument("--resolution", type=int, default=16)
    e.add_argument("--first-seed", type=int, default=1000, help="layout k has seed first_seed + k")
    e.add_argument("--baseline", default=None, help="controller name the paired differences are against "
                   "(default baseline12; with --suite, heading)")
    e.add_argument("--suite", type=Path, default=None, help="a suite file (missions/suites/): run its instances as "
                   "missions instead of the single-obstacle layouts (--layouts, --first-seed, --periods and "
                   "--resolution do not apply)")
    e.add_argument("--split", default=None, choices=["tuning", "held-out", "held_out", "test"],
                   help="with --suite: which seed range (default test)")
    e.add_argument("--families", nargs="+", default=None, help="with --suite: these families only (default all)")
    where = e.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, help="local processes (default 1)")
    where.add_argument("--cluster", default=None, help="address of a Dask scheduler")
    e.add_argument("--no-progress", action="store_true")
    e.set_defaults(func=_evaluate)


def _suite_parser(sub) -> None:
    s = sub.add_parser("suite", help="a suite file's families, or one instance as a mission file")
    s.add_argument("action", choices=["show"], help="show: list the families, or print one instance's mission")
    s.add_argument("suite", type=Path, help="the suite YAML file (missions/suites/)")
    s.add_argument("--family", default=None, help="the family (without it: list the families and their seeds)")
    s.add_argument("--split", default="test", choices=["tuning", "held-out", "held_out", "test"])
    s.add_argument("--index", type=int, default=0, help="instance index within the split (its seed: first + index)")
    s.add_argument("--check", action="store_true", help="also build the instance's world, as run would")
    s.set_defaults(func=_suite)


def main(argv: list[str] | None = None) -> int:
    from .mission.mission import MissionError

    args = _parser().parse_args(argv)
    try:
        with terminate_as_interrupt():
            return args.func(args)
    except MissionError as e:  # one line per problem, each naming the field or the file
        for line in e.lines:
            print(f"error: {line}", file=sys.stderr)
        return 2
    except BAD_INPUT as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BlowUpError as e:  # not bad input, but a run that cannot go on: say where, no traceback
        print(f"error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as e:  # Ctrl-C or SIGTERM: what is done stays done; say how to go on
        print(f"{'terminated' if isinstance(e, Terminated) else 'interrupted'}{_resume_hint(args)}", file=sys.stderr)
        return exit_code(e)
    except BrokenPipeError:  # output piped into `head` and the like: stop quietly, as Unix tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


def _resume_hint(args: argparse.Namespace) -> str:
    """How to continue the interrupted command from what it kept (checkpoint, parts, finished runs)."""
    if args.command == "run":
        return f"; continue with: jellymission run {args.mission} --resume" + (f" --out {args.out}" if args.out else "")
    if args.command == "collect":
        return f"; continue with: jellymission collect {args.campaign} --out {args.out} --resume"
    if args.command in ("evaluate", "wall-study"):
        return f"; the same command again continues it (finished runs in {args.out} are kept)"
    return ""


if __name__ == "__main__":
    sys.exit(main())
