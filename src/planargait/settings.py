"""Typed settings: dataclass fields with their help text, and values checked against their types.

Used by every settings dataclass (``TrainConfig`` and its tables, ``WalkerConfig``),
so that a TOML file, ``--set`` and a command-line flag are checked the same way.
"""

from __future__ import annotations

import math
import types
import typing
from collections.abc import Mapping
from dataclasses import field
from typing import Any

from planargait.errors import InputError


def help_field(default: Any, help: str, **kwargs: Any) -> Any:
    """A dataclass field with its help text (shown by ``planargait train --help``)."""
    if isinstance(default, (dict, list)):
        return field(default_factory=lambda: type(default)(default), metadata={"help": help}, **kwargs)
    return field(default=default, metadata={"help": help}, **kwargs)


def coerce(value: Any, kind: Any, name: str, source: str) -> Any:
    """``value`` as the field type ``kind``: bool, int, float (finite), str, list, tuple (of numbers), dict,
    or a union of them; ``None`` (or the text "none") where the union allows it. Anything else is a
    one-line :class:`InputError` naming the field and the types it takes."""
    union = isinstance(kind, types.UnionType) or typing.get_origin(kind) is typing.Union
    options = typing.get_args(kind) if union else (kind,)
    if type(None) in options and (value is None or (isinstance(value, str) and value.lower() == "none")):
        return None
    for option in options:
        if option is bool and isinstance(value, bool):
            return value
        if option is int and isinstance(value, int) and not isinstance(value, bool):
            return value
        if option is int and isinstance(value, float) and value.is_integer():
            return int(value)
        if option is float and isinstance(value, (int, float)) and not isinstance(value, bool) \
                and math.isfinite(float(value)):
            return float(value)
        if option is str and isinstance(value, str):
            return value
        if option is list and isinstance(value, list):
            return value
        if option is tuple and isinstance(value, (list, tuple)) and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return tuple(float(v) for v in value)
        if option is dict and isinstance(value, Mapping):
            return dict(value)
    if not union:
        type_name = "list of numbers" if kind is tuple else getattr(kind, "__name__", str(kind))
        raise InputError(f"{source}: {name} must be a {type_name} (finite), got {value!r}")
    wanted = " or ".join("none" if o is type(None) else ("a list of numbers" if o is tuple else getattr(o, "__name__", str(o)))
                         for o in options)
    raise InputError(f"{source}: {name} must be {wanted}, got {value!r}")
