"""An independent-set solver plugged in from outside the package, end to end.

The toy solver below is first fit: scan the vertices in index order and take each
one with no neighbour taken yet. It is registered by name and passed as a callable
to :func:`exactquads.quadrangulate`; the results must be certified.
"""

from __future__ import annotations

import itertools
from fractions import Fraction

import networkx as nx
import numpy as np
import pytest

import exactquads
from exactquads import mis
from exactquads.errors import InputError

# 30 distinct random lattice points: the greedy start stays below floor(q(n, h)), so
# the solver is asked.
POINTS = [tuple(p) for p in np.unique(np.random.default_rng(5).integers(0, 60, (30, 2)), axis=0)]


def first_fit(problem: mis.Problem) -> np.ndarray:
    """The toy solver: a maximal independent set, smallest index first."""
    graph = problem.graph
    taken = np.zeros(graph.n, dtype=bool)
    for v in range(graph.n):
        if not taken[graph.neighbours(v)].any():
            taken[v] = True
    return np.flatnonzero(taken)


@pytest.fixture
def registered():
    mis.register_solver("first_fit", first_fit)
    yield "first_fit"
    del mis.SOLVERS["first_fit"]


def _interiors_meet(p, q) -> bool:
    """Brute force with Fractions: two convex quads' interiors meet iff no edge of
    either separates them (separating axis, strict on the open interiors)."""

    def side(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    for poly, other in ((p, q), (q, p)):
        for a, b in zip(poly, poly[1:] + poly[:1], strict=True):  # ccw: inside is left
            if all(side(a, b, c) <= 0 for c in other):
                return False
    return True


def _check_independently(result) -> None:
    points = [tuple(Fraction(c) for c in POINTS[i]) for i in range(len(POINTS))]
    quads = [[points[i] for i in row] for row in result.quads.tolist()]
    for p, q in itertools.combinations(quads, 2):
        assert not _interiors_meet(p, q)


def test_a_registered_solver_runs_through_quadrangulate(registered):
    assert registered in exactquads.mis.SOLVERS  # the front door reads the registry
    result = exactquads.quadrangulate(POINTS, iterations=6, seed=3, mis=registered)
    assert result.certified and result.certificate().valid
    assert result.stats["mis"] == registered
    assert result.bound <= int(result.n - result.h / 2 - 1)  # floor(q(n, h))
    assert result.status == ("optimal" if len(result.quads) == result.bound else "feasible")
    _check_independently(result)


def test_a_callable_solver_runs_through_quadrangulate():
    seen = {}

    def spy(problem):
        seen["problem"] = problem
        return first_fit(problem)

    result = exactquads.quadrangulate(POINTS, iterations=25, seed=3, mis=spy)
    assert result.certified and result.stats["mis"] == "spy"
    assert "spy" not in mis.SOLVERS
    problem = seen["problem"]
    assert problem.upper_bound == int(result.n - result.h / 2 - 1)
    # The warm start is independent and at least as large as the plain greedy set.
    start, graph = problem.start, problem.graph
    assert not np.isin(np.concatenate([graph.neighbours(v) for v in start]), start).any()
    assert start.size >= mis.greedy(graph).size
    # Layers: the quads of the first 5 and 20 of the 25 liftings, nested.
    labels = [label for label, _ in problem.layers]
    assert labels == [5, 20]
    small, large = (vertices for _, vertices in problem.layers)
    assert np.isin(small, large).all() and small.size < large.size <= graph.n
    _check_independently(result)


def test_a_solver_that_cheats_is_caught():
    def everything(problem):
        assert problem.graph.m > 0
        return np.arange(problem.graph.n)

    with pytest.raises(InputError, match="everything' returned .* are adjacent"):
        exactquads.quadrangulate(POINTS, iterations=6, seed=3, mis=everything)


def test_an_unknown_solver_is_an_input_error():
    with pytest.raises(InputError, match="mis must be one of greedy, local, exact"):
        exactquads.quadrangulate(POINTS, iterations=2, mis="simplex")
    with pytest.raises(InputError, match="callable"):
        mis.register_solver("broken", 42)


def test_a_cold_solver_gets_no_start_and_a_plain_solver_on_any_graph(registered):
    calls = []

    def cold(problem):
        calls.append(problem.start)
        return []

    mis.register_solver("cold", cold, warm_start=False)
    try:
        assert mis.solve(nx.path_graph(4), "cold").size == 0 and calls == [None]
    finally:
        del mis.SOLVERS["cold"]
    result = mis.solve(nx.cycle_graph(7), registered)
    assert result.vertices.tolist() == [0, 2, 4] and result.solver == registered
    assert result.log["start"] == {"greedy": 3}


def test_the_built_in_records_say_what_each_solver_is():
    greedy, local, exact = (mis.solver_record(name) for name in ("greedy", "local", "exact"))
    assert (greedy.warm_start, greedy.time_limit, greedy.tiles, greedy.proves) == (
        False,
        None,
        True,
        False,
    )
    assert (local.time_limit, local.tiles, local.clique_share) == (10.0, False, None)
    assert (exact.time_limit, exact.proves, exact.clique_share) == (60.0, True, 0.25)
    assert list(mis.SOLVERS)[:3] == ["greedy", "local", "exact"] and "exact" in mis.SOLVERS
    with pytest.raises(InputError, match="mis must be one of greedy, local, exact"):
        mis.solver_record("simplex")
    anonymous = mis.solver_record(first_fit)
    assert anonymous.name == "first_fit" and anonymous.function is first_fit
    assert anonymous.warm_start and anonymous.time_limit is None and not anonymous.tiles
    with pytest.raises(Exception, match="frozen|assign"):
        exact.time_limit = 1.0


def test_a_registered_budget_reaches_the_solver_unless_the_caller_gives_one():
    limits = []

    def timed(problem):
        limits.append(problem.time_limit)
        return first_fit(problem)

    mis.register_solver("timed", timed, time_limit=3.5, clique_share=0.5)
    try:
        record = mis.solver_record("timed")
        assert (record.time_limit, record.clique_share, record.proves) == (3.5, 0.5, False)
        mis.solve(nx.cycle_graph(7), "timed")
        mis.solve(nx.cycle_graph(7), "timed", time_limit=1.25)
        mis.solve(nx.cycle_graph(7), timed)  # a bare callable: no default budget
        assert limits == [3.5, 1.25, None]
        with pytest.raises(InputError, match="clique_share"):
            mis.register_solver("timed", timed, clique_share=2)
        with pytest.raises(InputError, match="time_limit"):
            mis.register_solver("timed", timed, time_limit=-1)
    finally:
        del mis.SOLVERS["timed"]
