"""The large-neighbourhood search and its exact LP bound, against brute force.

Every "optimal" claim is re-checked against the brute-force independence number
(test_mis's branch and bound over bitmasks), every bound against it too.
"""

from __future__ import annotations

import math
import time

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog
from test_mis import brute_force_alpha, csr_of, is_independent, small_graphs, structured_graphs

from exactquads import quadrangulate
from exactquads.errors import InputError
from exactquads.mis import solve
from exactquads.mis.bound import dual_bound, reduced_cost_fixing
from exactquads.mis.graph import as_graph
from exactquads.mis.lns import _race, _Search, lns
from exactquads.pairing import pair_triangles
from exactquads.paper import pointsets


def _edge_rows(n: int, edges: list[tuple[int, int]]) -> sp.csr_array:
    """One row x_u + x_v <= 1 per edge, and x_v <= 1 per vertex."""
    rows = [(u, v) for u, v in edges] + [(v,) for v in range(n)]
    indptr = np.cumsum([0] + [len(r) for r in rows])
    members = np.array([v for r in rows for v in r], dtype=np.int64)
    return sp.csr_array((np.ones(members.size), members, indptr), shape=(len(rows), n))


@pytest.mark.parametrize("workers", [1, 2])  # one search path, or two racing
@settings(max_examples=40, deadline=None)
@given(graph=st.one_of(small_graphs(max_n=16), structured_graphs(max_n=16)))
def test_lns_equals_brute_force(graph, workers):
    if isinstance(graph, nx.Graph):
        n, edges = graph.number_of_nodes(), list(graph.edges())
    else:
        n, edges = graph
    alpha = brute_force_alpha(n, edges)
    result = lns(csr_of(n, edges), time_limit=30, seed=0, workers=workers)
    assert is_independent(edges, result.vertices)
    assert result.bound >= alpha  # the exact dual bound is a bound
    assert result.size == alpha  # small graphs: one region is the whole graph
    if result.status == "optimal":  # re-checked
        assert result.bound == alpha
        assert result.stats["proof"] in ("exact-dual-bound", "milp", "upper_bound")


@settings(max_examples=40, deadline=None)
@given(small_graphs(max_n=12), st.data())
def test_dual_bound_of_any_multipliers_is_a_bound(graph, data):
    n, edges = graph
    matrix = _edge_rows(n, edges)
    values = st.one_of(st.floats(-2, 3), st.just(math.nan), st.just(math.inf), st.just(1e300))
    y = np.array(data.draw(st.lists(values, min_size=matrix.shape[0], max_size=matrix.shape[0])))
    assert dual_bound(matrix, y) >= brute_force_alpha(n, edges)


@settings(max_examples=25, deadline=None)
@given(small_graphs(max_n=12))
def test_dual_bound_of_lp_duals_is_the_lp_floor(graph):
    n, edges = graph
    if n == 0:
        return
    matrix = _edge_rows(n, edges)
    lp = linprog(-np.ones(n), A_ub=matrix, b_ub=np.ones(matrix.shape[0]), bounds=(0, None))
    duals = -lp.ineqlin.marginals
    assert dual_bound(matrix, duals) == math.floor(-lp.fun + 1e-7)


def _independent_sets(n: int, edges: list[tuple[int, int]]):
    """Every independent set, as a 0/1 vector (brute force over all subsets)."""
    for mask in range(1 << n):
        if all(not (mask >> u & 1 and mask >> v & 1) for u, v in edges):
            yield np.array([mask >> v & 1 for v in range(n)])


@settings(max_examples=40, deadline=None)
@given(small_graphs(max_n=10), st.data())
def test_reduced_cost_fixing_holds_for_every_large_enough_set(graph, data):
    n, edges = graph
    matrix = _edge_rows(n, edges)
    rows = matrix.shape[0]
    y = np.array(data.draw(st.lists(st.floats(-1, 2), min_size=rows, max_size=rows)))
    alpha = brute_force_alpha(n, edges)
    target = data.draw(st.integers(0, alpha + 1))
    zero, one, tight, slack = reduced_cost_fixing(matrix, y, target)
    assert (slack >= 0) or target > dual_bound(matrix, y)  # no set when negative
    for x in _independent_sets(n, edges):
        if x.sum() >= target:  # every such set obeys the fixing
            assert not x[zero].any() and x[one].all()
            assert (matrix[tight] @ x == 1).all()


