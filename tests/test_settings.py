"""Settings declared once: every command's flags come from its models with their defaults, recipes and
cards read the same models, the parser builds without the heavy libraries, and seed ranges stay apart."""

import argparse
import json
import subprocess
import sys
from pathlib import Path

import pytest
from pydantic_core import PydanticUndefined

from jellymission import config, seeds
from jellymission.cli import _parser
from jellymission.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]
GENERATED = ("bench", "swim", "wall-study", "wake-study", "collect", "train", "fit-map", "finetune", "evaluate", "run", "validate",
             "suite", "ship")


def _commands() -> dict[str, argparse.ArgumentParser]:
    sub = next(a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_every_flag_default_is_its_settings_default():
    """Walk every command's parser: a flag of a command's options model defaults to the field's default,
    and a --section.name flag (unset: None, so that only what is given overrides a recipe) names the
    field's default in its help."""
    from jellymission.learning.recipe import SECTIONS

    models = {cls.__name__: cls for kind in SECTIONS.values() for cls in kind.values()}
    from jellymission.learning.settings import FinetuneConfig

    models[FinetuneConfig.__name__] = FinetuneConfig
    commands = _commands()
    assert set(GENERATED) <= set(commands)
    checked = 0
    for name, parser in commands.items():
        options = parser.get_default("options")
        if name in GENERATED:
            assert options is not None, f"{name}: its flags are not generated from an options model"
        for action in parser._actions:
            if options is not None and action.dest in options.model_fields:
                expected = config.default_of(options.model_fields[action.dest])
                if expected is PydanticUndefined:
                    assert action.required or not action.option_strings, (name, action.dest)
                else:
                    assert action.default == expected, (name, action.dest, action.default, expected)
                checked += 1
            elif "." in action.dest:
                section, field = action.dest.split(".", 1)
                group = next(g for g in parser._action_groups if action in g._group_actions)
                cls = models[group.title.split("(")[1].rstrip(")")]
                expected = config.default_of(cls.model_fields[field])
                assert action.default is None, (name, action.dest)
                shown = "none" if expected is None else config._shown(expected)
                assert f"(default {shown}" in " ".join(action.help.split()), (name, action.dest, action.help)
                checked += 1
    assert checked > 140


def test_a_bad_value_is_one_line_naming_the_field():
    from jellymission.learning.settings import SACConfig
    from jellymission.options import SwimOptions

    with pytest.raises(ConfigError, match=r"^sac\.gamma: must be < 1, got 1\.5$"):
        config.build(SACConfig, {"gamma": 1.5}, "sac")
    with pytest.raises(ConfigError, match=r"^sac\.gama: unknown key \(known: hidden, lr, "):
        config.build(SACConfig, {"gama": 0.9}, "sac")
    with pytest.raises(ConfigError, match=r"^--periods: must be > 0, got -1"):
        config.build(SwimOptions, {"periods": -1}, flags=True)
    with pytest.raises(ConfigError, match=r"^steps: must be >= 1, got 0$"):
        SACConfig(steps=0)


def test_retired_options_load_from_cards_only_at_the_value_now_built_in():
    from jellymission.controllers.settings import Search
    from jellymission.learning.settings import SACConfig

    card = json.loads((ROOT / "jellymission/controllers/shipped/route.json").read_text())
    assert SACConfig.from_record(card["sac"]) == SACConfig(**{k: v for k, v in card["sac"].items()
                                                            if k in SACConfig.model_fields})
    with pytest.raises(ConfigError, match="sac.cql: the option was removed"):
        SACConfig.from_record({**card["sac"], "cql": 0.5}, "sac")
    assert Search.from_record({"aim": "pilot"}) == Search()


def test_the_parser_builds_without_torch_numba_pyfftw_or_dask():
    """`jellymission --help` and every command's flags come from light modules (not a timing test: what
    loads is what costs the seconds)."""
    code = ("import sys; from jellymission.cli import _parser; _parser(); "
            "print(sorted(m for m in ('torch', 'numba', 'pyfftw', 'dask', 'distributed') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


HEAVY = ("torch", "numba", "pyfftw", "dask", "distributed", "scipy", "networkx")


@pytest.mark.parametrize("argv", [["schema"], ["validate", "missions/quickstart.yaml"]])
def test_schema_and_validate_run_without_the_solver_torch_or_scipy(argv):
    """`schema` and `validate` of the quickstart (a shipped controller, an obstacle beside the bell) load
    neither the solver's libraries nor torch, scipy or networkx (not a timing test: what loads is what
    costs the seconds)."""
    code = (f"import sys, contextlib, io; from jellymission.cli import main\n"
            f"with contextlib.redirect_stdout(io.StringIO()): code = main({argv!r})\n"
            f"print(code, sorted(m for m in {HEAVY!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT).stdout
    assert out.strip() == "0 []"


def test_the_solver_imports_pyfftw_without_its_scipy_and_dask_interfaces():
    """A run's start loads FFTW without the interfaces pyfftw builds for scipy.fftpack and dask.array (more
    than a second on two shared cores), and both still import afterwards (dask.distributed runs campaigns)."""
    code = ("import sys; import solvers.simulation; "
            "print(sorted(m for m in ('dask', 'dask.array', 'scipy.fftpack') if m in sys.modules)); "
            "import dask.distributed, scipy.fftpack, pyfftw; print(hasattr(pyfftw, 'FFTW'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["[]", "True"]


def test_a_shipped_controller_checked_by_its_card_is_one_that_loads():
    """validate checks a shipped controller by its name and card; for every shipped name and sensor the card
    says what loading the file says (the same refusal, or a controller)."""
    from jellymission.controllers import SHIPPED, load, shipped_fits

    for name in SHIPPED:
        for sensor in ("pressure_skin", "lagrangian"):
            try:
                loaded = load(name, sensor=sensor)
            except ConfigError as e:
                with pytest.raises(ConfigError) as card:
                    shipped_fits(name, sensor)
                assert str(card.value) == str(e)
                continue
            assert shipped_fits(name, sensor), name
            assert loaded.name == name


def test_seed_ranges_do_not_overlap_and_the_suites_keep_to_them():
    from jellymission.suites.schema import SPLITS, load_suite

    ranges = sorted(seeds.RANGES.items(), key=lambda kv: kv[1].start)
    for (a, ra), (b, rb) in zip(ranges, ranges[1:]):
        assert ra.stop <= rb.start, f"{a} {ra} overlaps {b} {rb}"
    assert set(SPLITS) == set(seeds.SPLITS)
    for path in sorted((ROOT / "missions" / "suites").glob("*.yaml")):
        suite = load_suite(path)
        for family in suite.families:
            for split in SPLITS:
                r = suite.seeds(family, split)
                assert seeds.outside(split, r.start, len(r)) is None, (path.name, family, split)


def test_every_recipe_loads():
    from jellymission.learning import recipe

    for path in sorted((ROOT / "missions" / "recipes").glob("*.yaml")):
        assert recipe.load(path, recipe.kind_of(path)).sections
