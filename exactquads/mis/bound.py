"""A cheap, self-checked upper bound on the independence number from clique rows.

For clique rows ``A x <= 1`` (each row a clique) and any ``y >= 0`` (one multiplier
per row), weak duality of the LP relaxation gives

    alpha(G) <= L(y) = sum_r y_r + sum_v max(0, 1 - (A^T y)_v)

(an independent set has ``A x <= 1`` and ``0 <= x <= 1``). :func:`lagrangian_bound`
minimises ``L`` by projected subgradient steps (numpy sparse products only) and
returns ``floor(L(y) + 1e-6)`` for the best ``y`` seen: valid for *any* ``y``, so the
bound needs no LP solver to be trusted and is there even when HiGHS stops before its
root LP (where the clique partition bound is far weaker). The ``1e-6`` only absorbs
float rounding of ``L`` (about ``1e-12`` here); it cannot push the bound below
``floor`` of the true ``L(y)``.

Examples
--------
>>> import numpy as np, scipy.sparse as sp
>>> edges = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 0]])  # a 5-cycle
>>> rows = sp.csr_array((np.ones(10), edges.reshape(-1), np.arange(0, 11, 2)), shape=(5, 5))
>>> lagrangian_bound(rows, lower=2)  # the LP bound is 2.5
2
"""

from __future__ import annotations

import math
import time

import numpy as np
import scipy.sparse as sp

from exactquads.highs import Model

__all__ = ["dual_bound", "lagrangian_bound", "lp_relaxation", "reduced_cost_fixing"]

_DUAL_BITS = 30  # multipliers are rounded down to multiples of 2**-_DUAL_BITS


def _value(matrix_t: sp.csr_array, y: np.ndarray) -> tuple[float, np.ndarray]:
    slack = 1.0 - matrix_t @ y
    return float(y.sum() + slack[slack > 0].sum()), slack


def lagrangian_bound(
    matrix: sp.csr_array,
    *,
    lower: int = 0,
    iterations: int = 400,
    deadline: float = math.inf,
) -> int:
    """Upper bound on the maximum of ``sum x`` over ``A x <= 1``, ``x`` in {0, 1}.

    Parameters
    ----------
    matrix : scipy.sparse array, rows x n, entries 0/1
        Clique rows (every row a clique of the graph, every edge in some row).
    lower : int
        A known feasible size (steers the step length; not part of the bound).
    iterations : int
        Subgradient steps at most.
    deadline : float
        ``time.perf_counter()`` value after which no further step is taken.
    """
    matrix = sp.csr_array(matrix, dtype=np.float64)
    rows, n = matrix.shape
    if rows == 0:
        return n
    matrix_t = sp.csr_array(matrix.T)
    count = matrix_t @ np.ones(rows)
    inverse = np.where(count > 0, 1.0 / np.maximum(count, 1.0), 0.0)
    # Start: y_r = min over members of 1 / (rows containing the member), so that
    # every (A^T y)_v <= 1.
    scaled = sp.csr_array(matrix.multiply(inverse[None, :]))
    y = np.full(rows, np.inf)
    lengths = np.diff(scaled.indptr)
    nonempty = lengths > 0
    y[nonempty] = np.minimum.reduceat(scaled.data, scaled.indptr[:-1][nonempty])
    y[~nonempty] = 0.0
    best, slack = _value(matrix_t, y)
    best_y = y.copy()
    current = best
    scale = 1.0
    stall = 0
    for _ in range(iterations):
        if time.perf_counter() > deadline:
            break
        gradient = 1.0 - matrix @ (slack > 0).astype(np.float64)
        gradient[(y <= 0) & (gradient > 0)] = 0.0  # projected: cannot go below 0
        norm = float(gradient @ gradient)
        if norm == 0:
            break
        step = scale * max(current - lower, 1e-3) / norm
        y = np.maximum(y - step * gradient, 0.0)
        current, slack = _value(matrix_t, y)
        if current < best - 1e-9:
            best, best_y = current, y.copy()
            stall = 0
        else:
            stall += 1
            if stall >= 10:
                scale *= 0.5
                stall = 0
    value, _ = _value(matrix_t, best_y)
    return int(math.floor(value + 1e-6))


