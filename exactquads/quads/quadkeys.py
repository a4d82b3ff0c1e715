"""Integer keys of canonical quad rows (counter-clockwise, smallest index
first): two int64 keys whose order is the rows' lexicographic order
(:func:`row_keys`), and one injective int64 key a quad (:func:`quad_keys`)
that the distinct-quad sets sort and search."""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "LEX_KEY_POINTS",
    "SET_KEY_POINTS",
    "keyed",
    "lex_keyed",
    "lex_rows",
    "quad_keys",
    "row_keys",
]


def row_keys(quads: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Two int64 keys whose lexicographic order is the rows' (needs n < 3e9)."""
    wide = quads.astype(np.int64, copy=False)
    return wide[:, 0] * n + wide[:, 1], wide[:, 2] * n + wide[:, 3]


#: Largest n for which ``((a n + b) n + c) n + d`` fits in int64 (n**4 < 2**63).
LEX_KEY_POINTS = 55_108
#: Largest n for which the combinatorial key of a 4-set fits (C(n, 4) < 2**63).
SET_KEY_POINTS = 121_977


def lex_keyed(n: int) -> bool:
    """Whether the keys of quads of n points are in the rows' lexicographic order."""
    return n <= LEX_KEY_POINTS


def keyed(n: int) -> bool:
    """Whether quads of n points have an int64 key (:func:`quad_keys`)."""
    return n <= SET_KEY_POINTS


def quad_keys(rows: np.ndarray, n: int) -> np.ndarray:
    """One int64 key per canonical quad row (a, b, c, d), injective.

    Up to :data:`LEX_KEY_POINTS` points it is ``((a n + b) n + c) n + d``,
    whose order is the rows' lexicographic order.  Up to
    :data:`SET_KEY_POINTS` it is the rank of the vertex set {w < x < y < z}
    in the combinatorial number system, C(z, 4) + C(y, 3) + C(x, 2) + w,
    below C(n, 4) (a set of 4 points has one strictly convex cyclic order, so
    the set determines the canonical row).
    """
    wide = rows.astype(np.int64, copy=False)
    if lex_keyed(n):
        return ((wide[:, 0] * n + wide[:, 1]) * n + wide[:, 2]) * n + wide[:, 3]
    # canonical rows start with their smallest index: sort the other three
    w, b, c, d = wide.T
    low, high = np.minimum(b, c), np.maximum(b, c)
    x, rest = np.minimum(low, d), np.maximum(low, d)
    y, z = np.minimum(high, rest), np.maximum(high, rest)
    return _binomials(n, 4)[z] + _binomials(n, 3)[y] + _binomials(n, 2)[x] + w


def lex_rows(keys: np.ndarray, n: int, dtype) -> np.ndarray:
    """The rows (a, b, c, d) of lexicographic keys ``((a n + b) n + c) n + d``."""
    rows = np.empty((len(keys), 4), dtype=dtype)
    rest = keys.copy()
    for column in (3, 2, 1):
        rest, rows[:, column] = np.divmod(rest, n)
    rows[:, 0] = rest
    return rows


def _binomials(n: int, k: int) -> np.ndarray:
    """C(v, k) for v = 0 .. n - 1 as int64 (exact: computed in Python ints)."""
    tables = _BINOMIALS.get(n)
    if tables is None:
        _BINOMIALS.clear()  # one point-set size at a time
        tables = _BINOMIALS[n] = {}
    if k not in tables:
        tables[k] = np.array([math.comb(v, k) for v in range(n)], dtype=np.int64)
    return tables[k]


_BINOMIALS: dict[int, dict[int, np.ndarray]] = {}
