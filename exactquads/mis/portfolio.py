"""One call for a maximum independent set: warm starts, layered exact subproblems, budgets.

:func:`solve` runs a solver picked by name from :data:`SOLVERS` (or given as a
callable, like networkx's ``flow_func=``) inside one strategy:

1. **Warm start.** The min-degree greedy set and any ``starts`` the caller knows
   (for quad graphs: the triangle-pairing baseline) are compared; the largest is
   handed to the solver. A start that reaches ``upper_bound`` is optimal, and no
   search is run. The time budget counts from here: starts are not search.
2. **Layered exact subproblems** (``"local"``). ``layers`` are growing vertex subsets (for quad
   graphs: the quads of the first k liftings plus the pairing's quads). Each
   subproblem's optimum is an independent set of the whole graph, and a small one
   is solved in seconds where the whole graph is not (700 random points, 100
   liftings: 9,744 quads proven 678 in 7 s; all 20,657 quads unproven in 60 s).
   The best set so far is the next subproblem's incumbent; deepening stops at the
   first subproblem not proven in its share of the time, or when the best set
   reaches ``upper_bound``.
3. **The solver** on the whole graph with what time is left.

Built-in solvers: ``"greedy"`` (the min-degree heuristic alone, no start, no
budget), ``"local"`` (subproblems in half of the time when the graph has at most
60,000 vertices, then iterated local search from the best set; 10 s by default)
and ``"exact"`` (60 s by default, wall-clock from the call of :func:`solve`,
starts and cliques included): :func:`~exactquads.mis.lns.lns`, whose exact LP
bound is computed first; then local search from the best start, stopping at that
bound; then the region search with the time left ("exact" does not solve the
layers: the region search gains more in that time). Its answer is never smaller
than any start, and ``log["lns"]["proof"]`` says what an ``"optimal"`` rests on:
the caller's ``upper_bound``, the exact dual bound, or (``"milp"``) HiGHS's
float verdict that no set reaches that bound.

A solver is a function of one :class:`Problem` returning an :class:`MISResult`
or the vertices of an independent set; :func:`register_solver` names it.

Examples
--------
>>> import networkx as nx
>>> r = solve(nx.cycle_graph(9), "exact", upper_bound=4)
>>> r.size, r.status, r.bound, r.log["start"]
(4, 'optimal', 4, {'greedy': 4})
>>> register_solver("evens", lambda problem: range(0, problem.graph.n - 1, 2))
>>> solve(nx.path_graph(6), "evens").vertices.tolist()
[0, 2, 4]
>>> del SOLVERS["evens"]
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from exactquads import _validate as check
from exactquads.errors import InputError
from exactquads.mis.graph import Graph, as_graph, check_independent, checked_start, edge_inside
from exactquads.mis.greedy import greedy, greedy_vertices
from exactquads.mis.lns import lns
from exactquads.mis.local import local_search
from exactquads.mis.milp import _cliques_to_csr, milp
from exactquads.mis.result import MISResult, make_result
from exactquads.plugins import Plugin, own

__all__ = [
    "SOLVERS",
    "Problem",
    "SolverRecord",
    "register_solver",
    "solve",
    "solver_record",
    "time_budget",
]

_LAYER_SHARE = 0.5  # of "local"'s remaining time, per layered subproblem
_LOCAL_EXACT_SHARE = 0.5  # share of "local"'s time on exact subproblems
_LOCAL_EXACT_MAX = 60_000  # "local" solves subproblems only below this many vertices
_EXACT_LOCAL_SHARE = 0.05  # of "exact"'s time on local search from the start


@dataclass(frozen=True, eq=False)
class Problem:
    """What a solver is asked: the graph, the best known start, budgets and hints.

    Attributes
    ----------
    graph
        The canonical graph.
    start
        Sorted vertices of the largest warm start (independent), or None for
        solvers registered with ``warm_start=False``.
    layers
        ``(label, vertices)`` pairs of growing sorted vertex subsets to solve
        exactly first (may be empty).
    time_limit
        Seconds for the search: the caller's, else the default of the solver's
        record (None: no limit).
    upper_bound
        A proven upper bound on the independence number, or None.
    seed
        Seed of the solver's random choices.
    log
        A dict the solver may add entries to; it becomes the result's ``log``.
    started
        ``time.perf_counter()`` when :func:`solve` was called: a solver whose time
        limit is wall-clock for the whole call (``"exact"``) counts from here.
    deadline
        A ``time.perf_counter()`` by which the call returns, setup included (the
        caller's whole-call limit), or None: the budgets alone.
    """

    graph: Graph
    start: np.ndarray | None
    layers: tuple[tuple[Any, np.ndarray], ...]
    time_limit: float | None
    upper_bound: int | None
    seed: int | None
    log: dict[str, Any]
    _cliques: Any = field(default=None, repr=False)
    started: float = field(default_factory=time.perf_counter)
    _resolved: list = field(default_factory=list, repr=False)
    deadline: float | None = None

    def ends(self, deadline: float) -> float:
        """`deadline`, or the caller's when that is earlier."""
        return deadline if self.deadline is None else min(deadline, self.deadline)

    def cliques(self) -> Any:
        """The caller's cliques (computed on the first call if given as a function)."""
        if not self._resolved:
            given = self._cliques() if callable(self._cliques) else self._cliques
            self._resolved.append(given)
        return self._resolved[0]


#: A solver: a :class:`Problem` in, an :class:`MISResult` or independent vertices out.
Solver = Callable[[Problem], Any]


@dataclass(frozen=True)
class SolverRecord:
    """A solver and what its callers need to know of it (an entry of :data:`SOLVERS`).

    Attributes
    ----------
    name
        Its name in :data:`SOLVERS` (``mis=`` of :func:`exactquads.quadrangulate`),
        or the function's name for an unregistered callable.
    function
        The solver: a :class:`Problem` in, an :class:`MISResult` or the vertices of
        an independent set out.
    warm_start
        Whether it gets the best start (and :func:`solve` stops at once when that
        start reaches ``upper_bound``).
    time_limit
        Its default budget in seconds when the caller gives none (None: no limit).
    proves
        Whether its ``"optimal"`` is the library's own proof, with the basis named
        in the result's ``stats["proof"]``.
    tiles
        Whether it may run inside the tiles of a tiled quadrangulation.
    clique_share
        Share of its time limit the caller may spend building the clique rows it
        asks for (None: they are setup, not counted in its time).
    windows
        The mode of the improvement stage (:mod:`exactquads.improve`: "local" or
        "exact") that stands for it where the whole graph does not fit its budget:
        in tiled runs and on graphs above :data:`exactquads.improve.WHOLE_GRAPH_MAX`
        vertices, the greedy answer improved window by window (None: it runs on
        the whole graph only).
    """

    name: str
    function: Solver
    warm_start: bool = True
    time_limit: float | None = None
    proves: bool = False
    tiles: bool = False
    clique_share: float | None = None
    windows: str | None = None


#: Registered solvers by name (a live registry: the CLI and the pipeline read it).
SOLVERS: dict[str, SolverRecord] = {}


def register_solver(
    name: str,
    function: Solver,
    *,
    warm_start: bool = True,
    time_limit: float | None = None,
    proves: bool = False,
    tiles: bool = False,
    clique_share: float | None = None,
    windows: str | None = None,
) -> None:
    """Make ``function`` available as ``solve(graph, name)`` (and ``quadrangulate(mis=name)``).

    ``function(problem)`` gets a :class:`Problem` (read-only) and returns an
    :class:`MISResult` or the vertices of an independent set, checked at the
    plugin boundary (:mod:`exactquads.plugins`: anything else, or an exception,
    is an InputError naming it); its ``"optimal"`` or bound is its claim
    (``log["claim"]``), the result optimal only when the set reaches the
    caller's ``upper_bound``, whatever ``proves`` says. The
    keywords are the fields of its :class:`SolverRecord` (see :func:`solver_record`); with
    ``warm_start=False`` it gets no start (and no early stop at ``upper_bound``).
    Registering an existing name replaces it.
    """
    if not isinstance(name, str) or not name:
        raise InputError(f"solver name must be a non-empty string, got {name!r}")
    if not callable(function):
        raise InputError(f"solver {name!r} must be callable, got {type(function).__name__}")
    if clique_share is not None:
        clique_share = check.real(clique_share, "clique_share", low=0.0, high=1.0)
    SOLVERS[name] = SolverRecord(
        name,
        function,
        warm_start=bool(warm_start),
        time_limit=check.seconds(time_limit),
        proves=bool(proves),
        tiles=bool(tiles),
        clique_share=clique_share,
        windows=_window_mode(windows),
    )


def _window_mode(windows: Any) -> str | None:
    if windows not in (None, "local", "exact"):
        raise InputError(f"windows must be None, 'local' or 'exact', got {windows!r}")
    return windows


def solver_record(solver: str | Solver | SolverRecord) -> SolverRecord:
    """The record of a registered name, or an anonymous one (warm start, no
    default budget, no proof, not in tiles) wrapping a callable.

    >>> solver_record("exact").time_limit, solver_record(len).name
    (60.0, 'len')
    """
    if isinstance(solver, SolverRecord):
        return solver
    if callable(solver):
        return SolverRecord(getattr(solver, "__name__", type(solver).__name__), solver)
    if not isinstance(solver, str) or solver not in SOLVERS:
        raise InputError(f"mis must be one of {', '.join(SOLVERS)}; got {solver!r}")
    return SOLVERS[solver]


def time_budget(solver: str | Solver | SolverRecord, time_limit: float | None) -> float | None:
    """Seconds a solver runs for: `time_limit`, else its record's default (None:
    no limit)."""
    return solver_record(solver).time_limit if time_limit is None else time_limit


def _best(*sets: np.ndarray | None) -> np.ndarray | None:
    """The largest of the given sets (the first of equal size)."""
    best = None
    for candidate in sets:
        if candidate is not None and (best is None or candidate.size > best.size):
            best = candidate
    return best


def solve(
    graph: Any,
    method: str | Solver = "greedy",
    *,
    starts: Mapping[str, Any] | Callable[[], Mapping[str, Any]] | None = None,
    cliques: Any = None,
    layers: Mapping[Any, Any] | Sequence[tuple[Any, Any]] | Callable[[], Any] | None = None,
    time_limit: float | None = None,
    upper_bound: int | None = None,
    seed: int | None = None,
    deadline: float | None = None,
) -> MISResult:
    """A large independent set of ``graph`` by the named solver, warm-started.

    Parameters
    ----------
    graph
        Anything :func:`~exactquads.mis.graph.as_graph` accepts.
    method
        A name in :data:`SOLVERS` (``"greedy"``, ``"local"``, ``"exact"`` or one
        registered) or a solver function (see :func:`register_solver`).
    starts
        Named independent sets to start from, beside the greedy set (None values
        are skipped; their sizes are logged), or a function returning them, called
        only for a solver that takes a start.
    cliques
        Cliques of the graph for the exact solves (as :func:`milp` takes them), or
        a function returning them, called only if a solver asks.
    layers
        Growing vertex subsets to solve exactly first, ``{label: vertices}`` or
        ``(label, vertices)`` pairs, smallest first; or a function returning them,
        called only for a solver that takes a start.
    time_limit
        Seconds of search (None: the default of the solver's record, 10 s local,
        60 s exact).
    upper_bound
        A proven upper bound (trusted, not checked): reaching it stops the search,
        it caps the reported bound, and a set of that size is ``"optimal"``.
    seed
        Seed of the solver's random choices (the greedy start breaks ties by index).
    deadline
        A ``time.perf_counter()`` by which the search ends, setup (cliques, layers)
        included: a limit for the whole call, which the budgets then never pass.

    Returns
    -------
    MISResult
        Checked independent. ``log`` holds ``start`` (sizes of the starts),
        ``layers`` (one entry per exact solve: label, vertices, size, status,
        bound, seconds) and ``stopped`` when the start reached ``upper_bound``.

    Raises
    ------
    InputError
        On an unknown method, a start that is not independent, or a set larger
        than ``upper_bound``.
    """
    clock = started = time.perf_counter()
    graph = as_graph(graph)
    record = solver_record(method)
    name, warm = record.name, record.warm_start
    log: dict[str, Any] = {}
    start = None
    if callable(layers):  # only solvers with a warm start get them
        layers = layers() if warm else None
    if isinstance(layers, Mapping):
        layers = layers.items()
    subsets = tuple((label, np.unique(np.asarray(v, dtype=np.int64))) for label, v in layers or ())
    if warm:
        given = dict((starts() if callable(starts) else starts) or {})
        named = {"greedy": greedy_vertices(graph)}
        named.update({k: checked_start(graph, v) for k, v in given.items() if v is not None})
        start = np.unique(_best(*named.values()))
        log["start"] = {k: int(named[k].size) if k in named else None for k in ["greedy", *given]}
        if upper_bound is not None and start.size >= upper_bound:
            log["stopped"] = "the start reached the upper bound"
            chosen = make_result(
                graph,
                start,
                solver=name,
                status="optimal",
                bound=upper_bound,
                seconds=time.perf_counter() - clock,
            )
            return _finish(graph, chosen, upper_bound, log)
        clock = time.perf_counter()
    budget = time_budget(record, time_limit)
    problem = Problem(
        graph, start, subsets, budget, upper_bound, seed, log, cliques, started, deadline=deadline
    )
    plugin = _plugin(record)
    answer = plugin.call(record.function, problem)
    if not plugin.builtin:  # a plugin's set is checked, its optimal or bound is its claim
        vertices, claim = _plugin_answer(plugin, answer, graph)
        if claim is not None:
            log["claim"] = {"solver": plugin.name, **claim, "checked": False}
        seconds = time.perf_counter() - clock
        answer = make_result(
            graph, vertices, solver=name, status="feasible", bound=None, seconds=seconds
        )
    result = _finish(graph, answer, upper_bound, log)
    if "claim" in log:  # checked only where the set reaches the caller's proven bound
        log["claim"]["checked"] = result.status == "optimal"
    return result


def _plugin(record: SolverRecord) -> Plugin:
    """The record's solver at the plugin boundary (by its registered name, if any)."""
    registered = SOLVERS.get(record.name) is record
    return Plugin.of("solver", record.function, record.name if registered else None)


_VERTICES = "an MISResult or the vertices of an independent set (integers 0..n-1, each once)"


def _plugin_answer(plugin: Plugin, answer: Any, graph: Graph) -> tuple[np.ndarray, dict | None]:
    """The sorted vertices a plugin solver returned, checked an independent set
    of `graph`, and its claim (``{"status", "bound"}`` when it reported
    ``"optimal"`` or a bound, else None): never taken as proven here."""
    if answer is None or isinstance(answer, (str, bytes)):
        raise plugin.returned(answer, _VERTICES)
    with plugin.checking(answer, _VERTICES):  # an InputError below names what is wrong
        claim = _claim(answer) if isinstance(answer, MISResult) else None
        chosen = _vertices(answer.vertices if isinstance(answer, MISResult) else answer, graph)
        if isinstance(answer, MISResult) and answer.size != chosen.size:
            raise InputError(f"size {answer.size} of {chosen.size} vertices")
        if claim and claim["bound"] is not None and claim["bound"] < chosen.size:
            raise InputError(f"bound {claim['bound']} below its own set")
    return chosen, claim


def _claim(answer: MISResult) -> dict | None:
    """What a plugin's MISResult claims beyond its set (None: nothing)."""
    if answer.status not in ("optimal", "feasible"):
        raise InputError(f"status {answer.status!r}")
    bound = answer.bound
    if bound is not None and (isinstance(bound, bool) or not isinstance(bound, (int, np.integer))):
        raise InputError(f"bound {bound!r} is not an integer")
    if answer.status == "optimal" or bound is not None:
        return {"status": answer.status, "bound": None if bound is None else int(bound)}
    return None


def _vertices(vertices: Any, graph: Graph) -> np.ndarray:
    """A plugin's `vertices` as sorted int64, or the InputError naming why not."""
    if vertices is None or isinstance(vertices, (str, bytes)) or np.ndim(vertices) == 0:
        raise InputError("not a sequence of vertices")
    array = np.asarray(vertices if isinstance(vertices, np.ndarray) else list(vertices))
    if array.ndim != 1:
        raise InputError(f"shape {array.shape}")
    if array.size == 0:
        return np.zeros(0, dtype=np.int64)
    if array.dtype.kind not in "iu":
        raise InputError(f"dtype {array.dtype}")
    array = array.astype(np.int64)
    outside = np.flatnonzero((array < 0) | (array >= graph.n))
    if outside.size:
        raise InputError(f"vertex {int(array[outside[0]])} of a graph on 0..{graph.n - 1}")
    chosen = np.sort(array)
    repeated = np.flatnonzero(chosen[1:] == chosen[:-1])
    if repeated.size:
        raise InputError(f"vertex {int(chosen[repeated[0]])} twice")
    edge = edge_inside(graph, chosen)
    if edge is not None:
        raise InputError("vertices {} and {} are adjacent".format(*edge))
    return chosen


def _finish(graph: Graph, result: MISResult, upper_bound: int | None, log: dict) -> MISResult:
    """Check the set, apply the caller's bound, attach the log."""
    check_independent(graph, result.vertices)
    bound = result.bound
    if upper_bound is not None:
        if result.size > upper_bound:
            raise InputError(
                f"upper_bound {upper_bound} is below the size {result.size} of an "
                "independent set found"
            )
        bound = upper_bound if bound is None else min(bound, upper_bound)
    optimal = result.status == "optimal" or result.size == bound
    return replace(result, bound=bound, status="optimal" if optimal else result.status, log=log)


# ---------------------------------------------------------------- built-in solvers


def _greedy(problem: Problem) -> MISResult:
    return greedy(problem.graph)


def _local(problem: Problem) -> MISResult:
    graph = problem.graph
    budget = problem.time_limit
    clock = time.perf_counter()
    deadline = clock + budget
    start = problem.start
    if problem.layers and 0 < graph.n <= _LOCAL_EXACT_MAX:
        cliques = problem.cliques()
        deadline += time.perf_counter() - clock  # building cliques is setup, not search
        sub_deadline = problem.ends(time.perf_counter() + _LOCAL_EXACT_SHARE * budget)
        start = _layered(problem, cliques, sub_deadline)
    remaining = max(problem.ends(deadline) - time.perf_counter(), 0.0)
    result = local_search(
        graph, start=start, time_limit=remaining, seed=problem.seed, upper_bound=problem.upper_bound
    )
    problem.log["local"] = {k: result.stats[k] for k in ("stopped", "iterations", "exact_stage")}
    return result


def _exact(problem: Problem) -> MISResult:
    """:func:`~exactquads.mis.lns.lns` on the whole graph, refined first (once its
    bound is known) by local search from the start; all within the time limit
    counted from the call of :func:`solve`. The layers are not solved: on 700
    random points the 20-lifting layer took 15 s and, on half of the sets, ended
    unproven below its start; the region search does more with that time."""
    graph = problem.graph
    deadline = problem.ends(problem.started + problem.time_limit)
    cliques = problem.cliques()

    def refine(start: np.ndarray, bound: int, until: float) -> np.ndarray:
        remaining = until - time.perf_counter()
        searched = local_search(
            graph,
            start=start,
            time_limit=_EXACT_LOCAL_SHARE * remaining,
            seed=problem.seed,
            upper_bound=bound,
        )
        problem.log["local"] = searched.size
        return _best(start, searched.vertices)

    result = lns(
        graph,
        cliques=cliques,
        start=problem.start,
        time_limit=max(deadline - time.perf_counter(), 0.0),
        upper_bound=problem.upper_bound,
        seed=problem.seed,
        refine=refine,
    )
    problem.log["lns"] = {
        key: result.stats.get(key)
        for key in ("lp", "complementary", "regions", "improvements", "proof")
    }
    return replace(result, solver="exact")


def _restrict_cliques(cliques: Any, members: np.ndarray, n: int) -> tuple:
    """The cliques restricted to `members` (renumbered), as a CSR ``(indptr, members)``."""
    if cliques is None:
        return np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64)
    indptr, flat = _cliques_to_csr(cliques, n)
    position = np.full(n, -1, dtype=np.int64)
    position[members] = np.arange(members.size)
    rows = len(indptr) - 1
    owner = np.repeat(np.arange(rows), np.diff(indptr))
    mapped = position[flat]
    inside = mapped >= 0
    counts = np.bincount(owner[inside], minlength=rows)
    keep_row = counts >= 2
    inside &= keep_row[owner]
    counts = counts[keep_row]
    restricted = np.zeros(counts.size + 1, dtype=np.int64)
    np.cumsum(counts, out=restricted[1:])
    return restricted, mapped[inside]


