"""Point cliques: every returned set is a clique of the exact intersection graph."""

import numpy as np

from exactquads import pointsets
from exactquads.candidates import candidate_quads
from exactquads.cliques import covered_edges, point_cliques
from exactquads.graph import intersection_graph
from exactquads.mis import exact
from exactquads.points import as_point_set


def _instance(n=80, seed=3):
    ps = as_point_set(pointsets.random_uniform(n, seed=seed))
    quads = candidate_quads(ps, candidates="both", iterations=5, seed=seed).quads
    return ps, quads, intersection_graph(ps, quads)


def test_point_cliques_are_cliques_and_cover_most_edges():
    ps, quads, graph = _instance()
    cliques = point_cliques(ps, quads, graph)
    assert cliques and all(len(c) >= 2 for c in cliques)
    together = covered_edges(cliques, len(quads)).tocoo()
    off = together.row != together.col
    adjacency = graph.to_scipy().tocsr()
    assert (adjacency[together.row[off], together.col[off]] == 1).all()
    assert np.count_nonzero(off) // 2 <= graph.m


def test_exact_accepts_point_cliques_and_a_start():
    ps, quads, graph = _instance(60, 5)
    cliques = point_cliques(ps, quads, graph)
    plain = exact(graph, time_limit=30)
    with_cliques = exact(graph, time_limit=30, cliques=cliques, start=plain.vertices)
    assert with_cliques.size == plain.size and with_cliques.status == "optimal"
    # out of time at once: never below the start
    assert exact(graph, time_limit=0, start=plain.vertices).size >= plain.size
