"""The `jellymission` command line (docs/design.md has the contract). Bad input exits 2 with one line naming the field."""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from pathlib import Path

from solvers import BlowUpError, SolverInputError

from . import config
from .errors import ConfigError, GeometryError
from .learning.settings import FinetuneConfig
from .options import (
    BenchOptions,
    CollectOptions,
    FinetuneOptions,
    FitMapOptions,
    RunOptions,
    ShipOptions,
    SuiteOptions,
    SwimOptions,
    TrainOptions,
    ValidateOptions,
    WakeStudyOptions,
    WallStudyOptions,
)
from .rundir import Terminated, exit_code, terminate_as_interrupt

BAD_INPUT = (SolverInputError, GeometryError, ConfigError)


def _bench(args: argparse.Namespace) -> int:
    from .studies.bench import bench, bench_decision, bench_decision_mission

    o = config.options(BenchOptions, args)
    if o.mission is not None and not o.decision:
        raise ConfigError("--mission: only with --decision")
    if o.decision and o.mission is not None:
        _print(bench_decision_mission(o.mission, decisions=o.decisions, against=o.against_box), o.as_json)
    elif o.decision:
        _print(bench_decision(o.box, o.stepping, decisions=o.decisions), o.as_json)
    else:
        ny = o.grid[1] if len(o.grid) == 2 else None
        _print(bench(o.grid[0], threads=o.threads, steps=o.steps, ny=ny), o.as_json)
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
            # a resumed job starts part done: the bar shows that from its first line
            bar["bar"] = tqdm(total=total, initial=done, desc=label, unit=unit, file=sys.stderr, leave=False)
        bar["bar"].update(done - bar["bar"].n)
        if done == total:
            bar["bar"].close()

    return update


def _swim(args: argparse.Namespace) -> int:
    from .studies.swim import swim
    from .swimmer.actions import Action
    from .swimmer.bell import BellParameters

    o = config.options(SwimOptions, args)
    action = Action.parse(o.action)
    result = swim(action, o.periods, o.resolution, o.re, regulation=o.regulation,
                  bell=BellParameters(self_propelled=o.self_propelled), coupling=o.coupling, dt=o.dt,
                  stepping=o.stepping, progress=_progress_bar(f"swim A{int(action)}", o.progress, "decision"))
    _print(result, o.as_json)
    return 0


def _wall_study(args: argparse.Namespace) -> int:
    from .studies.wall_study import run_study

    o = config.options(WallStudyOptions, args)
    summary = run_study(o.out, reynolds=o.re, distances=o.dw, periods=o.periods, resolution=o.resolution,
                        coupling=o.coupling, dt=o.dt, workers=o.workers, cluster=o.cluster, stepping=o.stepping,
                        progress=_progress_bar("wall study", o.progress, "case"))
    print(json.dumps({"out": str(o.out), "fig2b": summary["fig2b"]}, indent=1))
    return 0


def _wake_study(args: argparse.Namespace) -> int:
    from .studies.wake import run_study

    o = config.options(WakeStudyOptions, args)
    summary = run_study(o.out, spacings=o.spacings, layouts=o.layouts, periods=o.periods, resolution=o.resolution,
                        box=o.box, stepping=o.stepping, workers=o.workers, cluster=o.cluster,
                        progress=_progress_bar("wake study", o.progress, "case"))
    table = [{"layout": c["layout"], "spacing_d0": c["spacing_d0"],
              **{b["role"]: round(b["late_speed_ratio"], 4) for b in c["bells"]}} for c in summary["cases"]]
    print(json.dumps({"out": str(o.out), "alone": summary["alone"], "late_speed_ratio": table}, indent=1))
    return 0


def _collect(args: argparse.Namespace) -> int:
    from .learning.campaign import collect

    o = config.options(CollectOptions, args)
    out = collect(o.campaign, o.out, workers=o.workers, cluster=o.cluster, resume=o.resume,
                  progress=_campaign_bar() if o.progress else None)
    from .learning.dataset import load

    data = load(out)
    print(json.dumps({"out": str(out), "episodes": len(data.episodes), "decisions": data.decisions,
                      "bytes": out.stat().st_size}))
    return 0


