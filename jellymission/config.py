"""Settings as frozen dataclasses, each declared once with its default, bounds and meaning; the command
line (flags and their help), recipe files and cards all read them from there.

    @dataclass(frozen=True)
    class SACConfig:
        gamma: float = setting(0.99, "discount per decision", gt=0, lt=1)
        def __post_init__(self): check(self)
"""

from __future__ import annotations

import argparse
import dataclasses
import operator
from typing import Any

from pydantic import TypeAdapter, ValidationError

from .errors import ConfigError

_BOUNDS = {"gt": (operator.gt, ">"), "ge": (operator.ge, ">="), "lt": (operator.lt, "<"), "le": (operator.le, "<=")}


def setting(default: Any, help: str, **bounds: float):
    """A dataclass field with its meaning (and unit) and bounds: gt, ge, lt, le."""
    return dataclasses.field(default=default, metadata={"help": help, **bounds})


def check(obj: Any, section: str | None = None) -> None:
    """Every bounded field of `obj` within its bounds, else one ConfigError naming it."""
    where = f"{section}." if section else ""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        for key, (op, sign) in _BOUNDS.items():
            if key in f.metadata and value is not None and not op(value, f.metadata[key]):
                raise ConfigError(f"{where}{f.name}: must be {sign} {f.metadata[key]:g}, got {value!r}")


def build(cls: type, values: dict, section: str):
    """`cls` from a mapping (a recipe's section, command-line overrides): unknown keys, wrong types and
    values out of bounds are one ConfigError naming `section.key`."""
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - names)
    if unknown:
        raise ConfigError(f"{section}.{unknown[0]}: unknown key (known: {', '.join(sorted(names))})")
    try:
        obj = TypeAdapter(cls).validate_python(dict(values), strict=False)
    except ValidationError as e:
        err = e.errors(include_url=False)[0]
        where, message = ".".join(str(p) for p in err["loc"]), err["msg"].removeprefix("Value error, ")
        raise ConfigError(f"{section}.{where}: {message}" if where else f"{section}.{message}") from None
    except ConfigError as e:  # raised by the class's own checks, naming the field
        raise ConfigError(f"{section}.{e}") from None
    return obj


def add_flags(parser: argparse.ArgumentParser, cls: type, section: str, skip: tuple[str, ...] = ()) -> None:
    """One flag --SECTION.NAME per field, its help and default from the field; unset flags stay None, so
    that only what was given overrides a recipe."""
    group = parser.add_argument_group(f"{section} settings ({cls.__name__})")
    for f in dataclasses.fields(cls):
        if f.name in skip:
            continue
        flag = f"--{section}.{f.name.replace('_', '-')}"
        text = f"{f.metadata.get('help', '')} (default {f.default})"
        if isinstance(f.default, bool):
            group.add_argument(flag, dest=f"{section}.{f.name}", action=argparse.BooleanOptionalAction, default=None,
                               help=text)
        else:
            kind = next(k for name, k in (("float", float), ("int", int), ("str", str)) if str(f.type).startswith(name))
            group.add_argument(flag, dest=f"{section}.{f.name}", type=kind, default=None, metavar=f.name.upper(),
                               help=text)


def given(args: argparse.Namespace, section: str) -> dict:
    """The flags of `section` given on the command line, by field name."""
    prefix = f"{section}."
    return {k[len(prefix):]: v for k, v in vars(args).items() if k.startswith(prefix) and v is not None}