def test_complementary_milp_finds_or_refutes_the_lp_floor():
    even = lns(nx.cycle_graph(100), time_limit=20, seed=0)  # LP 50, integral
    assert even.size == 50 and even.status == "optimal"
    assert even.stats["complementary"]["outcome"] == "found"
    assert even.stats["proof"] == "exact-dual-bound"
    pentagons = nx.disjoint_union(nx.cycle_graph(5), nx.cycle_graph(5))  # LP 5, alpha 4
    odd = lns(pentagons, time_limit=20, seed=0)
    assert odd.stats["lp"]["bound"] == 5 and odd.stats["complementary"]["outcome"] == "infeasible"
    assert (odd.size, odd.bound, odd.status, odd.stats["proof"]) == (4, 4, "optimal", "milp")


def test_lns_start_and_refine_never_lose():
    graph = nx.random_geometric_graph(300, 0.12, seed=3)
    edges = list(graph.edges())
    csr = csr_of(300, edges)
    start = np.array(sorted(nx.maximal_independent_set(graph, seed=1)))
    calls = []

    def refine(incumbent, bound, deadline):
        calls.append((incumbent.size, bound))
        return incumbent[:-1]  # smaller: ignored

    result = lns(csr, start=start, time_limit=20, seed=0, refine=refine)
    assert is_independent(edges, result.vertices)
    assert result.size >= start.size
    if calls:  # called once, with the start and the bound
        assert calls == [(start.size, calls[0][1])] and calls[0][1] >= result.size


def test_exact_solver_is_wall_clock_limited_and_proves_on_cycles():
    result = solve(nx.cycle_graph(101), "exact", time_limit=10)
    assert result.size == 50 and result.status == "optimal" and result.bound == 50
    assert result.log["lns"]["proof"] == "exact-dual-bound"


@pytest.mark.parametrize("candidates", ["tetra", "both"])
def test_exact_pipeline_never_returns_less_than_the_heuristics(candidates):
    points = pointsets.random_uniform(50, seed=4)
    exact = quadrangulate(points, seed=2, mis="exact", candidates=candidates, time_limit=8)
    rivals = {
        "default": len(quadrangulate(points, seed=2).quads),  # greedy over tetrahedra
        "greedy": len(quadrangulate(points, seed=2, candidates=candidates).quads),
    }  # (local search is time-bound: exact runs its own from the best of these)
    if candidates == "both":  # the pairing's quads are candidates only here
        rivals["pairing"] = len(pair_triangles(points, seed=2).quads)
    assert len(exact.quads) >= max(rivals.values()), rivals
    if exact.status == "optimal":
        assert exact.stats["proven_by"] in ("counting-bound", "exact-dual-bound", "milp")
        assert exact.bound == len(exact.quads)


def test_race_ends_when_one_path_reaches_the_goal_and_returns_the_largest():
    graph = nx.random_geometric_graph(1500, 0.045, seed=5)
    edges = list(graph.edges())
    start = np.array(sorted(nx.maximal_independent_set(graph, seed=2)))
    matrix = _edge_rows(1500, edges)

    def paths():
        return [
            _Search(as_graph(csr_of(1500, edges)), matrix, start, seed, np.zeros(matrix.shape[0]),
                    np.ones(1500, dtype=bool))
            for seed in (1, 2)
        ]  # fmt: skip

    grown = []
    searches = paths()
    winner = _race(searches, start.size + 1, time.perf_counter() + 60, grown.append)
    assert winner.size == start.size + 1 == max(grown)  # stopped at the goal
    assert winner is max(searches, key=lambda s: s.size)
    assert all(is_independent(edges, s.chosen()) for s in searches)
    searches = paths()  # an unreachable goal: both run until the deadline
    winner = _race(searches, 1500, time.perf_counter() + 3, grown.append)
    assert winner.size == max(s.size for s in searches) > start.size
    assert all(is_independent(edges, s.chosen()) for s in searches)


@pytest.mark.parametrize("workers", [0, -1, 1.5, True])
def test_lns_refuses_a_bad_worker_count(workers):
    with pytest.raises(InputError, match="workers"):
        lns(nx.cycle_graph(5), workers=workers)
