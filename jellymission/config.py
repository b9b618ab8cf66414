"""Settings as typed models, each field declared once with its default, bounds and meaning; recipe files,
cards and the command line all read them from there.

    class SACConfig(Settings):
        gamma: float = Field(0.95, description="discount per decision", gt=0, lt=1)

`build` makes a model from a mapping (a recipe's section, a card's record, command-line values): an unknown
key, a wrong type or a value out of bounds is one ConfigError `section.key: message`. `add_flags` makes one
`--section.name` flag per field (train, fit-map, finetune: only what is given overrides the recipe);
`add_options` makes a command's own flags (`--periods`, positional arguments) from its options model, and
`options` reads them back into the model. Flags follow the field: a bool that defaults to False is
`--name`, one that defaults to True is `--no-name`; a list takes one or more values; a Literal gives the
choices. A field's `json_schema_extra` may say `positional` (True, or an argparse nargs), `flag` (another
flag name), `group` (a mutually exclusive group) or `metavar`.

This module imports no solver, torch or numba, so that the command line builds its parser quickly.
"""

from __future__ import annotations

import argparse
import types
import typing
from pathlib import Path
from typing import Any, ClassVar

from pydantic import BaseModel, ConfigDict, ValidationError
from pydantic_core import PydanticUndefined

from .errors import ConfigError

_SIGNS = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}


