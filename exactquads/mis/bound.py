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
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from exactquads.errors import InputError
from exactquads.highs import Model

__all__ = ["DualBound", "dual_bound", "lagrangian_bound", "weak_duality_bound"]

_DUAL_BITS = 30  # multipliers are rounded to multiples of 2**-_DUAL_BITS
_DUAL_MAX = 2.0**31  # larger multipliers are taken as 0 (any multipliers give a bound)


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


@dataclass(frozen=True, eq=False)
class DualBound:
    """Weak duality in integers (see :func:`weak_duality_bound`).

    Attributes
    ----------
    scale
        ``2**k``: the duals used are multiples of ``1 / scale``.
    duals
        ``scale * y`` (int64), the rounded duals.
    reduced
        ``scale * (c - A^T y)`` (int64), the reduced costs.
    total
        ``scale * B(y)``, exact (a Python int).
    """

    scale: int
    duals: np.ndarray
    reduced: np.ndarray
    total: int

    @property
    def value(self) -> int:
        """``floor(B(y))``: no feasible ``x`` has a larger objective."""
        return self.total // self.scale

    def slack(self, target: int) -> int:
        """``scale * (B(y) - target)``, exact: what a solution of objective
        `target` may lose against the bound (negative: no such solution)."""
        return self.total - int(target) * self.scale


def weak_duality_bound(
    matrix: Any, rhs: np.ndarray, costs: np.ndarray, duals: np.ndarray, *, equalities: bool = False
) -> DualBound:
    """An upper bound on ``max c.x`` over ``A x <= b`` (``A x = b`` with `equalities`),
    ``0 <= x <= 1``, from any duals, evaluated exactly in integers.

    Proof: for any ``y`` (``y >= 0`` unless the rows are equalities) and any such ``x``,

        c.x = y.(A x) + (c - A^T y).x <= y.b + sum_j max(0, (c - A^T y)_j) = B(y),

    as ``y.(A x) <= y.b`` (row by row: ``y_r >= 0`` and ``(A x)_r <= b_r``, or
    equality) and ``0 <= x_j <= 1``. So every ``y`` of the right sign gives a valid
    bound, a solver's float duals included once they are made exact: NaN,
    infinities and magnitudes of ``2**31`` or more become 0; on inequality rows
    negatives become 0 and ``y`` is rounded *down* to a multiple of ``2**-k`` (it
    stays ``>= 0``), on equality rows to the nearest one. ``A``, ``b`` and ``c``
    must be integral (column sums of ``|A|`` below ``2**29``); ``k <= 30`` is
    chosen so that ``2**k A^T y`` and ``2**k c`` fit int64, so every sum is exact.

    >>> import numpy as np, scipy.sparse as sp
    >>> edges = sp.csr_array(np.array([[1, 1, 0], [0, 1, 1], [1, 0, 1]]))  # a triangle
    >>> bound = weak_duality_bound(edges, np.ones(3), np.ones(3), np.full(3, 0.5))
    >>> bound.value, bound.total / bound.scale, (bound.reduced / bound.scale).tolist()
    (1, 1.5, [0.0, 0.0, 0.0])
    """
    matrix = sp.csr_array(matrix)
    rows, n = matrix.shape
    entries = _integral(matrix.data, "matrix")
    b, c = _integral(rhs, "rhs"), _integral(costs, "costs")
    y = np.asarray(duals, dtype=np.float64)
    y = np.where(np.abs(y) < _DUAL_MAX, y, 0.0)  # NaN and infinities too
    if not equalities:
        y = np.maximum(y, 0.0)
    norm = np.bincount(matrix.indices, weights=np.abs(entries), minlength=n)
    column = int(norm.max()) if n else 0
    cost = int(np.abs(c).max()) if n else 0
    largest = float(np.abs(y).max()) if rows else 0.0
    exponent = max(0, math.frexp(largest)[1])  # |y| < 2**exponent
    bits = min(_DUAL_BITS, 62 - column.bit_length() - exponent, 62 - cost.bit_length())
    scale = 1 << bits
    scaled = (np.rint if equalities else np.floor)(y * scale).astype(np.int64)
    exact = sp.csr_array((entries, matrix.indices, matrix.indptr), shape=(rows, n))
    reduced = scale * c - exact.T @ scaled  # int64: each term below 2**62
    total = int((scaled.astype(object) * b.astype(object)).sum()) if rows else 0
    total += int(reduced[reduced > 0].sum(dtype=object)) if n else 0
    return DualBound(scale, scaled, reduced, total)


def _integral(values: Any, name: str) -> np.ndarray:
    """`values` as int64, which they must equal exactly."""
    array = np.asarray(values)
    exact = array.astype(np.int64)
    if not np.array_equal(exact, array):
        raise InputError(f"{name} must be integral for an exact dual bound")
    return exact


def _clique_bound(matrix: sp.csr_array, duals: np.ndarray) -> DualBound:
    """:func:`weak_duality_bound` of clique rows (``b = c = 1``); a multiplier above 1
    never lowers ``L``, so the duals are first clipped to [0, 1]."""
    y = np.clip(np.nan_to_num(np.asarray(duals, dtype=np.float64), nan=0.0, posinf=0.0), 0, 1)
    rows, n = matrix.shape
    return weak_duality_bound(matrix, np.ones(rows, np.int64), np.ones(n, np.int64), y)


def dual_bound(matrix: sp.csr_array, duals: np.ndarray) -> int:
    """``floor(L(y))`` for ``y`` = ``duals`` made exact as :func:`weak_duality_bound`
    does (any ``y >= 0`` gives a valid bound), evaluated in integers.

    >>> import numpy as np, scipy.sparse as sp
    >>> triangle = sp.csr_array(np.ones((1, 3)))  # one clique row
    >>> dual_bound(triangle, np.array([1.0])), dual_bound(triangle, np.array([0.4]))
    (1, 2)
    """
    return _clique_bound(matrix, duals).value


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
    bound = _clique_bound(matrix, duals)
    slack = bound.slack(target)
    zero = -bound.reduced > slack
    one = bound.reduced > slack
    tight = bound.duals > slack
    return zero, one, tight, slack / bound.scale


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
