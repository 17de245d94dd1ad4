"""Option dataclasses (``PPOConfig``, ``AidConfig``) read from data and from the command line.

Takes a dataclass type and either a dict (a recorded JSON config) or ``NAME=VALUE`` strings (the
``--set`` / ``--aid`` overrides); hands back an instance, or a ``ConfigError`` naming the option and
its value. One set of rules, both ways:

    bool        true/false, 1/0, yes/no, on/off (any case); anything else is an error
    int         an integer (``100000``, ``100_000``, ``1e5``); a fraction is an error
    float       any number
    X | None    ``none`` (any case) or an X
    tuple       comma-separated items of the element type (``64,64``); fixed-size tuples need
                exactly that many
    str         the text as given

A dataclass may list options it no longer has in a ``removed_options`` class variable, mapping each
to the value every run now behaves as: a recorded config with that value still loads (the key is
dropped), any other value is an error pointing at ``REMOVED_DOC``.
"""
from __future__ import annotations

import dataclasses
import types
import typing
from typing import Any, TypeVar

T = TypeVar("T")

REMOVED_DOC = "docs/results/2026-12-13-dropped-options.md"

_TRUE = {"1", "true", "yes", "on"}
_FALSE = {"0", "false", "no", "off"}


class ConfigError(ValueError):
    """A config value or override that cannot be used; the message names the option and value."""


def field_types(cls: type) -> dict[str, Any]:
    """Field name -> resolved type annotation of a dataclass (class variables excluded)."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls)}


def _optional(tp: Any) -> tuple[Any, bool]:
    """(inner type, accepts None) of ``X | None``; other types unchanged."""
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) != 1:
            raise TypeError(f"unsupported option type {tp}")
        return args[0], len(args) < len(typing.get_args(tp))
    return tp, False


def _describe(tp: Any) -> str:
    inner, none_ok = _optional(tp)
    if typing.get_origin(inner) is tuple:
        args = typing.get_args(inner)
        text = (f"comma-separated {args[0].__name__}s" if args[-1] is Ellipsis
                else f"{len(args)} comma-separated {args[0].__name__}s")
    else:
        text = {bool: "true or false", int: "an integer", float: "a number", str: "text"}[inner]
    return text + (" or none" if none_ok else "")


def parse_text(tp: Any, raw: str) -> Any:
    """The value of type ``tp`` that ``raw`` spells (rules in the module docstring); ValueError if none."""
    inner, none_ok = _optional(tp)
    text = raw.strip()
    if none_ok and text.lower() == "none":
        return None
    if inner is bool:
        if text.lower() in _TRUE:
            return True
        if text.lower() in _FALSE:
            return False
        raise ValueError(raw)
    if inner is int:
        try:
            return int(text)
        except ValueError:
            f = float(text)
            if not f.is_integer():
                raise
            return int(f)
    if inner is float:
        return float(text)
    if inner is str:
        return raw
    if typing.get_origin(inner) is tuple:
        args = typing.get_args(inner)
        items = [p for p in text.split(",") if p.strip()]
        if args[-1] is Ellipsis:
            if not items:
                raise ValueError(raw)
            return tuple(parse_text(args[0], p) for p in items)
        if len(items) != len(args):
            raise ValueError(raw)
        return tuple(parse_text(a, p) for a, p in zip(args, items))
    raise TypeError(f"unsupported option type {tp}")


def _from_data(tp: Any, value: Any) -> Any:
    """A JSON value as type ``tp`` (lists become tuples, ints may stand for floats); ValueError if not."""
    inner, none_ok = _optional(tp)
    if value is None:
        if none_ok:
            return None
        raise ValueError(value)
    if inner is bool:
        if isinstance(value, bool):
            return value
    elif inner is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    elif inner is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
    elif inner is str:
        if isinstance(value, str):
            return value
    elif typing.get_origin(inner) is tuple and isinstance(value, (list, tuple)):
        args = typing.get_args(inner)
        elems = [args[0]] * len(value) if args[-1] is Ellipsis else list(args)
        if len(elems) == len(value) and value:
            return tuple(_from_data(a, v) for a, v in zip(elems, value))
    raise ValueError(value)


def from_dict(cls: type[T], data: Any, where: str) -> T:
    """``cls`` from a recorded dict: missing fields take their defaults, unknown ones are an error,
    removed ones load only with the value every run now behaves as. ``where`` names the source."""
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a JSON object of {cls.__name__} fields, got {data!r}")
    d = dict(data)
    for name, kept in getattr(cls, "removed_options", {}).items():
        if name in d and d.pop(name) != kept:
            raise ConfigError(f"{where}: option {name}={data[name]!r} was removed (see {REMOVED_DOC}); "
                              f"only {name}={kept!r}, what every run now does, still loads")
    types_ = field_types(cls)
    unknown = sorted(set(d) - set(types_))
    if unknown:
        raise ConfigError(f"{where}: unknown {cls.__name__} fields {unknown}; fields: {sorted(types_)}")
    values = {}
    for name, value in d.items():
        try:
            values[name] = _from_data(types_[name], value)
        except ValueError:
            raise ConfigError(f"{where}: {name} takes {_describe(types_[name])}, got {value!r}") from None
    try:
        return cls(**values)
    except ValueError as e:  # the dataclass' own checks (__post_init__)
        raise ConfigError(f"{where}: {e}") from None


def override(obj: T, item: str, flag: str) -> T:
    """``obj`` with one ``NAME=VALUE`` override applied (``flag`` names the option it came from, e.g.
    ``--set``, for the error message)."""
    name, eq, raw = item.partition("=")
    name = name.strip()
    if not eq:
        raise ConfigError(f"{flag} {item!r}: expected NAME=VALUE")
    types_ = field_types(type(obj))
    if name in getattr(type(obj), "removed_options", {}):
        raise ConfigError(f"{flag} {item}: option {name!r} was removed (see {REMOVED_DOC})")
    if name not in types_:
        raise ConfigError(f"{flag} {item}: unknown option {name!r}; options: {', '.join(sorted(types_))}")
    try:
        value = parse_text(types_[name], raw)
    except ValueError:
        raise ConfigError(f"{flag} {item}: {name} takes {_describe(types_[name])}, got {raw!r}") from None
    try:
        return dataclasses.replace(obj, **{name: value})
    except ValueError as e:  # the dataclass' own checks (__post_init__)
        raise ConfigError(f"{flag} {item}: {e}") from None