class Settings(BaseModel):
    """A frozen group of settings; building one with a bad value raises one ConfigError naming the field."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    # options that were removed, with the value the code now always has: records (cards) that carry them
    # with that value still load, any other value is refused by from_record
    retired: ClassVar[dict[str, Any]] = {}

    def __init__(self, **values: Any) -> None:
        try:
            super().__init__(**values)
        except ValidationError as e:
            raise _FieldError(*_located(type(self), e)) from None

    def replace(self, **changes: Any):
        """A copy with `changes`, validated as the model is."""
        return build(type(self), {**self.model_dump(), **changes})

    @classmethod
    def from_record(cls, values: dict, section: str | None = None):
        """The settings a card recorded, less the retired options it holds at the value now built in."""
        kept = dict(values)
        for name, value in cls.retired.items():
            if name in kept and name not in cls.model_fields:
                if kept[name] != value:
                    where = f"{section}." if section else ""
                    raise ConfigError(f"{where}{name}: the option was removed (it is always {value!r} now), "
                                      f"this record has {kept[name]!r}")
                del kept[name]
        return build(cls, kept, section)


def build(cls: type[Settings], values: dict, section: str | None = None, flags: bool = False):
    """`cls` from a mapping; a bad value is one ConfigError `section.key: message` (`--key: message` with
    `flags`, for a command's own options)."""
    try:
        return cls.model_validate(dict(values))
    except ValidationError as e:
        message = _message(cls, e, flags)
        raise ConfigError(f"{section}.{message}" if section else message) from None


class _FieldError(ConfigError):
    """A model's own error, `key: message`, kept apart so that build() can name the key as a flag."""

    def __init__(self, loc: list[str], message: str):
        self.loc, self.message = loc, message
        super().__init__(f"{'.'.join(loc)}: {message}" if loc else message)


def _located(cls: type[BaseModel], e: ValidationError) -> tuple[list[str], str]:
    """The first error's key path and message: bounds as `must be >= 1, got 0`, unknown keys with the known ones."""
    err = e.errors(include_url=False)[0]
    loc, kind, ctx = [str(p) for p in err["loc"]], err["type"], err.get("ctx") or {}
    if isinstance(ctx.get("error"), _FieldError):  # raised by the model's own __init__ during validation
        return loc + ctx["error"].loc, ctx["error"].message
    if kind in _SIGNS:
        limit = next(iter(ctx.values()))
        return loc, f"must be {_SIGNS[kind]} {limit:g}, got {err['input']!r}"
    if kind == "extra_forbidden":
        return loc, f"unknown key (known: {', '.join(cls.model_fields)})"
    return loc, err["msg"].removeprefix("Value error, ")


def _message(cls: type[BaseModel], e: ValidationError, flags: bool = False) -> str:
    """The first error as `key: message` (the key as its flag with `flags`)."""
    loc, message = _located(cls, e)
    if flags and loc and loc[0] in cls.model_fields:
        loc[0] = _flag(cls.model_fields[loc[0]], loc[0])
    return f"{'.'.join(loc)}: {message}" if loc else message


def _shown(value: Any) -> str:
    if isinstance(value, (list, tuple)):
        return " ".join(_shown(v) for v in value)
    return f"{value:g}" if isinstance(value, float) else str(value)


def _parts(annotation: Any) -> tuple[Any, bool]:
    """(the type inside Optional[...], whether it is a list)."""
    args = typing.get_args(annotation)
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        inner = [a for a in args if a is not type(None)]
        if len(inner) == 1:
            return _parts(inner[0])
        return str, False  # a union of shapes (3.2 or [3.2, 4.8]): the model parses the text
    if typing.get_origin(annotation) in (list, tuple):
        return (args[0] if args else str), True
    return annotation, False


def _argparse_type(kind: Any) -> dict:
    if typing.get_origin(kind) is typing.Literal:
        choices = list(typing.get_args(kind))
        return {"choices": choices, "type": type(choices[0])}
    if kind in (int, float, str, Path):
        return {"type": kind}
    return {"type": str}  # the model's own validator reads the text


def _extra(field) -> dict:
    return field.json_schema_extra if isinstance(field.json_schema_extra, dict) else {}


def _flag(field, name: str) -> str:
    extra = _extra(field)
    if "flag" in extra:
        return extra["flag"]
    if isinstance(default_of(field), bool) and default_of(field):
        return f"--no-{name.replace('_', '-')}"
    return f"--{name.replace('_', '-')}"


def default_of(field) -> Any:
    """A model field's default (PydanticUndefined when it has none)."""
    return PydanticUndefined if field.is_required() else field.get_default(call_default_factory=True)


def _help(field, value: Any) -> str:
    text = field.description or ""
    if value is PydanticUndefined or value is None or isinstance(value, bool) or value == []:
        return text
    return f"{text} (default {_shown(value)})" if text else f"default {_shown(value)}"


def add_flags(parser: argparse.ArgumentParser, cls: type[Settings], section: str, skip: tuple[str, ...] = (),
              other: type[Settings] | None = None, other_name: str = "") -> None:
    """One flag --SECTION.NAME per field, its help and default from the field; unset flags stay None, so that
    only what was given overrides a recipe. `other`: a model of the same section whose defaults differ
    (the route policy's SAC), named in the help where they do."""
    group = parser.add_argument_group(f"{section} settings ({cls.__name__})")
    for name, field in cls.model_fields.items():
        if name in skip:
            continue
        flag, value = f"--{section}.{name.replace('_', '-')}", default_of(field)
        text = field.description or ""
        shown = "none" if value is None else _shown(value)
        if other is not None and name in other.model_fields and default_of(other.model_fields[name]) != value:
            shown += f"; {other_name} {_shown(default_of(other.model_fields[name]))}"
        text = f"{text} (default {shown})"
        kind, many = _parts(field.annotation)
        if kind is bool:
            group.add_argument(flag, dest=f"{section}.{name}", action=argparse.BooleanOptionalAction, default=None,
                               help=text)
            continue
        parse = _argparse_type(kind)
        if _optional(field.annotation):  # "none" sets it to None (given() reads the marker back)
            parse = {"type": _or_none(parse["type"])}
        group.add_argument(flag, dest=f"{section}.{name}", default=None, metavar=name.upper(), help=text,
                           **({"nargs": "+"} if many else {}), **parse)


def given(args: argparse.Namespace, section: str) -> dict:
    """The flags of `section` given on the command line, by field name ("none" given is None)."""
    prefix = f"{section}."
    return {k[len(prefix):]: None if v is _NONE else v for k, v in vars(args).items()
            if k.startswith(prefix) and v is not None}


class _NoneGiven:
    def __repr__(self) -> str:
        return "none"


_NONE = _NoneGiven()


def _optional(annotation: Any) -> bool:
    return typing.get_origin(annotation) in (typing.Union, types.UnionType) and type(None) in typing.get_args(annotation)


def _or_none(kind):
    def parse(text: str):
        return _NONE if text.lower() in ("none", "null") else kind(text)
    parse.__name__ = getattr(kind, "__name__", "value")  # argparse names the type in its error messages
    return parse


def add_options(parser: argparse.ArgumentParser, cls: type[Settings]) -> None:
    """A command's own flags and arguments, one per field of its options model, with the field's help and
    default; `options(cls, args)` reads them back."""
    groups: dict[str, Any] = {}
    for name, field in cls.model_fields.items():
        extra, value = _extra(field), default_of(field)
        kind, many = _parts(field.annotation)
        kwargs: dict[str, Any] = {"help": _help(field, value)}
        if "metavar" in extra:
            kwargs["metavar"] = extra["metavar"]
        if extra.get("positional"):
            nargs = extra["positional"]
            if nargs is not True:
                kwargs["nargs"] = nargs
            elif many:
                kwargs["nargs"] = "+"
            if value is not PydanticUndefined:
                kwargs["default"] = value
            parser.add_argument(name, **kwargs, **_argparse_type(kind))
            continue
        where = parser
        if "group" in extra:
            if extra["group"] not in groups:
                groups[extra["group"]] = parser.add_mutually_exclusive_group()
            where = groups[extra["group"]]
        if kind is bool:
            action = "store_false" if value is True else "store_true"
            where.add_argument(_flag(field, name), dest=name, action=action, **kwargs)
            continue
        if value is PydanticUndefined:
            kwargs["required"] = True
        else:
            kwargs["default"] = value
        if many:
            kwargs["nargs"] = "+"
        where.add_argument(_flag(field, name), dest=name, **kwargs, **_argparse_type(kind))
    parser.set_defaults(options=cls)


def options(cls: type[Settings], args: argparse.Namespace):
    """The command's options model from its parsed flags; a bad value is one ConfigError `--flag: message`."""
    values = {k: v for k, v in vars(args).items() if k in cls.model_fields}
    return build(cls, values, flags=True)
