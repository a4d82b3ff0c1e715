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

__all__ = ["lagrangian_bound"]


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
