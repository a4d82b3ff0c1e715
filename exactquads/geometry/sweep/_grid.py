"""Exact conversion of segment coordinates to one common integer grid."""

from __future__ import annotations

import math

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.points import to_fraction

__all__ = ["to_integer_grid"]

_COLUMNS = ("x1", "y1", "x2", "y2")


def to_integer_grid(segments: object) -> tuple[list[tuple[int, int, int, int]], int]:
    """Scale segments exactly onto a common integer grid.

    Parameters
    ----------
    segments : array-like, shape (s, 4) or (s, 2, 2)
        Endpoint coordinates ``x1 y1 x2 y2`` a row.

    Returns
    -------
    rows : list of tuple of int
        ``scale`` times each coordinate, as Python ints.
    scale : int
        The least common multiple of the coordinate denominators.
    """
    try:
        # non-arrays stay objects: numpy would round big ints mixed with floats
        array = segments if isinstance(segments, np.ndarray) else np.asarray(segments, dtype=object)
    except ValueError as error:  # ragged nesting
        raise InputError(f"segments must be an (s, 4) array: {error}") from None
    if array.size == 0:
        return [], 1
    if array.ndim == 3 and array.shape[1:] == (2, 2):
        array = array.reshape(-1, 4)
    if array.ndim != 2 or array.shape[1] != 4:
        raise InputError(f"segments must have shape (s, 4), got {array.shape}")
    if array.dtype.kind in "iu":
        return [tuple(row) for row in array.tolist()], 1
    if array.dtype.kind not in "fO":
        raise InputError(f"unsupported coordinate dtype {array.dtype}")
    if array.dtype.kind == "f":
        bad = np.argwhere(~np.isfinite(array))
        if len(bad):
            row, column = (int(v) for v in bad[0])
            raise InputError(
                f"row {row}, column {column} ({_COLUMNS[column]}): "
                f"{array[row, column]!r} is not a finite number"
            )
        if np.all(array == np.round(array)) and np.all(np.abs(array) < 2.0**53):
            return [tuple(int(v) for v in row) for row in array.tolist()], 1
        # tolist() turns every float dtype but longdouble into Python floats
        values = array.tolist() if array.dtype.itemsize <= 8 else list(array)
    else:
        flat = array.ravel().tolist()
        if all(type(value) is int for value in flat):
            return [tuple(row) for row in array.tolist()], 1
        values = array.tolist()
    fractions = [
        [
            to_fraction(value, where=f"row {row}, column {column} ({_COLUMNS[column]})")
            for column, value in enumerate(values_row)
        ]
        for row, values_row in enumerate(values)
    ]
    scale = math.lcm(*{value.denominator for row in fractions for value in row})
    rows = [
        tuple(value.numerator * (scale // value.denominator) for value in row) for row in fractions
    ]
    return rows, scale
