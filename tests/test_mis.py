"""Tests of exactquads.mis against brute force and closed forms (never against itself)."""

from __future__ import annotations

import itertools
import json
import subprocess
import sys

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads.errors import CertificationError, InputError
from exactquads.mis import MISResult, exact, greedy, local_search
from exactquads.mis._graph import check_independent, to_csr_graph

# ---------------------------------------------------------------- oracles (independent)


def brute_force_alpha(n: int, edges: list[tuple[int, int]]) -> int:
    """Independence number by bitmask enumeration of all 2**n subsets (n <= 20)."""
    neighbour_mask = [0] * n
    for u, v in edges:
        neighbour_mask[u] |= 1 << v
        neighbour_mask[v] |= 1 << u
    best = 0

    def extend(candidates: int, size: int) -> None:
        nonlocal best
        if candidates == 0:
            best = max(best, size)
            return
        if size + bin(candidates).count("1") <= best:
            return
        v = candidates.bit_length() - 1
        bit = 1 << v
        extend(candidates & ~bit & ~neighbour_mask[v], size + 1)  # take v
        extend(candidates & ~bit, size)  # leave v

    extend((1 << n) - 1, 0)
    return best


def naive_min_degree_greedy(n: int, edges: list[tuple[int, int]]) -> set[int]:
    """The sequential rule spelled out: min current degree, smallest index first."""
    adjacent = {v: set() for v in range(n)}
    for u, v in edges:
        adjacent[u].add(v)
        adjacent[v].add(u)
    alive = set(range(n))
    chosen = set()
    while alive:
        v = min(alive, key=lambda x: (len(adjacent[x] & alive), x))
        chosen.add(v)
        alive -= adjacent[v] | {v}
    return chosen


def is_independent(edges: list[tuple[int, int]], vertices: np.ndarray) -> bool:
    chosen = set(vertices.tolist())
    return len(chosen) == len(vertices) and not any(u in chosen and v in chosen for u, v in edges)


@st.composite
def small_graphs(draw, max_n: int = 20):
    n = draw(st.integers(0, max_n))
    pairs = list(itertools.combinations(range(n), 2))
    if not pairs:
        return n, []
    density = draw(st.floats(0.0, 1.0))
    mask = draw(st.lists(st.floats(0, 1), min_size=len(pairs), max_size=len(pairs)))
    return n, [p for p, r in zip(pairs, mask, strict=True) if r < density]


def csr_of(n: int, edges: list[tuple[int, int]]) -> tuple[np.ndarray, np.ndarray]:
    """CSR arrays built by hand (one direction only: the solvers symmetrise)."""
    rows = [[] for _ in range(n)]
    for u, v in edges:
        rows[u].append(v)
    indptr = np.cumsum([0] + [len(r) for r in rows])
    indices = np.array([v for r in rows for v in r], dtype=np.int64)
    return indptr, indices


def geometric_graph(n: int, degree: float, seed: int) -> sp.csr_array:
    rng = np.random.default_rng(seed)
    points = rng.random((n, 2))
    graph = nx.random_geometric_graph(n, np.sqrt(degree / (np.pi * n)), pos=dict(enumerate(points)))
    return nx.to_scipy_sparse_array(graph, nodelist=range(n), format="csr")


# ---------------------------------------------------------------- greedy


@pytest.mark.parametrize(
    ("graph", "size"),
    [
        (nx.path_graph(1), 1),
        (nx.path_graph(2), 1),
        (nx.path_graph(7), 4),
        (nx.path_graph(10), 5),
        (nx.cycle_graph(3), 1),
        (nx.cycle_graph(9), 4),
        (nx.cycle_graph(10), 5),
        (nx.star_graph(6), 6),
        (nx.complete_graph(8), 1),
        (nx.empty_graph(5), 5),
        (nx.empty_graph(0), 0),
        (nx.complete_bipartite_graph(3, 5), 5),
    ],
)
def test_greedy_known_sizes(graph, size):
    result = greedy(graph)
    assert result.size == size
    assert result.solver == "greedy"
    assert is_independent(list(graph.edges), result.vertices)


@given(small_graphs(max_n=16))
def test_greedy_is_the_sequential_min_degree_rule(graph):
    n, edges = graph
    result = greedy(csr_of(n, edges))
    assert set(result.vertices.tolist()) == naive_min_degree_greedy(n, edges)


