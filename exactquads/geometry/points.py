"""Exact point input: parse numbers and files, normalise to integer coordinates.

Every value is converted to a :class:`fractions.Fraction` without rounding
(``"0.1"`` is 1/10, a Python float is its exact binary value).  The distinct
points are then translated and scaled onto a common integer grid, which keeps
every orientation question intact and lets the predicates work on integers.

Examples
--------
>>> from exactquads.geometry.points import as_point_set
>>> ps = as_point_set([("0.1", 0), (0.5, "1/3"), (0, 0), ("0.1", 0)])
>>> ps.ints.tolist()
[[3, 0], [15, 10], [0, 0]]
>>> ps.merged
((0, 3),)
>>> ps.to_exact(1)
(Fraction(1, 2), Fraction(1, 3))
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from decimal import Decimal
from fractions import Fraction
from functools import cached_property
from numbers import Rational
from pathlib import Path
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.kernel import FLOAT_COORDINATES, INT64_COORDINATES

__all__ = [
    "PointSet",
    "as_point_set",
    "index_rows",
    "load_points",
    "read_table",
    "to_fraction",
]

_NUMBER = re.compile(
    r"""[+-]?(
        \d+(\.\d*)?([eE][+-]?\d+)?   # 12, 1.5, 1e-3
      | \.\d+([eE][+-]?\d+)?         # .5
      | \d+\s*/\s*\d+                # 1/3
    )""",
    re.VERBOSE | re.ASCII,  # ASCII digits only: int() would also read Arabic-Indic ones
)
#: Largest decimal exponent accepted ("1e10000"): 10**exponent is built exactly,
#: and an exponent of a billion would take hours and gigabytes.
MAX_EXPONENT = 10_000
_EXPONENT = re.compile(r"[eE]([+-]?[0-9]+)$")
#: Largest points file read, in bytes (1 GiB, some 50 million points): the bound
#: that keeps an endless or special file (/dev/zero, a pipe) from eating memory.
MAX_INPUT_BYTES = 2**30
_CHUNK = 2**20
_SPECIAL = re.compile(r"[+-]?(nan|inf|infinity)", re.IGNORECASE)


def to_fraction(value: Any, *, where: str = "value") -> Fraction:
    """Convert one number exactly to a Fraction, or raise InputError naming `where`.

    Accepts int, float (its exact binary value), Fraction, Decimal, numpy
    scalars, sympy rationals/integers/floats and numeric strings ("0.1",
    "1/3", "-2.5e-3").  NaN, infinities, booleans and text that is not a
    number are rejected.
    """
    if isinstance(value, (bool, np.bool_)):
        raise InputError(f"{where}: a boolean is not a coordinate")
    if isinstance(value, (int, np.integer)):
        return Fraction(int(value))
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            raise InputError(f"{where}: {value!r} is not a finite number")
        return Fraction(*value.as_integer_ratio())  # exact, also for np.longdouble
    if isinstance(value, Fraction):
        return value
    if isinstance(value, Decimal):
        if not value.is_finite():
            raise InputError(f"{where}: {value!r} is not a finite number")
        exponent = value.as_tuple().exponent
        assert isinstance(exponent, int)
        _check_exponent(max(abs(exponent), abs(value.adjusted())), str(value), where)
        return Fraction(value)
    if getattr(value, "is_Rational", False):  # sympy Integer / Rational
        return Fraction(int(value.p), int(value.q))
    if getattr(value, "is_Float", False):  # sympy Float: exact binary value
        if not value.is_finite:
            raise InputError(f"{where}: {value} is not a finite number")
        import sympy

        rational = sympy.Rational(value)
        return Fraction(int(rational.p), int(rational.q))
    if isinstance(value, Rational):
        return Fraction(value.numerator, value.denominator)
    if isinstance(value, (str, bytes, np.str_)):
        text = value.decode("ascii", "replace") if isinstance(value, bytes) else str(value)
        return _parse_number(text.strip(), where)
    raise InputError(f"{where}: cannot read {type(value).__name__} {value!r} as a number")


def _parse_number(text: str, where: str) -> Fraction:
    try:
        return _parse_finite(text, where)
    except ValueError as error:  # int() refuses over sys.get_int_max_str_digits() digits
        if isinstance(error, InputError):
            raise
        shown = text if len(text) <= 40 else text[:37] + "..."
        raise InputError(f"{where}: {shown!r} has too many digits ({error})") from None


def _parse_finite(text: str, where: str) -> Fraction:
    if _NUMBER.fullmatch(text):
        if "/" in text:
            numerator, denominator = text.split("/")
            if int(denominator) == 0:
                raise InputError(f"{where}: zero denominator in {text!r}")
            return Fraction(int(numerator), int(denominator))
        exponent = _EXPONENT.search(text)
        if exponent:
            _check_exponent(abs(int(exponent.group(1))), text, where)
        return Fraction(text)
    if _SPECIAL.fullmatch(text):
        raise InputError(f"{where}: {text!r} is not a finite number")
    shown = text if len(text) <= 40 else text[:37] + "..."
    raise InputError(f"{where}: {shown!r} is not a number")


def _check_exponent(exponent: int, text: str, where: str) -> None:
    if exponent > MAX_EXPONENT:
        shown = text if len(text) <= 40 else text[:37] + "..."
        raise InputError(
            f"{where}: {shown!r} has a decimal exponent beyond {MAX_EXPONENT}, too large to"
            " convert exactly"
        )


@dataclass(frozen=True, eq=False)
class PointSet:
    """Distinct points on a common integer grid, with the way back to the input.

    Attributes
    ----------
    ints
        (n, 2) integer coordinates of the distinct points, all >= 0: int64 when
        every value is below 2**62, else an object array of Python ints.
        Input point ``original[k]`` equals ``offset + ints[k] * unit``.
    floats
        float64 copy of `ints` (exact iff `float_exact`; inf where a value is
        beyond the float64 range, about 1.8e308).
    float_exact
        True iff every integer coordinate is below 2**53.
    int64_safe
        True iff every integer coordinate is below 2**30, so int64 orientation
        determinants cannot overflow.
    unit, offset
        Exact scale and translation back to the caller's coordinates.
    original
        (n,) caller's index of each distinct point (its first occurrence).
    inverse
        (N,) distinct point of each of the caller's N points.
    merged
        Groups of caller indices that were equal and merged (each sorted).
    """

    ints: np.ndarray
    floats: np.ndarray
    float_exact: bool
    int64_safe: bool
    unit: Fraction
    offset: tuple[Fraction, Fraction]
    original: np.ndarray
    inverse: np.ndarray
    merged: tuple[tuple[int, ...], ...]

    @property
    def n(self) -> int:
        """Number of distinct points."""
        return len(self.ints)

    @property
    def n_input(self) -> int:
        """Number of points the caller gave (duplicates included)."""
        return len(self.inverse)

    @cached_property
    def distinct_view(self) -> PointSet:
        """The same points whose indices are read as distinct rows.

        At the public functions a PointSet's indices are its caller's rows (its
        `merged` groups say which rows are one point); this view has no merged
        groups, so indices pass as distinct rows, while `original` and
        `inverse` still lead back to the caller (per-input heights keep
        working).  The library passes it where it works on distinct-point
        indices (see :class:`exactquads.quads.validity.CallerRows`)."""
        return replace(self, merged=()) if self.merged else self

    @cached_property
    def dense_ranks(self) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
        """Per axis, the distinct coordinate values (sorted) and each point's rank among
        them: ``((x_values, x_rank), (y_values, y_rank))``, computed once (read-only).

        Ranks preserve order exactly, so they are an injective float-safe image of
        the points and the rank space in which tiles are cut."""
        axes = []
        for column in (0, 1):
            values, rank = np.unique(self.ints[:, column], return_inverse=True)
            rank = rank.ravel().astype(np.int64)
            values.setflags(write=False)
            rank.setflags(write=False)
            axes.append((values, rank))
        return axes[0], axes[1]

    def to_exact(self, k: int) -> tuple[Fraction, Fraction]:
        """Exact caller coordinates of distinct point `k`."""
        x, y = self.ints[k]
        return (self.offset[0] + int(x) * self.unit, self.offset[1] + int(y) * self.unit)

    def exact_ints(self) -> list[tuple[int, int]]:
        """The integer coordinates as Python ints (for exact scalar code)."""
        return [(int(x), int(y)) for x, y in self.ints.tolist()]

    def require(self, minimum: int, *, what: str = "quadrangulation") -> PointSet:
        """Raise InputError unless there are at least `minimum` distinct points."""
        if self.n < minimum:
            raise InputError(
                f"a {what} needs at least {minimum} distinct points, got {self.n}"
                + (f" ({self.n_input} before merging duplicates)" if self.merged else "")
            )
        return self


def as_point_set(points: Any, *, duplicates: str = "merge") -> PointSet:
    """Normalise any accepted point input to a :class:`PointSet`.

    Parameters
    ----------
    points
        A PointSet (returned as is), a path (str or Path) to a points file, an
        (N, 2) numpy array, or a sequence of (x, y) pairs of exact numbers.
    duplicates
        "merge" (default: equal points become one, reported in ``merged``) or
        "error" (raise InputError naming the first equal pair).
    """
    if duplicates not in ("merge", "error"):
        raise InputError(f"duplicates must be 'merge' or 'error', not {duplicates!r}")
    if isinstance(points, PointSet):
        if duplicates == "error" and points.merged:
            a, b = points.merged[0][:2]
            raise InputError(f"points {a} and {b} are equal (duplicates='error')")
        return points
    if isinstance(points, (str, Path)):
        return as_point_set(load_points(points), duplicates=duplicates)
    numerators, unit, offset = _to_grid(points)
    return _deduplicate(numerators, unit, offset, duplicates)


def _to_grid(points: Any) -> tuple[np.ndarray, Fraction, tuple[Fraction, Fraction]]:
    """Exact (N, 2) integers X >= 0 with points == offset + X * unit."""
    if isinstance(points, np.ndarray) and points.dtype.kind in "iu" and points.ndim == 2:
        _check_shape(points.shape)
        return _integer_grid(_wide_ints(points), Fraction(1))
    if (
        isinstance(points, np.ndarray)
        and points.dtype.kind == "f"
        and points.dtype.itemsize <= 8  # longdouble would round in float64
        and points.ndim == 2
    ):
        _check_shape(points.shape)
        return _float_grid(points.astype(np.float64))
    rows = _as_rows(points)
    fractions = [
        (to_fraction(x, where=f"point {i}, x"), to_fraction(y, where=f"point {i}, y"))
        for i, (x, y) in enumerate(rows)
    ]
    denominator = math.lcm(*(v.denominator for row in fractions for v in row))
    ints = np.array(
        [[int(x * denominator), int(y * denominator)] for x, y in fractions], dtype=object
    )
    return _integer_grid(ints, Fraction(1, denominator))


def _wide_ints(array: np.ndarray) -> np.ndarray:
    """int64 copy of an integer array when translating it cannot overflow, else Python ints.

    Narrow dtypes (int8..int32) must be widened: the predicates multiply
    coordinates and rely on int64 products.
    """
    low, high = int(array.min()), int(array.max())
    if -(2**62) <= low and high < 2**62:
        return array.astype(np.int64)
    return array.astype(object)


def _check_shape(shape: tuple[int, ...]) -> None:
    if shape[0] == 0:
        raise InputError("no points given (empty input)")
    if shape[1] != 2:
        raise InputError(f"points must have 2 coordinates each, got an array of shape {shape}")


def _as_rows(points: Any) -> list[Sequence[Any]]:
    if isinstance(points, np.ndarray):
        if points.ndim != 2:
            raise InputError(f"points must be an (N, 2) array, got shape {points.shape}")
        points = points.tolist()
    if not isinstance(points, Iterable):
        raise InputError(f"points must be a sequence of (x, y) pairs, not {type(points).__name__}")
    rows = list(points)
    if not rows:
        raise InputError("no points given (empty input)")
    for i, row in enumerate(rows):
        if isinstance(row, (str, bytes)) or not isinstance(row, Iterable):
            raise InputError(f"point {i}: expected an (x, y) pair, got {row!r}")
        row = tuple(row)
        if len(row) != 2:
            raise InputError(f"point {i}: expected 2 coordinates, got {len(row)}")
        rows[i] = row
    return rows


def _float_grid(values: np.ndarray) -> tuple[np.ndarray, Fraction, tuple[Fraction, Fraction]]:
    """Exact binary expansion of float64 values, vectorised with frexp."""
    bad = ~np.isfinite(values)
    if bad.any():
        i, j = map(int, np.argwhere(bad)[0])
        raise InputError(f"point {i}, {'xy'[j]}: {values[i, j]!r} is not a finite number")
    mantissa, exponent = np.frexp(values)
    significand = (mantissa * 2.0**53).astype(np.int64)  # exact: 53-bit integers
    exponent = exponent.astype(np.int64) - 53
    nonzero = significand != 0
    low = int(exponent[nonzero].min()) if nonzero.any() else 0
    shift = np.where(nonzero, exponent - low, 0)
    if int(shift.max()) + 54 < 63:
        ints = significand << shift
    else:
        ints = np.array(
            [
                [int(s) << int(k) for s, k in zip(r, t, strict=True)]
                for r, t in zip(significand.tolist(), shift.tolist(), strict=True)
            ],
            dtype=object,
        )
    return _integer_grid(ints, Fraction(2) ** low)


def _integer_grid(
    ints: np.ndarray, unit: Fraction
) -> tuple[np.ndarray, Fraction, tuple[Fraction, Fraction]]:
    """Translate to a zero minimum and divide out the common factor."""
    low = ints.min(axis=0)
    shifted = ints - low
    g = math.gcd(*(int(v) for v in np.unique(shifted.ravel())[:1000].tolist()))
    if g > 1:
        g = math.gcd(g, *(int(v) for v in shifted.ravel().tolist()))
    if g > 1:
        shifted = shifted // g
    offset = (int(low[0]) * unit, int(low[1]) * unit)
    # g == 0: all points equal; the unit is then arbitrary, make it 1 for every input form
    return shifted, unit * g if g else Fraction(1), offset


def _deduplicate(
    ints: np.ndarray, unit: Fraction, offset: tuple[Fraction, Fraction], duplicates: str
) -> PointSet:
    top = int(ints.max()) if len(ints) else 0
    if ints.dtype == object and top < 2**62:
        ints = ints.astype(np.int64)
    if ints.dtype == object:
        first: dict[tuple[int, int], int] = {}
        inverse_list = [first.setdefault((int(x), int(y)), len(first)) for x, y in ints.tolist()]
        inverse = np.array(inverse_list, dtype=np.int64)
    else:
        _, first_index, inverse = np.unique(ints, axis=0, return_index=True, return_inverse=True)
        # renumber distinct points by first occurrence, so order follows the input
        order = np.argsort(first_index, kind="stable")
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        inverse = rank[inverse.ravel()]
    n = int(inverse.max()) + 1
    original = np.full(n, len(inverse), dtype=np.int64)
    np.minimum.at(original, inverse, np.arange(len(inverse), dtype=np.int64))
    distinct = ints[original]
    merged: tuple[tuple[int, ...], ...] = ()
    if n < len(inverse):
        order = np.argsort(inverse, kind="stable")
        groups = np.split(order, np.cumsum(np.bincount(inverse))[:-1])
        merged = tuple(tuple(int(i) for i in g) for g in groups if len(g) > 1)
        if duplicates == "error":
            a, b = merged[0][:2]
            raise InputError(f"points {a} and {b} are equal (duplicates='error')")
    floats = _float_copy(distinct)
    return PointSet(
        ints=distinct,
        floats=floats,
        float_exact=top < FLOAT_COORDINATES,
        int64_safe=top < INT64_COORDINATES,
        unit=unit,
        offset=offset,
        original=original,
        inverse=inverse.astype(np.int64),
        merged=merged,
    )


def _float_copy(ints: np.ndarray) -> np.ndarray:
    """Nearest float64 of each integer; beyond the float64 range, inf."""
    if ints.dtype != object:
        return ints.astype(np.float64)
    huge = 2**1024
    return np.array(
        [[float(v) if v < huge else math.inf for v in row] for row in ints.tolist()],
        dtype=np.float64,
    ).reshape(ints.shape)


def index_rows(rows: Any, width: int, *, count: int, what: str = "quad") -> np.ndarray:
    """Rows of point indices as an (m, width) int64 array, each in 0..count-1.

    The one check every module that takes quads, triangles or tetrahedra uses;
    InputError names the row, the position and the bad value.
    """
    try:
        array = np.asarray(rows)
    except (TypeError, ValueError) as error:
        raise InputError(f"{what}s: not an array of point indices ({error})") from None
    if array.size == 0:
        return np.zeros((0, width), dtype=np.int64)
    if array.ndim != 2 or array.shape[1] != width:
        raise InputError(
            f"{what}s must be an (m, {width}) array of point indices, got shape {array.shape}"
        )
    if array.dtype.kind not in "iu":
        raise InputError(f"{what}s must hold integer point indices, got dtype {array.dtype}")
    array = array.astype(np.int64)
    bad = (array < 0) | (array >= count)
    if bad.any():
        row, column = map(int, np.argwhere(bad)[0])
        raise InputError(
            f"{what} {row}, position {column}: index {int(array[row, column])} is outside "
            f"0..{count - 1} (there are {count} points)"
        )
    return array


# --------------------------------------------------------------------------- files


def read_table(source: str | Path, *, columns: int) -> list[tuple[Fraction, ...]]:
    """Read a text or CSV file of `columns` exact numbers a row.

    Text: one row a line, values split by whitespace or commas, ``#`` starts a
    comment, blank lines are skipped.  Errors name the file and line.
    """
    path = Path(source)
    return _table_rows(path, _read_text(path), columns)


def _table_rows(path: Path, text: str, columns: int) -> list[tuple[Fraction, ...]]:
    rows: list[tuple[Fraction, ...]] = []
    lines = _csv_lines(text, path) if path.suffix.lower() == ".csv" else _text_lines(text)
    for number, fields in lines:
        if len(fields) != columns:
            raise InputError(f"{path}:{number}: expected {columns} values, got {len(fields)}")
        rows.append(
            tuple(
                to_fraction(v, where=f"{path}:{number}, column {k + 1}")
                for k, v in enumerate(fields)
            )
        )
    if not rows:
        raise InputError(f"{path}: no data rows (empty input)")
    return rows


def _read_bytes(path: Path) -> bytes:
    """The bytes of a text input, at most MAX_INPUT_BYTES, read in chunks so an
    endless or binary stream is refused early.  Other OS errors (permission,
    I/O) propagate: they are the system's, not the input's."""
    try:
        with open(path, "rb") as handle:
            if os.fstat(handle.fileno()).st_size > MAX_INPUT_BYTES:
                raise InputError(f"{path}: larger than {MAX_INPUT_BYTES:,} bytes")
            chunks, size = [], 0
            while chunk := handle.read(_CHUNK):
                if b"\0" in chunk:
                    raise InputError(f"{path}: binary data, not a text file")
                size += len(chunk)
                if size > MAX_INPUT_BYTES:
                    raise InputError(
                        f"{path}: more than {MAX_INPUT_BYTES:,} bytes (an endless or special file?)"
                    )
                chunks.append(chunk)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a directory, not a file") from None
    return b"".join(chunks)


def _read_text(path: Path) -> str:
    data = _read_bytes(path)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = data[: error.start].count(b"\n") + 1
        raise InputError(f"{path}:{line}: not UTF-8 text (binary data?)") from None


def _text_lines(text: str) -> Iterable[tuple[int, list[str]]]:
    # split on line ends only (\n, \r\n, \r): str.splitlines also splits on form
    # feeds and other separators, which would shift every later line number
    for number, line in enumerate(io.StringIO(text, newline=None), start=1):
        content = line.split("#", 1)[0].replace(",", " ").split()
        if content:
            yield number, content


def _csv_lines(text: str, path: Path) -> Iterable[tuple[int, list[str]]]:
    first = True
    for number, row in enumerate(_csv_rows(text, path), start=1):
        fields = [f.strip() for f in row if f.strip()]
        if not fields or fields[0].startswith("#"):
            continue
        if first:
            first = False
            if not any(_NUMBER.fullmatch(f) or _SPECIAL.fullmatch(f) for f in fields):
                continue  # a header line such as "x,y" (possibly after comments)
        yield number, fields


def _csv_rows(text: str, path: Path) -> Iterable[list[str]]:
    """csv.reader's rows; its errors (a field over the size limit) name the line."""
    reader = csv.reader(io.StringIO(text))
    try:
        yield from reader
    except csv.Error as error:
        raise InputError(f"{path}:{reader.line_num}: not a readable CSV row ({error})") from None