def _recipe(args: argparse.Namespace, kind: str):
    """The recipe the command runs: --recipe FILE (or the defaults) with the command line's values on top."""
    from .learning import recipe as recipes

    o = config.options(args.options, args)
    given = {name: config.given(args, name) for name in recipes.SECTIONS[kind]}
    state, sensor = getattr(o, "state", None), getattr(o, "sensor", None)
    if o.recipe is not None:
        base = recipes.load(o.recipe, kind)
        recipe = recipes.override(base, given, o.dataset or None, state, sensor, o.seed)
        if kind == "route" and (o.map or o.suite):
            recipe = recipes.make("route", recipe.datasets, {k: v.model_dump() for k, v in recipe.sections.items()},
                                  seed=recipe.seed, source=recipe.source, map=o.map or recipe.map,
                                  suite=o.suite or recipe.suite, families=o.families or recipe.families)
        return recipe
    if not o.dataset:
        raise ConfigError("dataset: name a dataset file, or give --recipe")
    if kind == "policy" and state is None:
        raise ConfigError("--state: required without --recipe (force15, baseline12 or route)")
    if kind == "route":
        return recipes.make("route", o.dataset, given, seed=0 if o.seed is None else o.seed,
                            map=o.map, suite=o.suite, families=o.families)
    return recipes.make(kind, o.dataset, given, state, sensor or "pressure_skin", 0 if o.seed is None else o.seed)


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

    progress = args.progress
    if _route_kind(args):
        card = train_route(_recipe(args, "route"), args.out, progress=_progress_bar("train", progress, "period"))
        print(json.dumps({k: card[k] for k in ("state", "real_decisions", "simulated_periods", "gradient_steps",
                                               "train_seconds")}))
        return 0

    card = train_policy(_recipe(args, "policy"), args.out, progress=_progress_bar("train", progress, "step"))
    print(json.dumps({k: card[k] for k in ("state", "sensor", "transitions", "gradient_steps", "train_seconds")}))
    return 0


def _finetune(args: argparse.Namespace) -> int:
    from .learning.finetune import finetune

    o = config.options(FinetuneOptions, args)
    settings = config.given(args, "finetune")
    if o.decisions is not None:
        settings["decisions"] = o.decisions
    result = finetune(o.policy, o.suite, o.out, config.build(FinetuneConfig, settings, "finetune"),
                      o.families, o.workers, o.cluster, o.resume,
                      progress=_progress_bar("finetune", o.progress, "decision"), campaigns=o.campaigns)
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
    from .suites.evaluate import evaluate
    from .suites.settings import EvaluateOptions

    o = config.options(EvaluateOptions, args)
    summary = evaluate(o.policies, o.out, o.evaluation(), progress=_progress_bar("evaluate", o.progress, "run"))
    print(json.dumps({family: {name: {k: e[k] for k in ("successes", "runs", "time_capped_mean_T",
                                                         "time_median_T", "contact_runs")}
                                      for name, e in f["controllers"].items()}
                      for family, f in summary["families"].items()}, indent=1))
    return 0


def _suite(args: argparse.Namespace) -> int:
    import yaml

    from .suites.schema import load_suite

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


def _ship(args: argparse.Namespace) -> int:
    from .controllers.loader import SHIPPED_DIR
    from .suites.ship import ship

    folders, policies = [], {}
    for item in args.items:
        name, sep, path = item.partition("=")
        if sep:
            if not name or not path:
                raise ConfigError(f"ship: {item!r} is not NAME=POLICY.pt")
            policies[name] = Path(path)
        else:
            folders.append(Path(item))
    if not folders or not policies:
        raise ConfigError("ship: give one or more evaluation folders and one or more NAME=POLICY.pt")
    for s in ship(folders, policies, args.into or SHIPPED_DIR, args.note):
        got = "; ".join(f"{e['split']} ({e['folder']}): " + ", ".join(f"{f} {c['successes']}/{c['runs']}"
                                                                     for f, c in e["families"].items())
                        for e in s.card["evaluations"])
        print(f"{s.name}: {got}")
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
    cpu = estimate_cpu_seconds(terms["cells"], terms["markers"], terms["steps_per_decision"], periods, terms["bells"])
    where = ""
    if flow is not None:
        lx, ly = flow.lengths
        nx, ny = terms["grid"]
        box = f"{lx:g}" if flow.square else f"{lx:g} x {ly:g}"
        cells = f"{nx}^2" if nx == ny else f"{nx} x {ny}"
        where = f", box {box} ({cells} at d0/{flow.resolution}, {scene.box_rule})"
    print(f"{args.mission}: valid {mission.spec.kind} mission '{mission.spec.name}' ({mission.spec.dynamics}{where}); "
          f"about {format_seconds(cpu)} of CPU time for {periods:g} periods at most, on a machine to itself")
    return 0


