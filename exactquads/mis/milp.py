"""Exact maximum independent set by integer programming: HiGHS (default) or SCIP.

Why HiGHS by default (through :mod:`exactquads.highs`, the library's one binding):
in the layered solve (:func:`exactquads.mis.portfolio.solve`, 60 s) it does best.
Measured (HiGHS then reached through ``scipy.optimize.milp``) on the quad graphs
of ``random_uniform(700, seed=0)``, 100 liftings, candidate seed 0 (one sitting,
load 0.6-4 on 2 cores): HiGHS proves 678 on the pairs of the first 20 liftings in
17 s and ends at 678 (bound 687 = the counting bound) where SCIP, from the 653-quad
set of the 5-lifting layer, ends that layer unproven at 672 after 44 s.

Why SCIP (PySCIPOpt, ``backend="scip"``, the extra ``exactquads[scip]``) is offered:
it takes a start set as its first solution and does real branch and bound where
HiGHS stays at the root separating cuts, so with a good start and minutes it proves
what HiGHS does not. First 20 liftings from the 678 set: proven in 1.1 s (40.9 s
without a start; HiGHS 68.6 s on the bare program). First 40 liftings (13,651
quads, kernel 7,174): SCIP found and proved 681 in 140 s (498 nodes); HiGHS ended
150 s at 678 with bound 681 and 0 nodes. So 678 is *not* the optimum of the
100-lifting graph (20,637 quads, kernel 11,005, LP bound 682.25). The optimum is
682: SCIP, asked for a set of at least 682 (feasibility emphasis, no start), found
one after 30 minutes and 423 nodes; the LP bound rules out 683. Started from the
681 set, SCIP had moved neither bound after 13 minutes. Neither solver comes near
a proof in 60 s (SCIP's root LP alone takes 40-90 s).
OR-Tools CP-SAT was measured and not adopted: from the 678 start it stayed at 678
with bounds 699-714 after 60 s (its LP is far weaker here). Stronger rows did not
help: point (stabbing) cliques move the LP bound from 682.25 to 682.0, and local
Euler counting rows on k-nearest point sets (k = 5-40) are never violated by the LP
optimum. HiGHS given the start set as a warm start reached the sizes and bounds it
reaches without one, in the same time, so it gets none.

Before the program, :func:`exactquads.mis.reduce.kernelize` applies the degree-0,
degree-1 and domination (with simplicial) reductions, vectorised (the independence
number is kept; the kernel's solution is lifted back). On the 100-lifting graph above
(20,637 nodes, 1.63 M edges) the kernel has 11,005 nodes and 378 k edges after 5 s.
The known start set is handed to SCIP as its first solution.

Formulation: one binary ``x_v`` per vertex, maximise ``sum x_v`` subject to
``sum_{v in K} x_v <= 1`` for every clique ``K`` of a clique cover of the edges.
Clique rows are far tighter than the edge rows ``x_u + x_v <= 1`` (the edge LP allows
``x = 1/2`` everywhere). Cliques come from the caller (for quad graphs: the quads that
contain a common point or arrangement cell), are checked to be cliques, and any edge
they leave uncovered is covered by a greedy clique grown from it.

The graph is split into connected components (small ones batched into one program);
each gets a share of the time budget proportional to its size, and unused time flows
to the next. A component that is not proven optimal in its time keeps the better of
the solver's incumbent and the greedy set, with the least of the solver's dual bound, a
Lagrangian bound of the clique rows (:mod:`exactquads.mis.bound`, computed first for
programs of 10,000 columns or more, in at most a tenth of their time: 702 after 3 s on
the 700-point kernel, where the clique partition bound is about 2,600) and the
partition bound as its upper bound; ``bound`` is
the reductions' vertices plus the sum over components, capped by the caller's
``upper_bound``, so the result degrades to a bounded best-found answer instead of
running forever. Both solvers
check their time limit only between phases, so a run may overshoot by the length of
one presolve or root-LP phase (measured with HiGHS: 20 s asked, 37 s taken on a
5,000-node geometric graph).
"""

from __future__ import annotations

