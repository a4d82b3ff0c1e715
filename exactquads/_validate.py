"""Argument checks shared by the CLI and the public functions.

Each check returns the value in canonical form or raises
:class:`~exactquads.errors.InputError` naming the argument, so a wrong type,
an infinity or an absurd size never surfaces as a raw TypeError,
OverflowError or MemoryError, nor as a run that never ends.  The CLI parses
its text with :func:`parse_integer` / :func:`parse_real` (ASCII digits only)
and then applies the same checks as the functions.

>>> seconds(2)
2.0
>>> seconds(float("inf"))
Traceback (most recent call last):
...
exactquads.errors.InputError: time_limit must be a finite number, got inf
>>> integer("5", "iterations")
Traceback (most recent call last):
...
exactquads.errors.InputError: iterations must be an integer, got str '5'
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np

from exactquads.errors import InputError

__all__ = [
    "MAX_ITERATIONS",
    "MAX_POINTS",
    "MAX_SECONDS",
    "MAX_SEED",
    "MAX_WORKERS",
    "integer",
    "parse_integer",
    "parse_real",
    "real",
    "seconds",
    "seed",
]

#: Longest time budget accepted (7 days): the local search uses its whole
#: budget, so a larger one (1e308, inf) is a run that does not end.
MAX_SECONDS = 7 * 24 * 3600.0
#: Most liftings in one run (each is a 3D Delaunay triangulation).
MAX_ITERATIONS = 1_000_000
#: Seeds are 63-bit (the range of the seeds drawn when none is given).
MAX_SEED = 2**63 - 1
#: Most worker processes.
MAX_WORKERS = 256
#: Most points a generated benchmark set may have.
MAX_POINTS = 10_000_000

_ASCII_INTEGER = re.compile(r"[+-]?[0-9]{1,40}")
_ASCII_REAL = re.compile(
    r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]{1,6})?|[+-]?(inf|infinity|nan)", re.I
)


def _shown(value: Any) -> str:
    text = repr(value)
    return f"{type(value).__name__} {text if len(text) <= 40 else text[:37] + '...'}"


def integer(value: Any, name: str, *, low: int | None = None, high: int | None = None) -> int:
    """`value` as an int in low..high (None: unbounded); bools and floats are refused."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name} must be an integer, got {_shown(value)}")
    value = int(value)
    if low is not None and value < low:
        raise InputError(f"{name} must be at least {low:,}, got {value:,}")
    if high is not None and value > high:
        shown = f"{value:,}" if value.bit_length() < 200 else f"about 2**{value.bit_length() - 1}"
        raise InputError(f"{name} must be at most {high:,}, got {shown}")
    return value


def seed(value: Any, name: str = "seed") -> int | None:
    """None (draw a seed) or an integer in 0..2**63-1."""
    return None if value is None else integer(value, name, low=0, high=MAX_SEED)


def real(value: Any, name: str, *, low: float, high: float, above: bool = False) -> float:
    """`value` as a finite float in [low, high] (`above`: low itself excluded)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise InputError(f"{name} must be a number, got {_shown(value)}")
    number = float(value) if not isinstance(value, int) or abs(value) < 2**1000 else math.inf
    if not math.isfinite(number):
        raise InputError(f"{name} must be a finite number, got {number}")
    if number < low or (above and number == low) or number > high:
        bound = f"above {low:g}" if above else f"at least {low:g}"
        raise InputError(f"{name} must be {bound} and at most {high:g}, got {number:g}")
    return number


def seconds(value: Any, name: str = "time_limit") -> float | None:
    """None (the solver's default budget) or 0..7 days of seconds."""
    if value is None:
        return None
    return real(value, name, low=0.0, high=MAX_SECONDS)


def parse_integer(text: str) -> int:
    """A command-line integer: ASCII digits only (no Arabic-Indic or fullwidth)."""
    if not _ASCII_INTEGER.fullmatch(text.strip()):
        shown = text if len(text) <= 40 else text[:37] + "..."
        raise InputError(f"expected an integer, got {shown!r}")
    return int(text)


def parse_real(text: str) -> float:
    """A command-line number: ASCII digits only; range checks are the caller's."""
    if not _ASCII_REAL.fullmatch(text.strip()):
        shown = text if len(text) <= 40 else text[:37] + "..."
        raise InputError(f"expected a number, got {shown!r}")
    return float(text)
