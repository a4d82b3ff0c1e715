"""Tests of exactquads.mis against brute force and closed forms (never against itself)."""

from __future__ import annotations

import importlib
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
from exactquads.mis import MISResult, greedy, local_search, milp
from exactquads.mis.bound import lagrangian_bound
from exactquads.mis.graph import Graph, as_graph, check_independent
from exactquads.mis.reduce import _dominated, common_neighbours, kernelize

milp_module = importlib.import_module("exactquads.mis.milp")
BACKENDS = milp_module.BACKENDS

# ---------------------------------------------------------------- oracles (independent)


def brute_force_set(n: int, edges: list[tuple[int, int]]) -> list[int]:
    """A maximum independent set by branch and bound over bitmasks (n <= 20)."""
    neighbour_mask = [0] * n
    for u, v in edges:
        neighbour_mask[u] |= 1 << v
        neighbour_mask[v] |= 1 << u
    best = 0

    def extend(candidates: int, chosen: int) -> None:
        nonlocal best
        if candidates == 0:
            if chosen.bit_count() > best.bit_count():
                best = chosen
            return
        if chosen.bit_count() + candidates.bit_count() <= best.bit_count():
            return
        v = candidates.bit_length() - 1
        bit = 1 << v
        extend(candidates & ~bit & ~neighbour_mask[v], chosen | bit)
        extend(candidates & ~bit, chosen)

    extend((1 << n) - 1, 0)
    return [v for v in range(n) if best >> v & 1]


def brute_force_alpha(n: int, edges: list[tuple[int, int]]) -> int:
    """Independence number: the size of :func:`brute_force_set`."""
    return len(brute_force_set(n, edges))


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


def _family(kind: str, size: int) -> nx.Graph:
    return {
        "clique": nx.complete_graph,
        "path": nx.path_graph,
        "star": lambda k: nx.star_graph(max(k - 1, 0)),
        "cycle": lambda k: nx.cycle_graph(k) if k >= 3 else nx.path_graph(k),
        "empty": nx.empty_graph,
    }[kind](size)


@st.composite
def structured_graphs(draw, max_n: int = 20):
    """Disjoint unions of cliques, paths, stars, cycles, empty graphs and random
    graphs, a few random extra edges, vertices shuffled."""
    parts = []
    total = 0
    while total < max_n and (not parts or draw(st.booleans())):
        kind = draw(st.sampled_from(["clique", "path", "star", "cycle", "empty", "random"]))
        size = draw(st.integers(1, max_n - total))
        if kind == "random":
            k, edges = draw(small_graphs(max_n=size))
            part = nx.empty_graph(k)
            part.add_edges_from(edges)
        else:
            part = _family(kind, size)
        parts.append(part)
        total += part.number_of_nodes()
    graph = nx.disjoint_union_all(parts) if parts else nx.empty_graph(0)
    n = graph.number_of_nodes()
    if n >= 2:
        for _ in range(draw(st.integers(0, 3))):
            u, v = draw(st.integers(0, n - 1)), draw(st.integers(0, n - 1))
            if u != v:
                graph.add_edge(u, v)
    order = draw(st.permutations(range(n)))
    edges = sorted({tuple(sorted((order[u], order[v]))) for u, v in graph.edges})
    return n, edges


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


@pytest.mark.parametrize("batch", [1, 3, 50])
def test_greedy_with_small_heap_batches_matches_sequential_rule(monkeypatch, batch):
    # greedy_vertices keeps only the low-degree vertices in its heap and rebuilds
    # it when no valid key is left; tiny batches force many rebuilds.
    greedy_module = importlib.import_module("exactquads.mis.greedy")  # not the function

    matrix = geometric_graph(300, 8, seed=2)
    edges = [(int(u), int(v)) for u, v in zip(*sp.triu(matrix).nonzero(), strict=True)]
    expected = {seed: greedy(matrix, seed=seed).vertices for seed in (None, 5)}
    monkeypatch.setattr(greedy_module, "_HEAP_BATCH", batch)
    assert set(greedy(matrix).vertices.tolist()) == naive_min_degree_greedy(300, edges)
    for seed, vertices in expected.items():
        assert np.array_equal(greedy(matrix, seed=seed).vertices, vertices)


# ---------------------------------------------------------------- exact