def load_points(source: str | Path) -> list[tuple[Fraction, ...]] | np.ndarray:
    """Read a points file by extension: text (default), .csv, .json or .npy.

    Returns exact rows of Fractions, or a numeric array for .npy files and for
    text files holding only integers (read by a vectorised fast path).
    """
    path = Path(source)
    suffix = path.suffix.lower()
    if suffix == ".npy":
        try:
            array = np.load(path, allow_pickle=False)
        except FileNotFoundError:
            raise InputError(f"{path}: no such file") from None
        except (ValueError, OSError) as error:
            raise InputError(f"{path}: not a readable .npy array ({error})") from None
        if array.ndim != 2 or array.shape[1] != 2 or array.dtype.kind not in "iuf":
            raise InputError(
                f"{path}: expected a numeric (N, 2) array, got {array.dtype} {array.shape}"
            )
        return array
    if suffix == ".json":
        return _json_points(path)
    text = _read_text(path)
    if suffix != ".csv":
        fast = _integer_pairs(text)
        if fast is not None:
            return fast
    return _table_rows(path, text, 2)


# one "x y" line of integers (at most 18 digits: int64-safe), whitespace or one comma between
_INTEGER_LINES = re.compile(
    r"(?:[ \t]*(?:[+-]?[0-9]{1,18}(?:[ \t]*,[ \t]*|[ \t]+)[+-]?[0-9]{1,18}[ \t]*)?"
    r"(?:#[^\n]*)?(?:\r?\n|\Z))*"
)