def _scaled(matrix: sp.csr_array, duals: np.ndarray) -> tuple[int, np.ndarray, np.ndarray, int]:
    """``(2**k, 2**k y, 2**k A^T y, 2**k L(y))`` in integers for ``y`` = ``duals``
    clipped to [0, 1] and rounded down to multiples of ``2**-k``."""
    matrix = sp.csr_array(matrix)
    rows, n = matrix.shape
    y = np.nan_to_num(np.asarray(duals, dtype=np.float64), nan=0.0, posinf=0.0)
    y = np.clip(y, 0.0, 1.0)  # a multiplier above 1 never lowers L
    per_column = int(np.bincount(matrix.indices, minlength=n).max()) if matrix.nnz else 0
    bits = min(_DUAL_BITS, 61 - max(per_column, 1).bit_length())
    scale = 1 << bits
    scaled = np.floor(y * scale).astype(np.int64)
    pattern = sp.csr_array(
        (np.ones(matrix.nnz, dtype=np.int64), matrix.indices, matrix.indptr), shape=(rows, n)
    )
    covered = pattern.T @ scaled  # int64, no overflow: per_column * scale < 2**61
    total = int(scaled.sum(dtype=object)) + int((scale - covered).clip(0).sum(dtype=object))
    return scale, scaled, covered, total


def dual_bound(matrix: sp.csr_array, duals: np.ndarray) -> int:
    """``floor(L(y))`` for ``y`` = ``duals`` rounded down to multiples of ``2**-k``, exact.

    Every ``y >= 0`` gives a valid bound, so rounding down (and clipping at 0) any
    floats, an LP solver's duals included, keeps it sound; the sum is taken in
    integers (``2**k y`` and ``A^T 2**k y`` fit int64), so no float rounding
    decides the bound.

    >>> import numpy as np, scipy.sparse as sp
    >>> triangle = sp.csr_array(np.ones((1, 3)))  # one clique row
    >>> dual_bound(triangle, np.array([1.0])), dual_bound(triangle, np.array([0.4]))
    (1, 2)
    """
    scale, _, _, total = _scaled(matrix, duals)
    return total // scale


def reduced_cost_fixing(
    matrix: sp.csr_array, duals: np.ndarray, target: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """What every ``x`` in {0, 1} with ``A x <= 1`` and ``sum x >= target`` must do.

    For any ``y >= 0`` and such an ``x``, with ``a = A^T y``,

        sum x <= L(y) - sum_{x_v=0} (1 - a_v)^+ - sum_{x_v=1} (a_v - 1)^+
                      - sum_r y_r (1 - (A x)_r),

    every subtracted term is ``>= 0``, so each is at most the slack
    ``L(y) - target``: a vertex with ``a_v - 1`` above it is 0, one with ``1 - a_v``
    above it is 1, a row with ``y_r`` above it holds exactly one. Decided in
    integers with ``y`` rounded as in :func:`dual_bound`, so the masks are proven.
    Returns ``(zero, one, tight, slack)`` (masks of columns, columns, rows; the
    slack as a float, for reports; negative: no such ``x``).

    >>> import numpy as np, scipy.sparse as sp
    >>> path = sp.csr_array(np.array([[1, 1, 0], [0, 1, 1]]))  # edges 01, 12
    >>> zero, one, tight, slack = reduced_cost_fixing(path, np.array([0.6, 0.6]), 2)
    >>> zero.tolist(), one.tolist(), tight.tolist(), slack
    ([False, True, False], [True, False, True], [True, True], 0.0)
    """
    scale, scaled, covered, total = _scaled(matrix, duals)
    slack = total - int(target) * scale  # exact: 2**k (L(y) - target)
    zero = covered - scale > slack
    one = scale - covered > slack
    tight = scaled > slack
    return zero, one, tight, slack / scale


def lp_relaxation(
    matrix: sp.csr_array, *, deadline: float = math.inf
) -> tuple[np.ndarray, np.ndarray, bool]:
    """The LP relaxation of the clique program by HiGHS (interior point, no crossover).

    Returns ``(x, y, solved)``: primal values, row duals (``>= 0`` up to float
    noise) and whether HiGHS reached optimality before ``deadline``. The duals
    of an unfinished run are still usable by :func:`dual_bound` (any ``y`` is).
    """
    rows, n = matrix.shape
    model = Model(
        maximize=True,
        time_limit=deadline - time.perf_counter(),
        solver="ipm",
        run_crossover="off",
    )
    model.add_rows(np.full(rows, -np.inf), np.ones(rows))
    model.add_columns(np.ones(n), np.zeros(n), np.ones(n), sp.csc_array(matrix, dtype=np.float64))
    solution = model.solve()
    if solution.values is None or solution.duals is None:
        return np.zeros(n), np.zeros(rows), False
    return solution.values, solution.duals, solution.status == "optimal"
