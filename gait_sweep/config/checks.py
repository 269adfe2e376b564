"""The config error and the value checks every schema uses: each names the dotted field it rejects."""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Sequence


class ConfigError(ValueError):
    """A config value is missing or malformed; the message names the file and the field."""


def _value(obj: Any, name: str) -> Any:
    return getattr(obj, name)


def finite(group: str, obj: Any, *names: str) -> None:
    """Every listed number is finite (no .nan, .inf)."""
    for n in names:
        v = _value(obj, n)
        if isinstance(v, float) and not math.isfinite(v):
            raise ConfigError(f"{group}.{n}: must be a finite number, got {v}")


def finite_tree(where: str, obj: Any) -> None:
    """Every number anywhere in a schema object (dataclass fields, lists, dicts) is finite: .nan and
    .inf never reach training, whatever field they sit in."""
    if dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            finite_tree(f"{where}.{f.name}", getattr(obj, f.name))
    elif isinstance(obj, dict):
        for k, v in obj.items():
            finite_tree(f"{where}.{k}", v)
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            finite_tree(f"{where}[{i}]", v)
    elif isinstance(obj, float) and not math.isfinite(obj):
        raise ConfigError(f"{where}: must be a finite number, got {obj}")


def positive(group: str, obj: Any, *names: str) -> None:
    finite(group, obj, *names)
    for n in names:
        if not _value(obj, n) > 0:
            raise ConfigError(f"{group}.{n}: must be > 0, got {_value(obj, n)}")


def non_negative(group: str, obj: Any, *names: str) -> None:
    finite(group, obj, *names)
    for n in names:
        if _value(obj, n) < 0:
            raise ConfigError(f"{group}.{n}: must be >= 0, got {_value(obj, n)}")


def at_least_one(group: str, obj: Any, *names: str) -> None:
    for n in names:
        if _value(obj, n) < 1:
            raise ConfigError(f"{group}.{n}: must be >= 1, got {_value(obj, n)}")


def unit_interval(group: str, obj: Any, *names: str, closed_low: bool = False) -> None:
    """Each value lies in (0, 1] (or [0, 1] with closed_low)."""
    for n in names:
        v = _value(obj, n)
        ok = (0.0 <= v <= 1.0) if closed_low else (0.0 < v <= 1.0)
        if not ok:
            raise ConfigError(f"{group}.{n}: must be in {'[' if closed_low else '('}0, 1], got {v}")


def one_of(group: str, obj: Any, name: str, options: Sequence[str]) -> None:
    v = _value(obj, name)
    if v not in options:
        listed = ", ".join(repr(o) for o in options)
        raise ConfigError(f"{group}.{name}: one of {listed}, got {v!r}")


def vector(where: str, value: Sequence[float], n: int) -> None:
    if len(value) != n:
        raise ConfigError(f"{where}: expected {n} numbers, got {len(value)} ({list(value)})")