def _integer_pairs(text: str) -> np.ndarray | None:
    """(N, 2) int64 array if `text` is only lines of two integers (and comments).

    A vectorised fast path for the common case (about 20x faster than exact
    per-value parsing); anything else returns None and takes the general
    path, which also produces the error messages.
    """
    if not _INTEGER_LINES.fullmatch(text):
        return None
    if "#" in text:
        text = re.sub(r"#[^\n]*", "", text)
    tokens = text.replace(",", " ").split()
    if not tokens:
        return None
    return np.array(tokens).astype(np.int64).reshape(-1, 2)


def _json_points(path: Path) -> list[tuple[Fraction, ...]]:
    text = _read_text(path)
    try:
        data = json.loads(text, parse_float=Decimal)
    except json.JSONDecodeError as error:
        raise InputError(f"{path}:{error.lineno}: invalid JSON ({error.msg})") from None
    except ValueError as error:  # an integer literal over the int-conversion digit limit
        raise InputError(f"{path}: unreadable JSON number ({error})") from None
    except RecursionError:
        raise InputError(f"{path}: JSON nested too deeply") from None
    if isinstance(data, dict):
        if "points" not in data:
            raise InputError(f"{path}: JSON object has no 'points' key")
        data = data["points"]
    if not isinstance(data, list):
        raise InputError(f"{path}: expected a list of [x, y] pairs")
    rows = []
    for i, row in enumerate(data):
        if not isinstance(row, list) or len(row) != 2:
            raise InputError(f"{path}: point {i}: expected [x, y], got {row!r}")
        rows.append(tuple(to_fraction(v, where=f"{path}: point {i}") for v in row))
    if not rows:
        raise InputError(f"{path}: no points (empty input)")
    return rows