def _schema(args: argparse.Namespace) -> int:
    from .mission import json_schema

    print(json.dumps(json_schema(), indent=1))
    return 0


def _run(args: argparse.Namespace) -> int:
    mission = _mission(args.mission)
    if args.seed is not None:
        mission = mission.with_seed(args.seed)
    summary = mission.validate().run(args.out, resume=args.resume, force=args.force, progress=args.progress)
    from .mission.summary import STDOUT

    print(json.dumps({k: summary[k] for k in STDOUT}))
    if summary["status"] == "blew_up":
        print(f"error: {summary.get('message', 'the fluid blew up')}", file=sys.stderr)
        return 1
    return 0





class _Parser(argparse.ArgumentParser):
    """argparse's refusals in the shape of every other one: `error: --flag: message`, one line, exit 2."""

    def error(self, message: str):
        raise ConfigError(_argparse_line(message))


def _argparse_line(message: str) -> str:
    """argparse's message as `--flag: message`, with the close name where a choice or a flag was misspelt."""
    from .errors import did_you_mean

    if m := re.fullmatch(r"argument (\S+?)(?:/\S+)?: invalid choice: '?(.*?)'? \(choose from (.*)\)", message):
        flag, word, choices = m.groups()
        names = [c.strip(" '") for c in choices.split(",")]
        return f"{flag}: must be one of {', '.join(names)}, got '{word}'{did_you_mean(word, names)}"
    if m := re.fullmatch(r"argument (\S+?)(?:/\S+)?: (.*)", message):
        return f"{m[1]}: {m[2]}"
    if m := re.fullmatch(r"the following arguments are required: (.*)", message):
        return f"{m[1].split(', ')[0]}: required (see --help)"
    if m := re.fullmatch(r"unrecognized arguments: (.*)", message):
        flags = [a for parser in _parser()._subparsers._group_actions[0].choices.values()
                 for action in parser._actions for a in action.option_strings]
        word = m[1].split()[0]
        return f"{word}: unknown option{did_you_mean(word.split('=')[0], flags) or ' (--help lists them)'}"
    return message


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="jellymission", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    for add in (_bench_parser, _swim_parser, _wall_study_parser, _wake_study_parser, _collect_parser, _run_parser, _validate_parser, _schema_parser, _train_parser, _fit_map_parser, _finetune_parser, _evaluate_parser, _suite_parser, _ship_parser):
        add(sub)
    return p


def _bench_parser(sub) -> None:
    b = sub.add_parser("bench", help="solver throughput against the yardstick FFT pair")
    config.add_options(b, BenchOptions)
    b.set_defaults(func=_bench)


def _swim_parser(sub) -> None:
    s = sub.add_parser("swim", help="swim in open water with one fixed action")
    config.add_options(s, SwimOptions)
    s.set_defaults(func=_swim)


def _wall_study_parser(sub) -> None:
    w = sub.add_parser("wall-study", help="swimming beside a wall: the paper's figures 2(b), 6 and 7")
    config.add_options(w, WallStudyOptions)
    w.set_defaults(func=_wall_study)


def _wake_study_parser(sub) -> None:
    w = sub.add_parser("wake-study", help="two bells in open water, in line and side by side, against a bell alone: "
                       "each bell's speed and turn (wake.json, wake.png)")
    config.add_options(w, WakeStudyOptions)
    w.set_defaults(func=_wake_study)


