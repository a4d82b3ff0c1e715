"""greedy_vertices(excluded=): the greedy set of the induced subgraph, in place."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads.mis.graph import Graph
from exactquads.mis.greedy import greedy_vertices


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(1, 40),
    density=st.floats(0.0, 0.6),
    share=st.floats(0.0, 1.0),
    seed=st.integers(0, 2**32 - 1),
)
def test_excluding_equals_the_induced_subgraph(n, density, share, seed):
    rng = np.random.default_rng(seed)
    upper = np.triu(rng.random((n, n)) < density, 1)
    graph = Graph.from_pairs(n, np.argwhere(upper))
    excluded = rng.random(n) < share
    kept = np.flatnonzero(~excluded)
    expected = np.sort(kept[greedy_vertices(graph.subgraph(kept))]) if kept.size else kept
    got = np.sort(greedy_vertices(graph, excluded=excluded))
    assert got.tolist() == expected.tolist()
    assert not excluded[got].any()
    # independent, and maximal among the kept vertices (brute force on the matrix)
    adjacent = upper | upper.T
    assert not adjacent[np.ix_(got, got)].any()
    free = ~excluded
    free[got] = False
    assert all(adjacent[v, got].any() for v in np.flatnonzero(free))
