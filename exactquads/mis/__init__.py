"""Maximum independent sets on any graph: greedy, local search, exact MILP (HiGHS or SCIP).

Graphs are :class:`Graph` objects (symmetric CSR; the intersection graph of
:mod:`exactquads.quads.graph` is one), CSR arrays ``(indptr, indices)``,
``scipy.sparse`` matrices or networkx graphs on vertices ``0..n-1``. Every solver
returns a :class:`MISResult` whose set was checked independent before it was
returned. :func:`solve` runs a solver of :data:`SOLVERS` with warm starts and
exact subproblems; :func:`register_solver` adds one, and :func:`solver_record`
tells what a solver is (its :class:`SolverRecord`: default budget, warm start,
proof, tiles). Nothing here knows geometry.
"""

from exactquads.mis.graph import Graph, as_graph
from exactquads.mis.greedy import greedy
from exactquads.mis.local import local_search
from exactquads.mis.milp import milp
from exactquads.mis.portfolio import (
    SOLVERS,
    Problem,
    SolverRecord,
    register_solver,
    solve,
    solver_record,
    time_budget,
)
from exactquads.mis.result import MISResult

__all__ = [
    "SOLVERS",
    "Graph",
    "MISResult",
    "Problem",
    "SolverRecord",
    "as_graph",
    "greedy",
    "local_search",
    "milp",
    "register_solver",
    "solve",
    "solver_record",
    "time_budget",
]
