"""The exact closest pair of integer points: the scale ``c`` of the heights of a
lifting (in (0, c), c the closest-pair distance, as the paper has it).

A float kd-tree proposes pairs, exact integer arithmetic decides, and a proven
error bound says which pairs must be checked; an exact sweep takes over where
that bound is too loose.
"""

from __future__ import annotations

import math
from numbers import Integral

import numpy as np
from scipy.spatial import cKDTree

from exactquads.errors import InputError
from exactquads.geometry.kernel import Route, route_for

__all__ = ["closest_pair_distance", "closest_pair_squared"]

_U = 2.0**-53  # unit roundoff of float64


def _exact_int_columns(xy: np.ndarray) -> tuple[list[int], list[int]]:
    """Return the two coordinate columns of ``xy`` as lists of Python ints."""
    a = np.asarray(xy)
    if a.ndim != 2 or a.shape[1] != 2:
        raise InputError(f"expected an (n, 2) array of integer coordinates, got shape {a.shape}")
    if a.dtype == object:
        cols = ([], [])
        for j in (0, 1):
            for v in a[:, j].tolist():
                if isinstance(v, bool) or not isinstance(v, Integral):
                    raise InputError(f"coordinate {v!r} in column {j} is not an integer")
                cols[j].append(int(v))
        return cols
    if not np.issubdtype(a.dtype, np.integer):
        raise InputError(f"expected integer coordinates, got dtype {a.dtype}")
    return a[:, 0].tolist(), a[:, 1].tolist()


def closest_pair_squared(xy: np.ndarray) -> int:
    """Exact squared distance of the closest pair of points of ``xy``.

    ``xy`` is an ``(n, 2)`` array of exact integer coordinates (int64, or object
    dtype holding Python ints).  Returns a Python int; 0 when two rows are
    equal.  Expected O(n log n): a float kd-tree proposes pairs, exact integer
    arithmetic decides, and a proven error bound says which pairs must be
    checked (see the comments); when that bound is too loose (coordinates far
    beyond 2**53 times the closest distance) an exact sweep takes over.

    Raises
    ------
    InputError
        If there are fewer than two points or a coordinate is not an integer.
    """
    xs, ys = _exact_int_columns(xy)
    n = len(xs)
    if n < 2:
        raise InputError(f"a closest pair needs at least 2 points, got {n}")
    # Translate exactly so the floats carry the spread, not the offset.
    ox, oy = min(xs), min(ys)
    tx = [x - ox for x in xs]
    ty = [y - oy for y in ys]
    big = max(max(tx), max(ty))
    if big == 0:
        return 0  # all points equal
    if big >= 2**500:  # squared float distances would overflow: stay exact
        return _closest_pair_squared_sweep(tx, ty)
    if route_for(big + 1, terms=2) is not Route.PYTHON:  # dx*dx + dy*dy, |dx|, |dy| <= big
        ex = np.array(tx, dtype=np.int64)
        ey = np.array(ty, dtype=np.int64)
    else:
        ex = np.array(tx, dtype=object)
        ey = np.array(ty, dtype=object)

    def exact_sq(i: np.ndarray, j: np.ndarray) -> int:
        dx = ex[i] - ex[j]
        dy = ey[i] - ey[j]
        return int((dx * dx + dy * dy).min())

    # float(int) rounds correctly: each float coordinate is within u*big of the
    # exact one, so for every pair the float distance d_f and the true one d
    # satisfy |d_f - d| <= delta := 2*sqrt(2)*u*big (two endpoints, two axes).
    f = np.column_stack([np.array(tx, dtype=np.float64), np.array(ty, dtype=np.float64)])
    delta = 2.0 * math.sqrt(2.0) * _U * float(big)
    tree = cKDTree(f)
    _, nn = tree.query(f, k=2)
    # Column 0 is usually the point itself, but with equal floats it may be the
    # other one; take whichever neighbour is not the point.
    idx = np.arange(n)
    other = np.where(nn[:, 0] == idx, nn[:, 1], nn[:, 0])
    best = exact_sq(idx, other)  # exact, and an upper bound of the minimum
    if best == 0:
        return 0
    root = math.sqrt(best)  # correctly rounded, within u*root of sqrt(best)
    # Proof that checking the pairs within r suffices: a pair with true squared
    # distance < best has d < sqrt(best), hence d_f < sqrt(best) + delta.  The
    # kd-tree decides "distance <= r" in floating point with relative error far
    # below 1e-9, so r = (root + delta) * (1 + 1e-9) misses no such pair.
    # Bounded work: let (p, q) be a true closest pair, d* its distance.  p's
    # float nearest neighbour q' has d_f(p, q') <= d_f(p, q) <= d* + delta, so
    # sqrt(best) <= d(p, q') <= d* + 2*delta.  If delta <= sqrt(best)/4 then
    # d* >= sqrt(best)/2 and r < 3*d*, so by packing (points pairwise >= d*)
    # each point has O(1) partners within r.  Otherwise go exact.
    if delta > root / 4.0:
        return _closest_pair_squared_sweep(tx, ty, upper=best)
    r = (root + delta) * (1.0 + 1e-9)
    pairs = tree.query_pairs(r, output_type="ndarray")
    if len(pairs):
        best = min(best, exact_sq(pairs[:, 0], pairs[:, 1]))
    return best


def _closest_pair_squared_sweep(xs: list[int], ys: list[int], upper: int | None = None) -> int:
    """Exact closest pair by a sweep line over Python ints, O(n log n).

    Points are processed by increasing x; the active set holds the points whose
    x is within sqrt(best) of the sweep, ordered by (y, x).  Each new point is
    compared with the active points whose y is within sqrt(best); a packing
    argument bounds them by a constant.  ``upper`` is a known exact upper bound
    (a squared distance that some pair attains).
    """
    from sortedcontainers import SortedList

    order = sorted(range(len(xs)), key=lambda i: (xs[i], ys[i]))
    px = [xs[i] for i in order]
    py = [ys[i] for i in order]
    if upper is None:
        upper = (px[1] - px[0]) ** 2 + (py[1] - py[0]) ** 2
    best = upper
    active: SortedList = SortedList()
    left = 0
    for k in range(len(px)):
        x, y = px[k], py[k]
        if best == 0:
            return 0
        # Points with dx*dx >= best cannot improve on best.
        while left < k and (x - px[left]) ** 2 >= best:
            active.remove((py[left], px[left]))
            left += 1
        r = math.isqrt(best)  # |dy| > r implies dy*dy > best
        for qy, qx in active.irange((y - r,), (y + r + 1,), inclusive=(True, False)):
            d = (x - qx) ** 2 + (y - qy) ** 2
            if d < best:
                best = d
                r = math.isqrt(best)
        active.add((y, x))
    return best


def closest_pair_distance(xy: np.ndarray) -> float:
    """Distance of the closest pair as a float (rounded sqrt of the exact square)."""
    return math.sqrt(closest_pair_squared(xy))