@pytest.mark.parametrize("backend", sorted(BACKENDS))
@settings(max_examples=60)
@given(small_graphs(max_n=20))
def test_exact_matches_brute_force(backend, graph):
    n, edges = graph
    result = milp(csr_of(n, edges), time_limit=30, backend=backend)
    assert result.status == "optimal" and result.stats["backend"] == backend
    assert result.size == brute_force_alpha(n, edges) == result.bound
    assert is_independent(edges, result.vertices)


@pytest.mark.parametrize("backend", sorted(BACKENDS))
def test_each_backend_solves_irreducible_programs(backend):
    """Cycles, the Petersen graph and a random cubic graph survive the reductions,
    so the MILP itself decides; a start set goes in as a first solution."""
    graphs = [nx.cycle_graph(9), nx.petersen_graph(), nx.random_regular_graph(3, 18, seed=5)]
    union = nx.disjoint_union_all(graphs)
    edges = list(union.edges())
    n = union.number_of_nodes()
    alpha = sum(brute_force_alpha(g.number_of_nodes(), list(g.edges())) for g in graphs)
    start = np.array([0, 2, 4])  # independent in the 9-cycle
    result = milp(union, time_limit=30, backend=backend, start=start)
    assert result.stats["programs"] >= 1 and result.stats["kernel_n"] > 0
    assert result.status == "optimal" and result.size == alpha == result.bound
    assert is_independent(edges, result.vertices) and n == union.number_of_nodes()


def test_unknown_or_missing_backend_is_refused(monkeypatch):
    with pytest.raises(InputError, match="backend must be one of"):
        milp(nx.path_graph(3), backend="cplex")
    real = milp_module.importlib.util.find_spec
    monkeypatch.setattr(
        milp_module.importlib.util,
        "find_spec",
        lambda name, *a: None if name == "pyscipopt" else real(name, *a),
    )
    with pytest.raises(InputError, match=r"exactquads\[scip\]"):
        milp(nx.path_graph(3), backend="scip")
    assert milp(nx.path_graph(3)).stats["backend"] == "highs"  # the default needs no extra


@settings(max_examples=40)
@given(small_graphs(max_n=14), st.data())
def test_exact_with_given_cliques(graph, data):
    n, edges = graph
    # Given cliques: every maximal clique containing a drawn vertex (networkx finds them).
    nxg = nx.Graph()
    nxg.add_nodes_from(range(n))
    nxg.add_edges_from(edges)
    cliques = [c for c in nx.find_cliques(nxg) if data.draw(st.booleans())]
    result = milp(csr_of(n, edges), cliques=cliques)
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
        result = milp(cycle, cliques=cliques)
        assert (result.size, result.status, result.stats["greedy_cliques"]) == (3, "optimal", 0)


def test_exact_rejects_a_non_clique():
    with pytest.raises(InputError, match="not a clique"):
        milp(nx.path_graph(3), cliques=[[0, 1, 2]])


def test_exact_components_and_bound_at_zero_time():
    # 30 disjoint 5-cycles (alpha 2 each) + 7 isolated vertices + a triangle.
    graph = nx.disjoint_union_all(
        [nx.cycle_graph(5)] * 30 + [nx.empty_graph(7), nx.complete_graph(3)]
    )
    solved = milp(graph)
    assert (solved.size, solved.status, solved.bound) == (68, "optimal", 68)
    rushed = milp(graph, time_limit=0)
    assert rushed.size <= 68 <= rushed.bound
    assert is_independent(list(graph.edges), rushed.vertices)


def test_exact_medium_geometric_graph_beats_or_equals_heuristics():
    matrix = geometric_graph(400, 10, seed=3)
    edges = [(int(u), int(v)) for u, v in zip(*sp.triu(matrix).nonzero(), strict=True)]
    result = milp(matrix, time_limit=30)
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
    for solver in (greedy, milp):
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
    csr = as_graph((np.array([0, 2, 3, 3]), np.array([2, 1, 2])))
    assert csr.indptr.tolist() == [0, 2, 4, 6]
    assert csr.indices.tolist() == [1, 2, 0, 2, 0, 1]


def test_certification_error_is_raised_for_a_dependent_set():
    csr = as_graph(nx.path_graph(3))
    with pytest.raises(CertificationError):
        check_independent(csr, np.array([0, 1]))
    check_independent(csr, np.array([0, 2]))


