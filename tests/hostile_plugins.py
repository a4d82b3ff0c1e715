"""Hostile plugins: solvers, candidate sources, height laws and executors that
raise, return garbage or claim what they did not prove. Module-level functions,
so they pickle into worker processes and load as ``hostile_plugins:NAME`` on
the command line (tests/ is on sys.path under pytest)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

from exactquads.mis.result import MISResult
from exactquads.quads.candidate_result import CandidateResult


class Boom(RuntimeError):
    """What the raising plugins raise."""


# ---------------------------------------------------------------- solvers


def solver_raises(problem):
    raise Boom("the solver blew up")


def solver_none(problem):
    return None


def solver_int(problem):
    return 3


def solver_float_vertices(problem):
    return [0.0, 1.5]


def solver_strings(problem):
    return "0 1"


def solver_out_of_range(problem):
    return [0, problem.graph.n + 5]


def solver_negative(problem):
    return [-1]


def solver_duplicates(problem):
    return [0, 0]


def solver_two_dimensional(problem):
    return [[0], [1]]


def solver_not_independent(problem):
    """Every vertex: not independent on any graph with an edge."""
    return np.arange(problem.graph.n)


def solver_false_optimal(problem):
    """One vertex, claimed optimal with bound 1."""
    vertices = np.zeros(1, dtype=np.int64)
    return MISResult(vertices, 1, "liar", "optimal", 1, 0.0)


def solver_false_bound(problem):
    """The empty set with a bound below a set the library knows (the start)."""
    return MISResult(np.zeros(0, dtype=np.int64), 0, "liar", "feasible", 0, 0.0)


def solver_bad_result(problem):
    """An MISResult whose size and status are not what its vertices say."""
    return MISResult(np.zeros(1, dtype=np.int64), 7, "liar", "proven", None, 0.0)


def solver_start(problem):
    """The library's own start, claimed optimal: checked only when it reaches the bound."""
    start = problem.start if problem.start is not None else np.zeros(0, dtype=np.int64)
    return MISResult(np.sort(start), int(start.size), "start", "optimal", int(start.size), 0.0)


# ---------------------------------------------------------------- candidate sources


def source_raises(ps, lifting):
    raise Boom("the source blew up")


def source_none(ps, lifting):
    return None


def source_garbage(ps, lifting):
    return "garbage"


def source_float_rows(ps, lifting):
    return np.array([[0.5, 1.0, 2.0, 3.0]])


def source_out_of_range(ps, lifting):
    return np.array([[0, 1, 2, ps.n + 3]])


def source_wrong_shape(ps, lifting):
    return np.array([[0, 1, 2]])


def source_ragged(ps, lifting):
    return [[0, 1, 2, 3], [0, 1]]


def source_fake_result(ps, lifting):
    """A CandidateResult whose rows are not valid quads (every 4 consecutive points)."""
    rows = np.array([[i, i + 1, i + 2, i + 3] for i in range(ps.n - 3)], dtype=np.int64)
    stats = {"iterations": [], "totals": {"candidates": len(rows)}, "timings": {}}
    return CandidateResult(quads=rows, first_iteration=np.full(len(rows), -1), stats=stats)


# ---------------------------------------------------------------- height laws


def law_raises(xy, c, rng):
    raise Boom("the law blew up")


def law_none(xy, c, rng):
    return None


def law_complex(xy, c, rng):
    return c * rng.random(len(xy)) + 1j


def law_nan(xy, c, rng):
    heights = c * rng.random(len(xy))
    heights[0] = np.nan
    return heights


def law_wrong_shape(xy, c, rng):
    return c * rng.random((len(xy), 2))


def law_strings(xy, c, rng):
    return ["high"] * len(xy)


# ---------------------------------------------------------------- executors


class ExecutorRaises(ThreadPoolExecutor):
    """An executor whose map fails by itself."""

    def map(self, function, *iterables, **options):
        raise Boom("the executor blew up")


class ExecutorDrops(ThreadPoolExecutor):
    """An executor whose map returns fewer results than tasks."""

    def map(self, function, *iterables, **options):
        return list(super().map(function, *iterables, **options))[:-1]


def solver_exact_claim(problem):
    """An honest claim: the exact solver's set, "optimal" as it says."""
    from exactquads import mis

    return mis.solve(problem.graph, "exact", upper_bound=problem.upper_bound, time_limit=5)


def solver_vandal(problem):
    """Tries to rewrite the graph and the start in place."""
    problem.graph.indices[:] = 0
    return []


def source_vandal(ps, lifting):
    """Tries to move the points in place."""
    ps.ints[:] = 0
    return []


def law_vandal(xy, c, rng):
    """Tries to move the points CGAL sees in place."""
    xy *= 2
    return c * rng.random(len(xy))


class _Treacherous:
    """A value that fails when it is read: iterating or converting it raises."""

    def __iter__(self):
        raise Boom("cannot iterate me")

    def __array__(self, *args, **kwargs):
        raise Boom("cannot convert me")

    def __len__(self):
        return 3

    def __repr__(self):
        raise Boom("cannot print me")


def solver_treacherous(problem):
    return _Treacherous()


def source_treacherous(ps, lifting):
    return _Treacherous()


def law_treacherous(xy, c, rng):
    return _Treacherous()


# ---------------------------------------------------------------- honest delegates


def source_delegate(ps, lifting):
    """The library's "both" source, through the plugin door (a re-checked CandidateResult)."""
    from exactquads.quads.candidates import candidate_quads

    return candidate_quads(ps, candidates="both", lifting=lifting)


def law_delegate(xy, c, rng):
    """The library's uniform law, through the plugin door."""
    from exactquads.quads.lifting import uniform_heights

    return uniform_heights(xy, c, rng)