def _collect_parser(sub) -> None:
    c = sub.add_parser("collect", help="run a random-action CFD data campaign into an HDF5 dataset; a second run "
                       "with --resume keeps the finished episodes")
    config.add_options(c, CollectOptions)
    c.set_defaults(func=_collect)


def _run_parser(sub) -> None:
    r = sub.add_parser("run", help="run a mission file: summary.json, trajectory.csv, recording.rrd, map.png")
    config.add_options(r, RunOptions)
    r.set_defaults(func=_run)


def _validate_parser(sub) -> None:
    v = sub.add_parser("validate", help="check a mission file: exit 0, or 2 with one 'error: field.path: message' line per problem")
    config.add_options(v, ValidateOptions)
    v.set_defaults(func=_validate)


def _schema_parser(sub) -> None:
    sc = sub.add_parser("schema", help="print the JSON schema of mission files")
    sc.set_defaults(func=_schema)


def _learning_parser(sub, command: str, kind: str, help: str) -> None:
    from .learning.recipe import SECTIONS

    t = sub.add_parser(command, help=help, description=f"{help}. Settings come from --recipe (missions/recipes/) "
                       "or their defaults; each flag below overrides one.")
    config.add_options(t, TrainOptions if kind == "policy" else FitMapOptions)
    if kind == "policy":  # train takes policy and route recipes: the route sections too, and SAC's route defaults
        sections = {**SECTIONS["policy"], **{k: v for k, v in SECTIONS["route"].items() if k not in SECTIONS["policy"]}}
    else:
        sections = SECTIONS[kind]
    for section, cls in sections.items():
        other = SECTIONS["route"].get(section) if kind == "policy" and section in SECTIONS["policy"] else None
        config.add_flags(t, cls, section, skip=("seed",), other=other, other_name="route")
    t.set_defaults(func=_train if kind == "policy" else _fit_map)


def _train_parser(sub) -> None:
    _learning_parser(sub, "train", "policy", "train an offline discrete SAC policy on campaign datasets")


def _finetune_parser(sub) -> None:
    f = sub.add_parser("finetune", help="fine-tune a route policy in the real fluid on a suite's missions",
                       description="fine-tune a route policy in the real fluid: suite missions swum by the policy, "
                       "their transitions in OUT.fluid.h5, SAC going on in the period map with them mixed in")
    config.add_options(f, FinetuneOptions)
    config.add_flags(f, FinetuneConfig, "finetune", skip=("decisions",))
    f.set_defaults(func=_finetune)


def _fit_map_parser(sub) -> None:
    _learning_parser(sub, "fit-map", "map", "fit the period map of the mpc controller on campaign datasets")


def _evaluate_parser(sub) -> None:
    from .suites.settings import EvaluateOptions

    e = sub.add_parser("evaluate", help="controllers on a suite's families, each run a mission (default: the "
                       "navigation suite's single_obstacle family, the paper's figure 8)")
    config.add_options(e, EvaluateOptions)
    e.set_defaults(func=_evaluate)


def _suite_parser(sub) -> None:
    s = sub.add_parser("suite", help="a suite file's families, or one instance as a mission file")
    config.add_options(s, SuiteOptions)
    s.set_defaults(func=_suite)


def _ship_parser(sub) -> None:
    s = sub.add_parser("ship", help="copy a controller into the package with the evaluations it was chosen on on "
                       "its card", description="jellymission ship DIR [DIR ...] NAME=POLICY.pt [NAME=POLICY.pt ...]: "
                       "POLICY.pt (its curves, its card) becomes the shipped controller NAME; the card's `evaluations` "
                       "is one entry per evaluation folder DIR that holds its runs, its summary of every family")
    config.add_options(s, ShipOptions)
    s.set_defaults(func=_ship)


def main(argv: list[str] | None = None) -> int:
    from .errors import MissionError

    args = None
    try:
        args = _parser().parse_args(argv)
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
        print(f"{'terminated' if isinstance(e, Terminated) else 'interrupted'}{_resume_hint(args) if args else ''}", file=sys.stderr)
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
    if args.command in ("evaluate", "wall-study", "wake-study"):
        return f"; the same command again continues it (finished runs in {args.out} are kept)"
    return ""


if __name__ == "__main__":
    sys.exit(main())
