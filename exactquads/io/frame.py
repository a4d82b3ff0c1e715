"""Float64 coordinates for files and pictures, and the exact frame behind them.

A point set holds exact rationals of any size; mesh files and pictures hold
float64 numbers.  Two ways to give them floats:

- the *caller's coordinates*, each rounded once to the nearest float64
  (:func:`caller_floats`: infinite beyond the float64 range, zero below it);
  :func:`floats_are_exact` says whether that rounding changed any point;
- the point set's *integer grid* X with its :class:`Frame`, ``caller = offset
  + unit * X`` (:func:`grid_floats`): exact whenever the grid is below 2**53,
  whatever the magnitude or the denominators of the caller's coordinates (a
  3 x 3 grid at 2**1100 is X in 0..2 with offset 2**1100).

Examples
--------
>>> from exactquads.geometry.points import as_point_set
>>> ps = as_point_set([(2**60, 0), (2**60 + 1, 0), (2**60, 1)])
>>> caller_floats(ps)[:, 0].tolist()  # 2**60 + 1 rounds to 2**60: two points merge
[1.152921504606847e+18, 1.152921504606847e+18, 1.152921504606847e+18]
>>> xy, frame = grid_floats(ps)
>>> xy.tolist(), frame.offset[0] == 2**60, frame.unit
([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], True, Fraction(1, 1))
>>> Frame.from_text(frame.to_text()) == frame
True
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.points import PointSet, as_point_set

__all__ = ["Frame", "caller_floats", "floats_are_exact", "grid_floats"]


@dataclass(frozen=True)
class Frame:
    """Caller coordinates from stored ones: ``(x, y) = offset + unit * (X, Y)``, exactly."""

    offset: tuple[Fraction, Fraction]
    unit: Fraction

    def to_text(self) -> str:
        """The frame as one line of JSON with exact decimal or ``p/q`` strings."""
        return json.dumps(
            {"x0": str(self.offset[0]), "y0": str(self.offset[1]), "unit": str(self.unit)}
        )

    @classmethod
    def from_text(cls, text: str) -> Frame:
        """The frame :meth:`to_text` wrote; InputError for anything else."""
        try:
            data = json.loads(text)
            frame = cls((Fraction(data["x0"]), Fraction(data["y0"])), Fraction(data["unit"]))
        except (ValueError, KeyError, TypeError, ZeroDivisionError):
            raise InputError(f"not an exactquads frame: {text[:80]!r}") from None
        if frame.unit <= 0:
            raise InputError(f"not an exactquads frame (unit {frame.unit} <= 0)")
        return frame

    def caller(self, stored: np.ndarray) -> np.ndarray:
        """(N, 2) object array of the exact caller coordinates of `stored` (float64 rows)."""
        rows = [
            [self.offset[0] + self.unit * Fraction(x), self.offset[1] + self.unit * Fraction(y)]
            for x, y in np.asarray(stored, dtype=np.float64).tolist()
        ]
        return np.array(rows, dtype=object).reshape(-1, 2)


def _to_float(value: Fraction) -> float:
    """`value` rounded once to float64; +-inf beyond the float64 range."""
    try:
        return float(value)
    except OverflowError:
        return float("inf") if value > 0 else float("-inf")


def caller_floats(ps: PointSet) -> np.ndarray:
    """(N, 2) float64 caller coordinates of every input point, each rounded once.

    In numpy when the grid is exact in float64 and the unit and offset are
    floats with a power-of-two unit (the scaled sum then rounds once), else
    through exact Fractions.  Never raises: a coordinate beyond the float64
    range is infinite, one below it is zero (or subnormal).
    """
    unit = ps.unit
    power_of_two = unit.numerator & (unit.numerator - 1) == 0 and (
        unit.denominator & (unit.denominator - 1) == 0
    )
    offset = [_to_float(v) for v in ps.offset]
    offset_exact = all(
        np.isfinite(v) and Fraction(v) == w for v, w in zip(offset, ps.offset, strict=True)
    )
    scale = _to_float(unit)
    if ps.float_exact and power_of_two and offset_exact and 0.0 < scale < float("inf"):
        scaled = ps.floats * scale  # exact but for underflow, checked
        if np.all((scaled == 0) == (ps.floats == 0)) and np.isfinite(scaled).all():
            return (scaled + np.array(offset))[ps.inverse]
    distinct = np.array(
        [
            [_to_float(ps.offset[0] + int(x) * unit), _to_float(ps.offset[1] + int(y) * unit)]
            for x, y in ps.ints.tolist()
        ],
        dtype=np.float64,
    ).reshape(-1, 2)
    return distinct[ps.inverse]


def floats_are_exact(ps: PointSet, xy: np.ndarray) -> bool:
    """True iff the float64 rows `xy` are exactly the caller's points of `ps`.

    Compared on the exact normal form of both (same grid, unit and offset),
    so nothing is rounded.
    """
    xy = np.asarray(xy, dtype=np.float64)
    if xy.shape != (ps.n_input, 2) or not np.isfinite(xy).all():
        return False
    if ps.n_input == 0:
        return True
    written = as_point_set(xy)
    return (
        written.unit == ps.unit
        and written.offset == ps.offset
        and np.array_equal(written.inverse, ps.inverse)
        and written.ints.tolist() == ps.ints.tolist()
    )


def grid_floats(ps: PointSet) -> tuple[np.ndarray, Frame] | None:
    """The integer grid X of every input point as float64, with its exact frame;
    None when the grid reaches 2**53 (no float64 frame of this kind holds it)."""
    if not ps.float_exact:
        return None
    return ps.floats[ps.inverse], Frame(ps.offset, ps.unit)