import functools
import importlib.util
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from exactquads import _validate as check
from exactquads.errors import InputError
from exactquads.highs import Model
from exactquads.mis.bound import lagrangian_bound
from exactquads.mis.graph import Graph, as_graph, checked_start, gather_rows
from exactquads.mis.greedy import greedy_vertices
from exactquads.mis.reduce import Kernel, kernelize
from exactquads.mis.result import MISResult, proven_result

__all__ = ["BACKENDS", "milp"]

_BATCH_COMPONENT = 64  # components with fewer vertices are batched together
_BATCH_SIZE = 4096  # up to this many vertices per batch
_REDUCE_SHARE = 0.25  # at most this share of the time limit on dominance reduction
_LAGRANGE_MIN = 10_000  # programs with this many columns get a Lagrangian bound first
_LAGRANGE_SHARE = 0.1  # of the program's time, at most
_PRESOLVE_MAX = 5000  # larger programs are solved without HiGHS presolve (time limit)


def _cliques_to_csr(cliques: Any, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Read the ``cliques`` argument as CSR ``(indptr, members)``."""
    if sp.issparse(cliques):
        matrix = sp.csr_array(cliques)
        if matrix.shape[1] != n:
            raise InputError(f"clique incidence matrix needs {n} columns, got {matrix.shape[1]}")
        matrix.sum_duplicates()
        matrix.eliminate_zeros()
        return matrix.indptr.astype(np.int64), matrix.indices.astype(np.int64)
    if isinstance(cliques, tuple) and len(cliques) == 2:
        indptr, members = (np.asarray(a) for a in cliques)
        if (
            indptr.ndim == 1
            and members.ndim == 1
            and indptr.size >= 1
            and np.issubdtype(indptr.dtype, np.integer)
            and (members.size == 0 or np.issubdtype(members.dtype, np.integer))
            and indptr[0] == 0
            and indptr[-1] == members.size
            and (np.diff(indptr) >= 0).all()
        ):
            return indptr.astype(np.int64), members.astype(np.int64)
    rows = []
    for k, clique in enumerate(cliques):
        array = np.asarray(clique).reshape(-1)
        if array.size and not np.issubdtype(array.dtype, np.integer):
            raise InputError(f"clique {k} must hold integer vertex indices, got {array.dtype}")
        rows.append(array.astype(np.int64))
    lengths = np.array([r.size for r in rows], dtype=np.int64)
    indptr = np.zeros(len(rows) + 1, dtype=np.int64)
    np.cumsum(lengths, out=indptr[1:])
    members = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
    return indptr, members


def _checked_cliques(graph: Graph, cliques: Any) -> sp.csr_array:
    """Clique incidence matrix (cliques x n, 0/1), each row verified to be a clique."""
    n = graph.n
    indptr, members = _cliques_to_csr(cliques, n)
    if members.size and (members.min() < 0 or members.max() >= n):
        bad = int(members[(members < 0) | (members >= n)][0])
        raise InputError(f"clique member {bad} is not a vertex (expected 0..{n - 1})")
    data = np.ones(members.size, dtype=np.int64)
    incidence = sp.csr_array((data, members, indptr), shape=(len(indptr) - 1, n))
    incidence.sum_duplicates()
    incidence.data[:] = 1
    sizes = np.diff(incidence.indptr)
    incidence = incidence[sizes >= 2]
    # Every pair of co-members must be an edge: pattern(B^T B) minus diagonal <= A.
    together = (incidence.T @ incidence).tocsr()
    together.setdiag(0)
    together.eliminate_zeros()
    together.data[:] = 1
    adjacency = graph.to_scipy().astype(np.int64)
    outside = together - together.multiply(adjacency)
    outside.eliminate_zeros()
    if outside.nnz:
        coo = sp.coo_array(outside)
        u, v = int(coo.row[0]), int(coo.col[0])
        raise InputError(f"a given clique is not a clique: vertices {u} and {v} are not adjacent")
    return incidence


def clique_cover(
    graph: Graph, given: sp.csr_array | None = None, *, deadline: float | None = None
) -> tuple[list[np.ndarray], np.ndarray]:
    """Cliques covering every edge: the given ones plus greedy cliques for the rest.

    Returns the list of greedy cliques and the (u, v) edges left uncovered when the
    deadline stopped the greedy cover (covered by edge rows instead).
    """
    adjacency = graph.to_scipy().astype(np.int64)
    if given is not None and given.shape[0]:
        together = (given.T @ given).tocsr()
        together.data[:] = 1
        uncovered = adjacency - together.multiply(adjacency)
        uncovered.eliminate_zeros()
    else:
        uncovered = adjacency
    coo = sp.triu(uncovered, k=1, format="coo")
    order = np.lexsort((coo.col, coo.row))
    rows, cols = coo.row[order].tolist(), coo.col[order].tolist()
    remaining: dict[int, set[int]] = {}
    for u, v in zip(rows, cols, strict=True):
        remaining.setdefault(u, set()).add(v)
        remaining.setdefault(v, set()).add(u)
    indptr, indices = graph.indptr, graph.indices
    neighbour_sets: dict[int, set[int]] = {}

    def neighbours(v: int) -> set[int]:
        found = neighbour_sets.get(v)
        if found is None:
            found = set(indices[indptr[v] : indptr[v + 1]].tolist())
            neighbour_sets[v] = found
        return found

    cliques: list[np.ndarray] = []
    for step, (u, v) in enumerate(zip(rows, cols, strict=True)):
        if v not in remaining[u]:
            continue
        if deadline is not None and step % 256 == 0 and time.perf_counter() > deadline:
            break
        clique = [u, v]
        candidates = neighbours(u) & neighbours(v)
        while candidates:
            # Prefer a candidate that covers uncovered edges to the clique so far.
            preferred = candidates & remaining[u]
            w = min(preferred) if preferred else min(candidates)
            clique.append(w)
            candidates &= neighbours(w)
        for i, a in enumerate(clique):
            row = remaining.get(a)
            if row is None:
                continue
            for b in clique[i + 1 :]:
                if b in row:
                    row.discard(b)
                    remaining[b].discard(a)
        cliques.append(np.array(clique, dtype=np.int64))
    left = [(u, v) for u, row in remaining.items() for v in row if u < v]
    return cliques, np.array(left, dtype=np.int64).reshape(-1, 2)


def _partition_bound(size: int, cliques: list[np.ndarray]) -> int:
    """Upper bound: number of parts of a greedy partition of the vertices into cliques."""
    seen: set[int] = set()
    parts = 0
    for clique in sorted(cliques, key=len, reverse=True):
        fresh = [v for v in clique.tolist() if v not in seen]
        if fresh:
            parts += 1
            seen.update(fresh)
    return parts + (size - len(seen))


def _program(rows: list[np.ndarray], size: int) -> sp.csr_array:
    """The clique rows as a (rows x size) 0/1 matrix."""
    lengths = np.array([r.size for r in rows], dtype=np.int64)
    row_ptr = np.zeros(len(rows) + 1, dtype=np.int64)
    np.cumsum(lengths, out=row_ptr[1:])
    return sp.csr_array(
        (np.ones(int(lengths.sum())), np.concatenate(rows), row_ptr), shape=(len(rows), size)
    )


def _run_highs(
    matrix: sp.csr_array, seconds: float, start: np.ndarray
) -> tuple[np.ndarray | None, float | None, bool]:
    """Solve with HiGHS (``start`` is unused: it made no difference, see the module
    docstring). Returns (x, upper bound or None, proven)."""
    rows, size = matrix.shape
    model = Model(
        maximize=True,
        time_limit=max(seconds, 0.01),
        mip_rel_gap=0.5 / (size + 1),
        presolve="on" if size <= _PRESOLVE_MAX else "off",
    )
    model.add_rows(np.full(rows, -np.inf), np.ones(rows))
    model.add_columns(np.ones(size), np.zeros(size), np.ones(size), matrix, integer=True)
    solution = model.solve()
    x = solution.values if solution.feasible else None
    return x, solution.bound, solution.status == "optimal"


def _run_scip(
    matrix: sp.csr_array, seconds: float, start: np.ndarray
) -> tuple[np.ndarray | None, float | None, bool]:
    """Solve with SCIP (PySCIPOpt): one set-packing row per clique, ``start`` (an
    independent set, column indices) given as a first solution. Returns (x,
    upper bound or None, proven)."""
    from pyscipopt import Model, quicksum

    size = matrix.shape[1]
    model = Model()
    model.hideOutput()
    model.setParam("limits/time", max(seconds, 0.01))
    model.setParam("limits/absgap", 0.999)  # integral objective: a gap below 1 is closed
    xs = [model.addVar(vtype="B", obj=1.0) for _ in range(size)]
    model.setMaximize()
    columns = matrix.indices.tolist()
    bounds = matrix.indptr.tolist()
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        model.addCons(quicksum(xs[j] for j in columns[a:b]) <= 1)  # presolve: set packing
    if start.size:
        solution = model.createSol()
        for j in start.tolist():
            model.setSolVal(solution, xs[j], 1.0)
        model.addSol(solution, free=True)
    model.optimize()
    x = None
    if model.getNSols():
        best = model.getBestSol()
        x = np.array([model.getSolVal(best, v) for v in xs])
    proven = model.getStatus() in ("optimal", "gaplimit")
    return x, model.getDualbound(), proven


@dataclass(frozen=True)
class Backend:
    """A MILP solver :func:`milp` can use: ``run(matrix, seconds, start)`` returns
    ``(x, upper bound or None, proven)``; `module` is what it imports beyond the
    dependencies (None: nothing), installed by the pip extra `extra`."""

    run: Callable[[sp.csr_array, float, np.ndarray], tuple[np.ndarray | None, float | None, bool]]
    module: str | None = None
    extra: str | None = None


#: MILP solvers ``exact`` can use, by name.
BACKENDS = {"highs": Backend(_run_highs), "scip": Backend(_run_scip, "pyscipopt", "scip")}


def _solve_part(
    graph: Graph,
    vertices: np.ndarray,
    position: np.ndarray,
    cliques: list[np.ndarray],
    edges: np.ndarray,
    start: np.ndarray,
    seconds: float,
    seed: int | None,
    target: int | None,
    backend: str,
) -> tuple[np.ndarray, int, bool]:
    """Solve one group of components; returns (chosen, upper bound, proven).

    ``vertices`` is sorted and ``position[vertices] == arange(len(vertices))``;
    ``start`` is an independent set (group positions): the result is never smaller;
    ``target`` (the caller's bound, as a size for this group) skips the program when the
    best set already reaches it.
    """
    size = vertices.size
    sub = graph.subgraph(vertices)
    chosen = greedy_vertices(sub, seed=seed)
    if start.size > chosen.size:
        chosen = start
    rows = [position[c] for c in cliques] + list(position[edges])
    bound = _partition_bound(size, rows)
    if not rows:  # no edges: everything
        return vertices, size, True
    if seconds <= 0 or chosen.size >= bound:
        return vertices[chosen], bound, chosen.size >= bound
    if target is not None and chosen.size >= target:
        return vertices[chosen], bound, False
    matrix = _program(rows, size)
    if size >= _LAGRANGE_MIN:
        # A bound that does not depend on HiGHS reaching its root LP in time.
        clock = time.perf_counter()
        bound = min(
            bound,
            lagrangian_bound(
                matrix, lower=int(chosen.size), deadline=clock + _LAGRANGE_SHARE * seconds
            ),
        )
        seconds -= time.perf_counter() - clock
        if chosen.size >= bound:
            return vertices[chosen], bound, True
    x, dual, proven = BACKENDS[backend].run(matrix, seconds, chosen)
    if x is not None:
        incumbent = np.flatnonzero(x > 0.5)
        if incumbent.size > chosen.size and not sub.to_scipy()[incumbent][:, incumbent].nnz:
            chosen = incumbent
    if dual is not None and math.isfinite(dual):
        bound = min(bound, math.floor(dual + 1e-6))
    if proven:
        bound = max(bound, int(chosen.size))  # dual tolerance: never below the optimum
    return vertices[chosen], bound, int(chosen.size) >= bound


def _kernel_start(kernel: Kernel, incumbent: np.ndarray | None, n: int) -> np.ndarray:
    """An independent set of the kernel from the caller's start, extended greedily."""
    if incumbent is None or kernel.kernel.n == 0:
        return np.zeros(0, dtype=np.int64)
    position = np.full(n, -1, dtype=np.int64)
    position[kernel.kept] = np.arange(kernel.kept.size)
    inside = position[incumbent]
    inside = inside[inside >= 0]
    graph = kernel.kernel
    blocked = np.zeros(graph.n, dtype=bool)
    blocked[inside] = True
    blocked[gather_rows(graph.indptr, graph.indices, inside)] = True
    free = np.flatnonzero(~blocked)
    if free.size:
        inside = np.concatenate([inside, free[greedy_vertices(graph.subgraph(free))]])
    return np.sort(inside)


def milp(
    graph: Any,
    *,
    time_limit: float | None = 60.0,
    cliques: Any = None,
    seed: int | None = None,
    start: Any = None,
    upper_bound: int | None = None,
    backend: str = "highs",
) -> MISResult:
    """Maximum independent set: kernelization, then a MILP per connected component.

    Parameters
    ----------
    graph : CSR arrays ``(indptr, indices)``, scipy.sparse matrix or networkx graph
        Undirected graph on vertices ``0..n-1``.
    time_limit : float or None
        Total seconds (reductions and cover building included); ``None`` for no limit.
    cliques : list of vertex arrays, ``(indptr, members)`` CSR tuple, or sparse matrix
        Vertex sets known to be cliques (each is checked); edges they miss get greedy
        cliques. A ``tuple`` of two integer arrays in CSR layout is read as CSR.
    seed : int, optional
        Tie-breaking seed of the greedy fallback used where time runs out.
    start : array of int, optional
        A known independent set (an incumbent, e.g. from a heuristic or a
        subproblem). The result is never smaller than it, and its size lets a
        component whose bound meets it stop early.
    upper_bound : int, optional
        An upper bound on the independence number that the *caller* proves (for a
        quad graph, the number of quads of a full quadrangulation). It is trusted,
        not checked: it is only a stopping rule (once the best set found reaches it
        the search stops and the status is ``"optimal"``, with
        ``stats["proof"] == "upper_bound"``) and it caps the reported ``bound``
        (``min`` of the solver's bound and it). It never constrains the search, so a
        wrong bound cannot make the solver miss a larger set it finds; but a bound
        below the true optimum that the search happens to reach yields a wrong
        ``"optimal"``, so pass only bounds you have proven. A bound below a set the
        solver holds is detectably wrong and raises :class:`InputError`.
    backend : "highs" or "scip"
        The MILP solver: HiGHS (default) or SCIP
        (PySCIPOpt, ``pip install 'exactquads[scip]'``); the module docstring says
        when each is better. Reported in ``stats["backend"]``.

    Returns
    -------
    MISResult
        ``solver="exact"``; ``status="optimal"`` when every component was proven (or
        the caller's bound was reached), else ``"feasible"`` with ``bound`` the
        vertices taken by the reductions plus the sum of the components' upper
        bounds (the solver's dual bound where it has one, else a clique partition bound).

    Examples
    --------
    >>> import networkx as nx
    >>> r = milp(nx.cycle_graph(7))
    >>> r.size, r.status, r.bound
    (3, 'optimal', 3)
    """
    clock = time.perf_counter()
    time_limit, upper_bound = _arguments(time_limit, upper_bound, backend)
    original = as_graph(graph)
    incumbent = None if start is None else checked_start(original, start)
    if upper_bound is not None and incumbent is not None and incumbent.size > upper_bound:
        raise InputError(
            f"upper_bound {upper_bound} is below the size {incumbent.size} of the start set"
        )
    given = None if cliques is None else _checked_cliques(original, cliques)
    stats: dict[str, Any] = {"n": original.n, "m": original.m, "backend": backend}
    answer = functools.partial(_answer, original, stats, upper_bound, clock)
    if upper_bound is not None and incumbent is not None and incumbent.size >= upper_bound:
        stats.update(kernel_n=original.n, kernel_m=original.m, reductions=[])
        return answer(incumbent, upper_bound, "upper_bound")

    vertices, bound = _reduced_and_solved(
        original, given, incumbent, clock, time_limit, upper_bound, seed, backend, stats
    )
    return answer(vertices, bound, None)


def _reduced_and_solved(
    original: Graph,
    given: sp.csr_array | None,
    incumbent: np.ndarray | None,
    clock: float,
    time_limit: float | None,
    upper_bound: int | None,
    seed: int | None,
    backend: str,
    stats: dict[str, Any],
) -> tuple[np.ndarray, int]:
    """:func:`milp` after its checks: the reductions (the independence number is
    kept), the clique cover and the kernel's programs; (the set, its bound), with
    what happened in `stats`; `time_limit` counts from `clock`, the call's start."""
    deadline = math.inf if time_limit is None else clock + time_limit
    reduce_deadline = math.inf if time_limit is None else clock + _REDUCE_SHARE * time_limit
    kernel = kernelize(original, deadline=reduce_deadline)
    reduce_seconds = time.perf_counter() - clock
    kernel_start = _kernel_start(kernel, incumbent, original.n)
    greedy_cliques, given_rows, left_edges = kernel_cover(
        kernel, given, deadline=None if time_limit is None else deadline
    )
    cover_seconds = time.perf_counter() - clock - reduce_seconds
    taken = int(kernel.taken.size)
    solved = _solve_kernel(
        kernel.kernel,
        greedy_cliques + given_rows,
        left_edges,
        kernel_start,
        deadline,
        seed=seed,
        backend=backend,
        target=None if upper_bound is None else upper_bound - taken,
    )
    vertices = kernel.lift(solved.chosen)
    if solved.proven < solved.programs:
        vertices = _never_below(vertices, original, seed, incumbent)
    stats.update(
        kernel_n=kernel.kernel.n,
        kernel_m=kernel.kernel.m,
        reduction_taken=taken,
        reductions=kernel.log,
        dominated_removed=int(original.n - kernel.kernel.n - taken),
        reduce_seconds=reduce_seconds,
        components=solved.components,
        programs=solved.programs,
        programs_proven=solved.proven,
        greedy_cliques=len(greedy_cliques),
        given_cliques=len(given_rows),
        edge_rows=int(left_edges.shape[0]),
        cover_seconds=cover_seconds,
    )
    return vertices, taken + solved.bound


def _never_below(
    vertices: np.ndarray, graph: Graph, seed: int | None, start: np.ndarray | None
) -> np.ndarray:
    """The largest of `vertices`, the plain greedy sets of `graph` and the start."""
    for tie_seed in {None, seed}:
        plain = greedy_vertices(graph, seed=tie_seed)
        if plain.size > vertices.size:
            vertices = plain
    if start is not None and start.size > vertices.size:
        vertices = start
    return vertices


def _arguments(time_limit: Any, upper_bound: Any, backend: Any) -> tuple[float | None, int | None]:
    """:func:`milp`'s time limit and caller bound, checked (and its backend usable)."""
    time_limit = check.seconds(time_limit)
    if backend not in BACKENDS:
        raise InputError(f"backend must be one of {', '.join(BACKENDS)}; got {backend!r}")
    needs = BACKENDS[backend]
    if needs.module is not None and importlib.util.find_spec(needs.module) is None:
        raise InputError(
            f"backend {backend!r} needs {needs.module}: pip install 'exactquads[{needs.extra}]'"
        )
    if time_limit is not None and not time_limit >= 0:
        raise InputError(f"time_limit must be >= 0 seconds, got {time_limit}")
    if upper_bound is not None:
        if isinstance(upper_bound, bool) or not isinstance(upper_bound, (int, np.integer)):
            raise InputError(f"upper_bound must be an integer, got {upper_bound!r}")
        upper_bound = int(upper_bound)
    return time_limit, upper_bound


def _answer(
    graph: Graph,
    stats: dict[str, Any],
    upper_bound: int | None,
    clock: float,
    vertices: np.ndarray,
    bound: int,
    proof: str | None,
) -> MISResult:
    """:func:`milp`'s result: the bound capped by the caller's, and what a proof rests on."""
    if upper_bound is not None:
        if vertices.size > upper_bound:
            raise InputError(
                f"upper_bound {upper_bound} is below the size {vertices.size} of an "
                "independent set found"
            )
        if upper_bound < bound:
            bound = upper_bound
            if proof is None and vertices.size >= bound:
                proof = "upper_bound"
    if proof is None and vertices.size >= bound:
        proof = "solver"
    return proven_result(
        graph, vertices, solver="milp", bound=bound, proof=proof, clock=clock, stats=stats
    )


def kernel_cover(
    kernel: Kernel, given: sp.csr_array | None, *, deadline: float | None
) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray]:
    """The clique rows of a kernel: greedy cliques, the caller's cliques restricted
    to it (those with two members or more left) and the (u, v) edges left uncovered."""
    rows: list[np.ndarray] = []
    if given is not None:
        given = sp.csr_array(given[:, kernel.kept])
        given = given[np.diff(given.indptr) >= 2]
        if given.shape[0]:
            rows = np.split(given.indices.astype(np.int64), given.indptr[1:-1])
    greedy_cliques, left = clique_cover(kernel.kernel, given, deadline=deadline)
    return greedy_cliques, rows, left


@dataclass(frozen=True)
class _Solved:
    chosen: np.ndarray  # kernel vertices
    bound: int  # on the kernel's independence number
    components: int
    programs: int
    proven: int


def _solve_kernel(
    csr: Graph,
    cliques: list[np.ndarray],
    edges: np.ndarray,
    start: np.ndarray,
    deadline: float,
    *,
    seed: int | None,
    backend: str,
    target: int | None,
) -> _Solved:
    """One vertex of every complete component, a program per group of the others.

    Groups are solved smallest first, each in its share (by size) of the time
    left; unused time flows on. `target` (the caller's bound on the kernel)
    stops the last group once the whole set reaches it."""
    n = csr.n
    count, labels = connected_components(csr.to_scipy(), directed=False)
    sizes = np.bincount(labels, minlength=count)
    edge_counts = np.bincount(labels, weights=csr.degrees(), minlength=count) // 2
    complete = edge_counts == sizes * (sizes - 1) // 2  # includes isolated vertices
    # Complete components (isolated vertices too): one vertex, the smallest.
    first_vertex = np.full(count, n, dtype=np.int64)
    np.minimum.at(first_vertex, labels, np.arange(n, dtype=np.int64))
    chosen = [first_vertex[complete]]
    bound = found = int(complete.sum())
    clique_owner: dict[int, list[np.ndarray]] = {}
    for clique in cliques:
        clique_owner.setdefault(int(labels[clique[0]]), []).append(clique)
    edge_owner: dict[int, list[np.ndarray]] = {}
    for edge in edges:
        edge_owner.setdefault(int(labels[edge[0]]), []).append(edge)
    hard = np.flatnonzero(~complete)
    groups = _groups(hard, sizes)
    vertices_by_label = np.split(np.argsort(labels, kind="stable"), np.cumsum(sizes)[:-1])
    in_start = np.zeros(n, dtype=bool)
    in_start[start] = True
    pending = int(sizes[hard].sum())
    proven = 0
    position = np.zeros(n, dtype=np.int64)
    for index, group in enumerate(groups):
        members = np.sort(np.concatenate([vertices_by_label[g] for g in group]))
        position[members] = np.arange(members.size)
        budget = (deadline - time.perf_counter()) * members.size / max(pending, 1)
        group_edges = [e for g in group for e in edge_owner.get(g, [])]
        # The caller's bound is a stopping rule for the last (largest) group only:
        # the others' best sets are fixed by then, so it is the size still missing.
        last = target is not None and index == len(groups) - 1
        part, upper, solved = _solve_part(
            csr,
            members,
            position,
            [c for g in group for c in clique_owner.get(g, [])],
            np.array(group_edges, dtype=np.int64).reshape(-1, 2),
            np.flatnonzero(in_start[members]),
            budget,
            seed,
            target - found if last else None,
            backend,
        )
        chosen.append(part)
        found += int(part.size)
        bound += upper
        proven += solved
        pending -= members.size
    return _Solved(np.concatenate(chosen), bound, int(count), len(groups), int(proven))


def _groups(hard: np.ndarray, sizes: np.ndarray) -> list[list[int]]:
    """Component labels in groups: small components batched, smallest first."""
    hard = hard[np.argsort(sizes[hard], kind="stable")]
    groups: list[list[int]] = []
    batch: list[int] = []
    batch_size = 0
    for label in hard.tolist():
        if sizes[label] >= _BATCH_COMPONENT:
            groups.append([label])
            continue
        batch.append(label)
        batch_size += int(sizes[label])
        if batch_size >= _BATCH_SIZE:
            groups.append(batch)
            batch, batch_size = [], 0
    if batch:
        groups.append(batch)
    groups.sort(key=lambda g: int(sizes[g].sum()))
    return groups