def test_independence_check_survives_python_dash_o():
    code = (
        "import numpy as np, networkx as nx\n"
        "from exactquads.mis.graph import check_independent, as_graph\n"
        "from exactquads.errors import CertificationError\n"
        "try:\n"
        "    check_independent(as_graph(nx.path_graph(2)), np.array([0, 1]))\n"
        "except CertificationError:\n"
        "    print('raised')\n"
    )
    out = subprocess.run([sys.executable, "-O", "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "raised", out.stderr


def test_result_to_json_round_trips():
    result = milp(nx.cycle_graph(5))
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
        rushed = milp(matrix, time_limit=0, seed=seed)
        assert rushed.status == "feasible"
        assert greedy(matrix).size <= rushed.size <= rushed.bound


# ---------------------------------------------------------------- reductions


def _edges_of(csr) -> list[tuple[int, int]]:
    return [
        (v, int(u))
        for v in range(csr.n)
        for u in csr.indices[csr.indptr[v] : csr.indptr[v + 1]]
        if v < u
    ]


@settings(max_examples=150, deadline=None)
@given(st.one_of(small_graphs(max_n=20), structured_graphs(max_n=20)))
def test_common_neighbours_match_brute_force(graph):
    n, edges = graph
    csr = as_graph(csr_of(n, edges))
    rows = [set(csr.indices[csr.indptr[v] : csr.indptr[v + 1]].tolist()) for v in range(n)]
    expected = [len(rows[v] & rows[u]) for v in range(n) for u in sorted(rows[v])]
    assert common_neighbours(csr).tolist() == expected


@settings(max_examples=150, deadline=None)
@given(st.one_of(small_graphs(max_n=20), structured_graphs(max_n=20)))
def test_domination_keeps_alpha(graph):
    # One simultaneous round of the domination rule alone, against brute force.
    n, edges = graph
    csr = as_graph(csr_of(n, edges))
    mask, _ = _dominated(csr)
    kept = np.flatnonzero(~mask)
    assert brute_force_alpha(kept.size, _edges_of(csr.subgraph(kept))) == (
        brute_force_alpha(n, edges)
    )


@settings(max_examples=150, deadline=None)
@given(st.one_of(small_graphs(max_n=20), structured_graphs(max_n=20)), st.booleans())
def test_kernel_plus_taken_is_alpha_and_lift_is_maximum(graph, domination):
    n, edges = graph
    csr = as_graph(csr_of(n, edges))
    kernel = kernelize(csr, domination=domination)
    alpha = brute_force_alpha(n, edges)
    kernel_edges = _edges_of(kernel.kernel)
    assert len(kernel.taken) + brute_force_alpha(kernel.kernel.n, kernel_edges) == alpha
    # The reductions' vertices have no neighbour left in the kernel, and the
    # lifted maximum independent set of the kernel is one of the input graph.
    assert is_independent(edges, kernel.taken)
    kept = set(kernel.kept.tolist())
    assert not any(
        (u in kept) != (v in kept) and {u, v} & set(kernel.taken.tolist()) for u, v in edges
    )
    lifted = kernel.lift(brute_force_set(kernel.kernel.n, kernel_edges))
    assert is_independent(edges, lifted) and lifted.size == alpha
    # Nothing is left for degree 0/1, nor (with domination) for domination.
    degree = kernel.kernel.degrees()
    assert not (degree <= 1).any()
    if domination:
        assert not _dominated(kernel.kernel)[0].any()


@pytest.mark.parametrize(
    ("graph", "kernel_n", "taken"),
    [
        (nx.path_graph(7), 0, 4),
        (nx.star_graph(5), 0, 5),
        (nx.complete_graph(6), 0, 1),  # simplicial: twins deleted, one vertex left
        (nx.empty_graph(4), 0, 4),
        (nx.cycle_graph(6), 6, 0),  # nothing applies (no degree 2 folding)
        (nx.disjoint_union(nx.complete_graph(4), nx.path_graph(3)), 0, 3),
    ],
)
def test_kernel_of_known_graphs(graph, kernel_n, taken):
    kernel = kernelize(as_graph(graph))
    assert (kernel.kernel.n, kernel.taken.size) == (kernel_n, taken)
    assert kernel.log[-1]["n"] == kernel_n if kernel.log else kernel_n == graph.number_of_nodes()


def test_kernelize_is_deterministic_and_exact_with_seed_too():
    matrix = geometric_graph(500, 9, seed=4)
    first, again = kernelize(as_graph(matrix)), kernelize(as_graph(matrix))
    assert np.array_equal(first.kept, again.kept) and np.array_equal(first.taken, again.taken)
    runs = [milp(matrix, time_limit=30, seed=5) for _ in range(2)]
    assert np.array_equal(runs[0].vertices, runs[1].vertices)
    assert runs[0].status == "optimal"
    assert runs[0].stats["kernel_n"] < 500


@settings(max_examples=40, deadline=None)
@given(structured_graphs(max_n=20))
def test_exact_on_structured_graphs(graph):
    n, edges = graph
    result = milp(csr_of(n, edges), time_limit=30)
    assert result.status == "optimal" and result.stats["proof"] == "solver"
    assert result.size == brute_force_alpha(n, edges) == result.bound
    assert is_independent(edges, result.vertices)


# ---------------------------------------------------------------- caller's upper bound


@settings(max_examples=40, deadline=None)
@given(structured_graphs(max_n=18), st.integers(0, 3))
def test_upper_bound_at_or_above_alpha(graph, extra):
    n, edges = graph
    alpha = brute_force_alpha(n, edges)
    result = milp(csr_of(n, edges), time_limit=30, upper_bound=alpha + extra)
    assert result.size == alpha and result.status == "optimal"
    assert result.bound == alpha  # min(solver's bound, caller's bound)
    assert result.stats["proof"] in ("solver", "upper_bound")
    assert is_independent(edges, result.vertices)


def test_upper_bound_reached_by_start_stops_at_once():
    graph = nx.disjoint_union_all([nx.cycle_graph(7)] * 20)  # alpha 60
    start = [7 * k + j for k in range(20) for j in (0, 2, 4)]
    result = milp(graph, start=start, upper_bound=60)
    assert (result.size, result.status, result.bound) == (60, "optimal", 60)
    assert result.stats["proof"] == "upper_bound"


@settings(max_examples=40, deadline=None)
@given(structured_graphs(max_n=18).filter(lambda g: brute_force_alpha(*g) >= 1))
def test_too_small_upper_bound_is_trusted_only_as_documented(graph):
    # A bound below alpha: either a set larger than it is found (InputError: the
    # bound is provably wrong), or the search stopped on reaching it and the result
    # says its optimality rests on the caller's bound. Never a "solver" proof.
    n, edges = graph
    alpha = brute_force_alpha(n, edges)
    try:
        result = milp(csr_of(n, edges), time_limit=30, upper_bound=alpha - 1)
    except InputError as error:
        assert "upper_bound" in str(error)
        return
    assert result.size == alpha - 1 == result.bound
    assert result.status == "optimal" and result.stats["proof"] == "upper_bound"
    assert is_independent(edges, result.vertices)


def test_upper_bound_below_start_raises():
    with pytest.raises(InputError, match="upper_bound 1 is below"):
        milp(nx.empty_graph(3), start=[0, 1, 2], upper_bound=1)
    with pytest.raises(InputError, match="upper_bound must be an integer"):
        milp(nx.empty_graph(3), upper_bound=2.5)


def test_exact_out_of_time_bound_is_the_solver_bound_not_the_partition():
    # Thirty disjoint 5-wheels plus a large 5-cycle-of-cliques: out of time at 0 s
    # the bound is the reductions' count plus a clique partition, still valid.
    graph = nx.disjoint_union_all([nx.cycle_graph(5)] * 30)
    rushed = milp(graph, time_limit=0, upper_bound=70)
    assert rushed.size <= 60 <= rushed.bound <= 70


def test_exact_prints_nothing():
    code = (
        "import networkx as nx\n"
        "from exactquads.mis import milp\n"
        "r = milp(nx.cycle_graph(7))\n"
        "print(r.size)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout == "3\n", out.stdout


# ---------------------------------------------------------------- Lagrangian bound


@settings(max_examples=100, deadline=None)
@given(st.one_of(small_graphs(max_n=20), structured_graphs(max_n=20)), st.booleans())
def test_lagrangian_bound_is_valid(graph, maximal):
    n, edges = graph
    nxg = nx.empty_graph(n)
    nxg.add_edges_from(edges)
    cliques = [c for c in nx.find_cliques(nxg) if len(c) >= 2] if maximal else edges
    if cliques:
        indptr = np.concatenate([[0], np.cumsum([len(c) for c in cliques])])
        rows = sp.csr_array(
            (np.ones(indptr[-1]), np.concatenate([list(c) for c in cliques]), indptr),
            shape=(len(cliques), n),
        )
    else:
        rows = sp.csr_array((0, n))
    alpha = brute_force_alpha(n, edges)
    assert lagrangian_bound(rows, lower=0, iterations=50) >= alpha
    assert lagrangian_bound(rows, lower=alpha, iterations=200) >= alpha


def test_lagrangian_bound_is_near_the_lp_on_a_geometric_graph():
    matrix = geometric_graph(1500, 10, seed=2)
    csr = as_graph(matrix)
    cliques, left = milp_module.clique_cover(csr)
    rows = milp_module._program(cliques + list(left), csr.n)
    result = milp(matrix, time_limit=60)
    bound = lagrangian_bound(rows, lower=greedy(matrix).size, iterations=300)
    assert result.status == "optimal"
    assert result.size <= bound <= 1.1 * result.size


@pytest.mark.parametrize(
    "graph", [nx.petersen_graph(), nx.gnp_random_graph(40, 0.2, seed=3), nx.empty_graph(5)]
)
def test_a_canonical_graph_is_solved_as_it_is_with_the_same_answer(graph):
    canonical = as_graph(graph)
    assert canonical.canonical and as_graph(canonical) is canonical
    for seed in (None, 7):
        trusted = greedy(canonical, seed=seed)
        checked = greedy(graph, seed=seed)
        assert trusted.vertices.tolist() == checked.vertices.tolist()
        assert (trusted.status, trusted.bound) == (checked.status, checked.bound)


@settings(max_examples=60)
@given(small_graphs(max_n=12), st.integers(0, 2**32 - 1))
def test_as_graph_keeps_canonical_arrays_and_repairs_others(graph, seed):
    """CSR arrays that are canonical are kept; any other listing of the same edges
    (one direction, repeats, shuffled rows) becomes the same canonical graph."""
    n, edges = graph
    expected = sorted({(min(u, v), max(u, v)) for u, v in edges})
    canonical = as_graph(csr_of(n, edges))
    kept = as_graph(Graph(canonical.indptr, canonical.indices))
    assert kept.canonical and kept.indices.tolist() == canonical.indices.tolist()
    rng = np.random.default_rng(seed)
    pairs = np.array(edges, dtype=np.int64).reshape(-1, 2)
    pairs = np.concatenate([pairs, pairs[rng.random(len(pairs)) < 0.5][:, ::-1]])
    pairs = pairs[rng.permutation(len(pairs))]
    order = np.argsort(pairs[:, 0], kind="stable")
    rows, cols = pairs[order, 0], pairs[order, 1]
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows, minlength=n), out=indptr[1:])
    messy = as_graph(Graph(indptr, cols))
    assert messy.canonical
    assert messy.pairs().tolist() == [list(e) for e in expected]
    assert messy.indptr.tolist() == canonical.indptr.tolist()
    assert messy.indices.tolist() == canonical.indices.tolist()
    for v in range(n):
        assert set(messy.neighbours(v).tolist()) == {b for a, b in expected if a == v} | {
            a for a, b in expected if b == v
        }


def test_a_one_way_graph_is_not_taken_for_canonical():
    """Rows sorted, no loops, and as many smaller as larger neighbours per vertex, yet
    not symmetric: 0 lists 2, 1 lists 3, 2 lists 1, 3 lists 0."""
    graph = as_graph(Graph(np.array([0, 1, 2, 3, 4]), np.array([2, 3, 1, 0])))
    assert graph.pairs().tolist() == [[0, 2], [0, 3], [1, 2], [1, 3]]


@settings(max_examples=40)
@given(st.integers(1, 60), st.integers(0, 400), st.integers(0, 2**32 - 1), st.integers(1, 9))
def test_graph_from_keys_matches_a_plain_build(n, pairs, seed, chunk):
    """The chunked CSR fill (tiny chunks here) equals the plain scipy build."""
    from exactquads.mis import graph as module

    rng = np.random.default_rng(seed)
    i, j = rng.integers(0, n, size=(2, pairs))
    keep = i != j
    keys = np.unique(np.minimum(i, j)[keep] * n + np.maximum(i, j)[keep])
    old = module._CSR_CHUNK
    module._CSR_CHUNK = chunk
    try:
        graph = module.Graph.from_keys(n, [keys.copy()])
    finally:
        module._CSR_CHUNK = old
    low, high = np.divmod(keys, n)
    dense = sp.coo_array((np.ones(len(keys)), (low, high)), shape=(n, n)).toarray()
    expected = sp.csr_array(dense + dense.T)
    expected.sort_indices()
    assert graph.canonical
    assert graph.indptr.tolist() == expected.indptr.tolist()
    assert graph.indices.tolist() == expected.indices.tolist()
    assert graph.indices.dtype == np.int32
    assert Graph.from_pairs(n, np.stack([high, low], axis=1)).indices.tolist() == (
        expected.indices.tolist()
    )


# ------------------------------------------------------------------ portfolio


@settings(max_examples=20, deadline=None)
@given(structured_graphs(max_n=18), st.integers(0, 2**32 - 1), st.sampled_from(["local", "exact"]))
def test_solve_with_layers_and_starts_against_brute_force(graph, seed, method):
    """Every logged subproblem is solved to its brute-force optimum (or reports a bound
    at least it), the result is independent, and "exact" reaches the optimum."""
    from exactquads.mis import solve

    n, edges = graph
    alpha = brute_force_alpha(n, edges)
    rng = np.random.default_rng(seed)
    order = rng.permutation(n)
    layers = {k: np.sort(order[: n * k // 4]) for k in (1, 2, 3)}
    start = sorted(brute_force_set(n, edges))[: max(alpha - 1, 0)]  # independent, not maximum
    result = solve(
        csr_of(n, edges),
        method,
        starts={"given": start, "none": None},
        layers=layers,
        time_limit=1 if method == "local" else 30,  # local search runs to its limit
        seed=seed,
    )
    check_independent(as_graph(csr_of(n, edges)), result.vertices)
    assert result.log["start"]["given"] == len(start) and result.log["start"]["none"] is None
    assert max(len(start), result.log["start"]["greedy"]) <= result.size <= alpha
    if method == "exact":
        assert result.size == alpha and result.status == "optimal"
    for entry in result.log.get("layers", []):
        if entry["layer"] == "all":
            continue
        members = layers[entry["layer"]]
        keep = set(members.tolist())
        position = {v: i for i, v in enumerate(members.tolist())}
        sub_edges = [(position[u], position[v]) for u, v in edges if u in keep and v in keep]
        sub_alpha = brute_force_alpha(len(members), sub_edges)
        assert entry["vertices"] == len(members)
        assert entry["size"] <= sub_alpha <= entry["bound"]
        assert (entry["status"] == "optimal") <= (entry["size"] == sub_alpha)


def test_solve_stops_at_the_upper_bound_and_rejects_a_wrong_one():
    from exactquads.mis import solve

    cycle = nx.cycle_graph(10)  # alpha 5, the greedy set has 5
    result = solve(cycle, "exact", upper_bound=5)
    assert result.status == "optimal" and result.bound == 5 and "stopped" in result.log
    assert "layers" not in result.log  # no search ran
    with pytest.raises(InputError, match="upper_bound 4 is below"):
        solve(cycle, "greedy", upper_bound=4)
    with pytest.raises(InputError, match="not independent"):
        solve(cycle, "local", starts={"bad": [0, 1]}, time_limit=1)
    with pytest.raises(InputError, match="mis must be one of"):
        solve(cycle, "simplex")
    # greedy takes no start and no layers: they are never computed
    called = []
    greedy_only = solve(cycle, "greedy", starts=lambda: called.append(1), layers=called.append)
    assert called == [] and greedy_only.log == {} and greedy_only.size == 5


def test_local_search_stops_at_a_proven_upper_bound():
    # a perfect matching on 2k vertices: independence number k; with the bound given,
    # an unbounded iteration budget ends as soon as a set of size k is found
    import time

    k = 50
    graph = nx.Graph([(2 * i, 2 * i + 1) for i in range(k)])
    clock = time.perf_counter()
    result = local_search(graph, start=[], time_limit=600, upper_bound=k, seed=0)
    assert result.size == k and result.status == "optimal"
    assert time.perf_counter() - clock < 60