@given(small_graphs(max_n=16), st.integers(0, 2**32 - 1))
def test_greedy_seeded_is_independent_maximal_and_deterministic(graph, seed):
    n, edges = graph
    first = greedy(csr_of(n, edges), seed=seed)
    again = greedy(csr_of(n, edges), seed=seed)
    assert np.array_equal(first.vertices, again.vertices)
    assert is_independent(edges, first.vertices)
    chosen = set(first.vertices.tolist())
    blocked = chosen | {v for u, v in edges if u in chosen} | {u for u, v in edges if v in chosen}
    assert blocked == set(range(n))  # maximal


def test_greedy_medium_graph_matches_sequential_rule():
    matrix = geometric_graph(300, 8, seed=1)
    edges = [(int(u), int(v)) for u, v in zip(*sp.triu(matrix).nonzero(), strict=True)]
    assert set(greedy(matrix).vertices.tolist()) == naive_min_degree_greedy(300, edges)


# ---------------------------------------------------------------- exact


@settings(max_examples=80)
@given(small_graphs(max_n=20))
def test_exact_matches_brute_force(graph):
    n, edges = graph
    result = exact(csr_of(n, edges), time_limit=30)
    assert result.status == "optimal"
    assert result.size == brute_force_alpha(n, edges) == result.bound
    assert is_independent(edges, result.vertices)


@settings(max_examples=40)
@given(small_graphs(max_n=14), st.data())
def test_exact_with_given_cliques(graph, data):
    n, edges = graph
    # Given cliques: every maximal clique containing a drawn vertex (networkx finds them).
    nxg = nx.Graph()
    nxg.add_nodes_from(range(n))
    nxg.add_edges_from(edges)
    cliques = [c for c in nx.find_cliques(nxg) if data.draw(st.booleans())]
    result = exact(csr_of(n, edges), cliques=cliques)
    assert result.size == brute_force_alpha(n, edges)
    assert result.status == "optimal"
    assert is_independent(edges, result.vertices)


def test_exact_clique_forms_are_equivalent():
    cycle = nx.cycle_graph(6)
    as_list = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0]]
    indptr = np.arange(0, 13, 2)
    members = np.array(as_list).reshape(-1)
    incidence = sp.csr_array((np.ones(12), members, indptr), shape=(6, 6))
    for cliques in (as_list, (indptr, members), incidence):
        result = exact(cycle, cliques=cliques)
        assert (result.size, result.status, result.stats["greedy_cliques"]) == (3, "optimal", 0)


def test_exact_rejects_a_non_clique():
    with pytest.raises(InputError, match="not a clique"):
        exact(nx.path_graph(3), cliques=[[0, 1, 2]])


def test_exact_components_and_bound_at_zero_time():
    # 30 disjoint 5-cycles (alpha 2 each) + 7 isolated vertices + a triangle.
    graph = nx.disjoint_union_all(
        [nx.cycle_graph(5)] * 30 + [nx.empty_graph(7), nx.complete_graph(3)]
    )
    solved = exact(graph)
    assert (solved.size, solved.status, solved.bound) == (68, "optimal", 68)
    rushed = exact(graph, time_limit=0)
    assert rushed.size <= 68 <= rushed.bound
    assert is_independent(list(graph.edges), rushed.vertices)


def test_exact_medium_geometric_graph_beats_or_equals_heuristics():
    matrix = geometric_graph(400, 10, seed=3)
    edges = [(int(u), int(v)) for u, v in zip(*sp.triu(matrix).nonzero(), strict=True)]
    result = exact(matrix, time_limit=30)
    assert result.status == "optimal"
    assert is_independent(edges, result.vertices)
    # networkx's exact maximum clique of the complement is too slow here; check bounds.
    assert result.size >= greedy(matrix).size
    assert result.size >= local_search(matrix, max_iterations=300, time_limit=None).size


# ---------------------------------------------------------------- local search


@settings(max_examples=60)
@given(small_graphs(max_n=20), st.integers(0, 1000), st.data())
def test_local_search_never_below_start_and_independent(graph, seed, data):
    n, edges = graph
    csr = csr_of(n, edges)
    # A random independent start: greedy on a random vertex order, then drop some.
    order = data.draw(st.permutations(range(n)))
    start: list[int] = []
    for v in order:
        if all((min(u, v), max(u, v)) not in set(edges) for u in start):
            start.append(v)
    start = start[: data.draw(st.integers(0, len(start)))]
    result = local_search(csr, start=start, max_iterations=30, time_limit=None, seed=seed)
    assert result.size >= len(start)
    assert result.size <= brute_force_alpha(n, edges)
    assert is_independent(edges, result.vertices)
    assert result.progress[0] == (0.0, len(start))


