"""One binding to HiGHS (``highspy``) for every linear and integer program of the library.

A :class:`Model` is built from sparse rows and columns with bounds and
integrality, solved, changed (columns added for column generation, costs,
integrality, a start, options) and solved again; every :meth:`Model.solve`
returns one :class:`Solution`: status, column values, row duals, objective
and bound.

Signs: a model may *maximise*; HiGHS always minimises, so the binding hands
it the negated costs and negates the objective, the bound and the row duals
back. The duals are those of the stated problem: for a maximisation with rows
``A x <= b``, ``y >= 0`` (up to float noise) and ``b.y + sum max(0, c - y.A)``
bounds it (weak duality). Threads are HiGHS's default: its thread pool is
process-wide, fixed by the first run, and a model asking another count fails
to solve (the region searches of :mod:`exactquads.mis.lns` run models in
several threads at once). Nothing here decides a mathematical claim: the
callers check values in integers and evaluate bounds from duals exactly.

Examples
--------
>>> import numpy as np, scipy.sparse as sp
>>> model = Model(maximize=True)  # max x + y  s.t.  x + 2y <= 4, 3x + y <= 6
>>> model.add_rows([-np.inf, -np.inf], [4.0, 6.0])
>>> model.add_columns([1.0, 1.0], [0.0, 0.0], [np.inf, np.inf], sp.csc_array([[1, 2], [3, 1]]))
>>> solution = model.solve()
>>> solution.status, round(solution.objective, 9), np.round(solution.duals, 9).tolist()
('optimal', 2.8, [0.4, 0.2])
>>> model.make_integer()
>>> solution = model.solve()
>>> solution.status, solution.objective, solution.bound  # (2, 0) or (1, 1)
('optimal', 2.0, 2.0)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

__all__ = ["Model", "Solution"]

#: Shortest time limit handed to HiGHS (seconds): a spent budget still stops at once.
MIN_SECONDS = 1e-3


@dataclass(frozen=True, eq=False)
class Solution:
    """What one :meth:`Model.solve` returned (signs of the stated problem).

    Attributes
    ----------
    status
        ``"optimal"``, ``"infeasible"``, ``"time_limit"``, ``"unbounded"`` or
        ``"other"`` (HiGHS's model status).
    values
        The column values HiGHS holds (None if it holds none of the model's
        size); a point of the model only when `feasible`.
    feasible
        Whether HiGHS reports `values` primal feasible (for a MIP: an incumbent).
    duals
        Row duals (None if HiGHS holds none); of an unfinished interior-point
        run too, which any weak-duality bound may still use.
    objective
        HiGHS's objective value of `values` (infinite without a point).
    bound
        A MIP's dual bound, by HiGHS in floating point (None for an LP, or
        when not finite).
    nodes
        Branch-and-bound nodes (0 for an LP).
    """

    status: str
    values: np.ndarray | None
    feasible: bool
    duals: np.ndarray | None
    objective: float
    bound: float | None
    nodes: int


class Model:
    """A HiGHS model: rows and columns added in any order, solved as often as asked.

    Parameters
    ----------
    maximize
        Maximise the costs (HiGHS minimises their negation; see the module's signs).
    time_limit
        Seconds per :meth:`solve` (None: no limit; at least :data:`MIN_SECONDS`).
    options
        Further HiGHS options by name (``presolve="off"``, ``solver="ipm"``, ...).
        Output is always off.
    """

    def __init__(
        self,
        *,
        maximize: bool = False,
        time_limit: float | None = None,
        **options: Any,
    ) -> None:
        import highspy

        self._highs = highspy.Highs()
        self._sign = -1.0 if maximize else 1.0
        self._integer = False
        self.set_options(output_flag=False)
        if time_limit is not None:
            self.set_time_limit(time_limit)
        self.set_options(**options)

    @property
    def columns(self) -> int:
        """Columns of the model so far."""
        return int(self._highs.getNumCol())

    @property
    def rows(self) -> int:
        """Rows of the model so far."""
        return int(self._highs.getNumRow())

    def set_options(self, **options: Any) -> None:
        """HiGHS options by name, e.g. ``presolve="off"``, ``mip_rel_gap=0.01``."""
        for name, value in options.items():
            self._highs.setOptionValue(name, value)

    def set_time_limit(self, seconds: float | None) -> None:
        """Seconds for the next :meth:`solve` (None: no limit).  HiGHS compares
        its limit with the run time summed over all of a model's solves, so
        the limit handed to it is that sum plus `seconds`."""
        limit = math.inf if seconds is None else max(float(seconds), MIN_SECONDS)
        self._highs.setOptionValue("time_limit", self._highs.getRunTime() + limit)

    def add_rows(self, lower: Sequence[float], upper: Sequence[float], matrix: Any = None) -> None:
        """Rows ``lower <= A x <= upper`` over the columns so far (`matrix`:
        sparse, rows x columns; None: rows without entries yet, which columns
        added later fill)."""
        count = len(lower)
        start, index, value = _entries(matrix, count, sp.csr_array)
        self._highs.addRows(count, _floats(lower), _floats(upper), len(value), start, index, value)

    def add_columns(
        self,
        cost: Sequence[float],
        lower: Sequence[float],
        upper: Sequence[float],
        matrix: Any = None,
        *,
        integer: bool = False,
    ) -> None:
        """Columns with costs (in the model's sense), bounds and entries in the
        rows so far (`matrix`: sparse, rows x new columns; None: no entries)."""
        count = len(cost)
        start, index, value = _entries(matrix, count, sp.csc_array)
        first = self.columns
        self._highs.addCols(
            count,
            self._costs(cost),
            _floats(lower),
            _floats(upper),
            len(value),
            start,
            index,
            value,
        )
        if integer:
            self._set_integrality(np.arange(first, first + count, dtype=np.int32))

    def make_integer(self) -> None:
        """Every column so far becomes integer."""
        self._set_integrality(np.arange(self.columns, dtype=np.int32))

    def set_costs(self, cost: Sequence[float]) -> None:
        """New costs (in the model's sense) for every column."""
        cost = self._costs(cost)
        self._highs.changeColsCost(len(cost), np.arange(len(cost), dtype=np.int32), cost)

    def set_start(self, values: Sequence[float]) -> None:
        """A point (one value per column) for the MIP to start from."""
        values = np.asarray(values, dtype=np.float64)
        self._highs.setSolution(len(values), np.arange(len(values), dtype=np.int32), values)

    def cut_off(self, worse_than: float) -> None:
        """HiGHS's ``objective_bound``: MIP solutions worse than `worse_than` may be
        ignored (a pruning hint: on small models HiGHS 1.16 pruned nothing)."""
        self._highs.setOptionValue("objective_bound", self._sign * float(worse_than))

    def solve(self) -> Solution:
        """Run HiGHS on the model as it stands."""
        import highspy

        self._highs.run()
        status = self._highs.getModelStatus()
        info = self._highs.getInfo()
        solution = self._highs.getSolution()
        values = np.asarray(solution.col_value, dtype=np.float64)
        duals = self._sign * np.asarray(solution.row_dual, dtype=np.float64)
        bound = None
        if self._integer and math.isfinite(info.mip_dual_bound):
            bound = self._sign * info.mip_dual_bound
        feasible = info.primal_solution_status == highspy.SolutionStatus.kSolutionStatusFeasible
        return Solution(
            status=_STATUS.get(status.name, "other"),
            values=values if values.size == self.columns else None,
            feasible=bool(feasible) and values.size == self.columns,
            duals=duals if duals.size == self.rows else None,
            objective=self._sign * info.objective_function_value,
            bound=bound,
            nodes=max(int(info.mip_node_count), 0) if self._integer else 0,
        )

    def _costs(self, cost: Sequence[float]) -> np.ndarray:
        """HiGHS's (minimised) costs; + 0.0 turns the -0.0 of a negated zero into 0.0."""
        return self._sign * np.asarray(cost, dtype=np.float64) + 0.0

    def _set_integrality(self, columns: np.ndarray) -> None:
        import highspy

        kinds = np.full(len(columns), highspy.HighsVarType.kInteger)
        self._highs.changeColsIntegrality(len(columns), columns, kinds)
        self._integer = self._integer or len(columns) > 0


_STATUS = {
    "kOptimal": "optimal",
    "kInfeasible": "infeasible",
    "kTimeLimit": "time_limit",
    "kUnbounded": "unbounded",
}


def _floats(values: Sequence[float]) -> np.ndarray:
    return np.asarray(values, dtype=np.float64)


def _entries(matrix: Any, count: int, layout: type) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(starts, indices, values) of `matrix` compressed by `layout` (rows: CSR,
    columns: CSC), as HiGHS takes them; `count` empty lines if None."""
    if matrix is None:
        return np.zeros(count, np.int32), np.zeros(0, np.int32), np.zeros(0)
    matrix = layout(matrix)
    return (
        matrix.indptr[:-1].astype(np.int32),
        matrix.indices.astype(np.int32),
        matrix.data.astype(np.float64),
    )