def _entry(label: Any, vertices: int, result: MISResult) -> dict[str, Any]:
    return {
        "layer": label,
        "vertices": vertices,
        "size": result.size,
        "status": result.status,
        "bound": result.bound,
        "seconds": result.seconds,
    }


def _layered(problem: Problem, cliques: Any, deadline: float) -> np.ndarray | None:
    """Exact solves of the growing layers, each in :data:`_LAYER_SHARE` of the
    remaining time, each from the best set so far, until one is not proven.

    Returns the best set; logs every solve under ``problem.log["layers"]``.
    """
    graph, ceiling, seed = problem.graph, problem.upper_bound, problem.seed
    m = graph.n
    best = problem.start
    log = problem.log.setdefault("layers", [])
    done = 0
    for label, members in problem.layers:
        if best is not None and ceiling is not None and best.size >= ceiling:
            break
        if members.size <= done or members.size == m:
            continue
        remaining = deadline - time.perf_counter()
        if remaining <= 0:
            break
        position = np.full(m, -1, dtype=np.int64)
        position[members] = np.arange(members.size)
        sub_start = None
        if best is not None:
            mapped = position[best]
            sub_start = mapped[mapped >= 0]
        result = milp(
            graph.subgraph(members),
            time_limit=remaining * _LAYER_SHARE,
            cliques=_restrict_cliques(cliques, members, m),
            start=sub_start,
            seed=seed,
            upper_bound=ceiling,
        )
        best = _best(best, members[result.vertices])
        log.append(_entry(label, int(members.size), result))
        done = members.size
        if result.status != "optimal":
            break
    return best


register_solver("greedy", own(_greedy), warm_start=False, tiles=True)
register_solver("local", own(_local), time_limit=10.0, windows="local")
# "exact"'s limit is wall clock for the whole call of solve, so the cliques it asks
# for get a share of it; "local" counts building them as setup (but for a caller's deadline)
register_solver(
    "exact", own(_exact), time_limit=60.0, proves=True, clique_share=0.25, windows="exact"
)