def test_local_search_is_deterministic_and_improves_greedy():
    matrix = geometric_graph(1500, 12, seed=5)
    runs = [local_search(matrix, max_iterations=3000, time_limit=None, seed=7) for _ in range(2)]
    assert np.array_equal(runs[0].vertices, runs[1].vertices)
    assert runs[0].progress[-1][1] == runs[0].size
    assert runs[0].size >= greedy(matrix).size
    assert runs[0].stats["iterations"] == 3000


def test_local_search_time_limit_and_bad_start():
    path = nx.path_graph(6)
    quick = local_search(path, time_limit=0.05)
    assert quick.size == 3
    with pytest.raises(InputError, match="not independent"):
        local_search(path, start=[0, 1])
    with pytest.raises(InputError, match="not a vertex"):
        local_search(path, start=[9])
    with pytest.raises(InputError, match="finite"):
        local_search(path, time_limit=None)


# ---------------------------------------------------------------- inputs and results


def test_all_three_input_forms_agree():
    graph = nx.gnm_random_graph(60, 150, seed=2)
    edges = list(graph.edges)
    indptr, indices = csr_of(60, edges)
    forms = [
        graph,
        (indptr, indices),
        nx.to_scipy_sparse_array(graph),
        sp.coo_matrix(
            (np.ones(len(edges)), ([u for u, _ in edges], [v for _, v in edges])), shape=(60, 60)
        ),
    ]
    for solver in (greedy, exact):
        sizes = {solver(form).size for form in forms}
        vertex_sets = {tuple(solver(form).vertices.tolist()) for form in forms}
        assert len(sizes) == 1 and len(vertex_sets) == 1


@pytest.mark.parametrize(
    ("graph", "message"),
    [
        ((np.array([0, 1]), np.array([0])), "self loop"),
        ((np.array([0, 2]), np.array([1])), "indptr\\[-1\\]"),
        ((np.array([0, 1, 1]), np.array([5])), "not a vertex"),
        ((np.array([1, 1]), np.array([], dtype=int)), "indptr\\[0\\]"),
        ((np.array([0, 2, 1, 2]), np.array([1, 0])), "non-decreasing"),
        ((np.array([0.0, 1.0]), np.array([0])), "integers"),
        (sp.csr_array(np.ones((2, 3))), "square"),
        (nx.relabel_nodes(nx.path_graph(3), {0: "a"}), "integers 0..n-1"),
        (nx.relabel_nodes(nx.path_graph(3), {0: 7}), "integers 0..2"),
        ("not a graph", "graph must be"),
    ],
)
def test_malformed_graphs_raise_input_error(graph, message):
    with pytest.raises(InputError, match=message):
        greedy(graph)


def test_normalised_graph_is_symmetric_and_sorted():
    csr = to_csr_graph((np.array([0, 2, 3, 3]), np.array([2, 1, 2])))
    assert csr.indptr.tolist() == [0, 2, 4, 6]
    assert csr.indices.tolist() == [1, 2, 0, 2, 0, 1]


def test_certification_error_is_raised_for_a_dependent_set():
    csr = to_csr_graph(nx.path_graph(3))
    with pytest.raises(CertificationError):
        check_independent(csr, np.array([0, 1]))
    check_independent(csr, np.array([0, 2]))


def test_independence_check_survives_python_dash_o():
    code = (
        "import numpy as np, networkx as nx\n"
        "from exactquads.mis._graph import check_independent, to_csr_graph\n"
        "from exactquads.errors import CertificationError\n"
        "try:\n"
        "    check_independent(to_csr_graph(nx.path_graph(2)), np.array([0, 1]))\n"
        "except CertificationError:\n"
        "    print('raised')\n"
    )
    out = subprocess.run([sys.executable, "-O", "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "raised", out.stderr


def test_result_to_json_round_trips():
    result = exact(nx.cycle_graph(5))
    assert isinstance(result, MISResult)
    data = json.loads(json.dumps(result.to_json()))
    assert data["size"] == 2 and data["status"] == "optimal" and data["bound"] == 2
    assert data["vertices"] == sorted(data["vertices"])
    assert result.vertices.dtype == np.int64
    with pytest.raises(AttributeError):
        result.size = 3  # frozen


def test_exact_out_of_time_is_never_below_greedy():
    matrix = geometric_graph(600, 12, seed=9)
    for seed in (None, 3):
        rushed = exact(matrix, time_limit=0, seed=seed)
        assert rushed.status == "feasible"
        assert greedy(matrix).size <= rushed.size <= rushed.bound
