"""The caller's input as the caller passed it: what the kit's messages quote.

exactquads works on an integer grid (every point is ``offset + ints * unit``);
a message in grid units (a doubled area of 7788445287802241406766947474866176)
or in exact integers for a float the caller wrote as 9.999999999999997e+29
says nothing to the reader.  :class:`CallerPoints` keeps the caller's rows:
an input point is quoted as written (floats by repr, ints, ``p/q``, strings
as given), and a value the kit computes (a midpoint, a crossing, an area) is
written like the input: the float's repr when the input has floats and a
float holds the value exactly, else the exact rational (with its float
value next to it for float input: ``1/9007199254740992 (≈ 1.1102230246251565e-16)``).

Examples
--------
>>> from fractions import Fraction
>>> points = CallerPoints([(1e30, 0.5), (Fraction(1, 3), 2)])
>>> points.point(0), points.point(1)
('(1e+30, 0.5)', '(1/3, 2)')
>>> points.number(Fraction(3, 2)), points.number(Fraction(1, 3))
('1.5', '1/3 (≈ 0.3333333333333333)')
>>> CallerPoints([(0, 0), (1, 2)]).number(Fraction(3, 2))
'3/2'
"""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction
from functools import cached_property
from pathlib import PurePath
from typing import Any

import numpy as np

from exactquads.geometry.points import PointSet, as_point_set

__all__ = ["CallerPoints", "exact_text", "is_float", "listed", "value_text"]


def value_text(value: Any) -> str:
    """One coordinate as the caller wrote it."""
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return str(int(value))
    if isinstance(value, bytes):
        return value.decode(errors="replace").strip()
    if isinstance(value, (str, Decimal, Fraction)):
        return str(value).strip()
    return str(value)


def exact_text(value: Fraction, *, floats: bool) -> str:
    """A computed exact value, written like the input: for float input (`floats`)
    the float's repr when one holds it, else ``p/q`` with its float value;
    for other input an int or ``p/q``."""
    if floats and is_float(value):
        return repr(float(value))
    if value.denominator == 1:
        return str(value.numerator)
    if not floats:
        return str(value)
    try:
        return f"{value} (≈ {float(value)!r})"
    except OverflowError:
        return str(value)


def is_float(value: Fraction) -> bool:
    """Whether a float64 holds `value` exactly."""
    try:
        return Fraction(float(value)) == value
    except OverflowError:
        return False


class CallerPoints:
    """The caller's points: their exact :class:`PointSet` (`ps`), the input as
    given (`input`, a generator read into a list), its (x, y) rows (`rows`,
    None for a file or a PointSet) and whether any coordinate is a float
    (`floats`).  The last two are read only for a message (a passing check
    pays for the PointSet alone)."""

    def __init__(self, points: Any) -> None:
        if not isinstance(points, (np.ndarray, PointSet, str, PurePath)):
            try:
                points = list(points)  # read a generator once, for both uses
            except TypeError:
                pass  # as_point_set names what is wrong
        self.ps = as_point_set(points)
        self.input = points

    @cached_property
    def rows(self) -> list[tuple[Any, ...]] | None:
        return _rows(self.input, self.ps.n_input)

    @cached_property
    def floats(self) -> bool:
        if isinstance(self.input, np.ndarray):
            return self.input.dtype.kind == "f"
        rows = self.rows
        return rows is not None and any(
            isinstance(v, (float, np.floating)) for row in rows for v in row
        )

    def point(self, index: Any) -> str:
        """``(x, y)`` of caller point `index` as given, or "(no such point)"."""
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)):
            return "(no such point)"
        if not 0 <= index < self.ps.n_input:
            return "(no such point)"
        if self.rows is not None:
            x, y = self.rows[int(index)]
            return f"({value_text(x)}, {value_text(y)})"
        return self.exact_point(self.ps.to_exact(int(self.ps.inverse[index])))

    def number(self, value: Fraction) -> str:
        """A computed exact value, written like the input (see :func:`exact_text`)."""
        return exact_text(value, floats=self.floats)

    def exact_point(self, xy: tuple[Fraction, Fraction]) -> str:
        return f"({exact_text(xy[0], floats=self.floats)}, {exact_text(xy[1], floats=self.floats)})"

    def caller(self, distinct: int) -> int:
        """The caller's index of distinct point `distinct` (its first occurrence)."""
        return int(self.ps.original[distinct])

    def area(self, doubled: int) -> Fraction:
        """A doubled area on the integer grid, as an area in the caller's units."""
        return Fraction(doubled) * self.ps.unit**2 / 2

    def source(self) -> Any:
        """The input as given, for a snippet (a PointSet: its exact values)."""
        return self.exact() if isinstance(self.input, PointSet) else self.input

    def exact(self) -> list[tuple[Fraction, Fraction]]:
        """Every caller point's exact value, in the caller's order."""
        return [self.ps.to_exact(int(k)) for k in self.ps.inverse]


def listed(value: Any) -> list[Any]:
    """An answer's table or row as a list, as given (a scalar: a list of itself)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    try:
        return list(value)
    except TypeError:
        return [value]


def _rows(points: Any, count: int) -> list[Any] | None:
    """The caller's (x, y) rows, or None when the input is a file or a PointSet."""
    if isinstance(points, (PointSet, str, PurePath)):
        return None
    rows = points.tolist() if isinstance(points, np.ndarray) else list(points)
    if len(rows) != count or not all(len(row) == 2 for row in rows):
        return None
    return [tuple(row) for row in rows]
