"""The edge budget of an intersection graph: dense inputs keep their first candidates.

Every point in convex position is recognised before any graph is built
(:mod:`exactquads.convex`), but other dense inputs (double circles) still make
candidate graphs of millions of edges a point.  A graph peaks at about 23 bytes
an edge while built (12.4 GiB for 530 M edges); uniform points make about 2,500
edges a point at 100 liftings, double circles 560,000 (60 points) to 2.6 M
(200 points), which the budget of ``max(EDGE_BUDGET, EDGES_PER_POINT * n)``
edges stops.  Any subset of valid quads still gives a certified answer.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from exactquads.quads.graph import intersection_graph

__all__ = ["EDGE_BUDGET", "within_edge_budget"]

EDGE_BUDGET = 50_000_000
EDGES_PER_POINT = 10_000
_EDGE_SAMPLE = 3000  # candidates whose exact graph estimates the whole graph's edges


def within_edge_budget(
    points: Any, quads: np.ndarray, first_iteration: np.ndarray, seed: int | None
) -> tuple[np.ndarray | None, dict[str, Any]]:
    """The sorted rows of `quads` to keep so that their graph fits the budget.

    Returns ``(None, {})`` when every candidate fits.  When m candidates could
    make more than the budget's edges, the exact graph of a random sample of
    them estimates the edge count (each of the m(m - 1)/2 pairs is an edge with
    the sample's frequency); above the budget, only the first candidates in
    lifting order (`first_iteration`; pairing's are -1) are kept, as many as
    the estimate says fit, and the dict says what was done.
    """
    clock = time.perf_counter()
    m = len(quads)
    budget = max(EDGE_BUDGET, EDGES_PER_POINT * points.n)
    if m * (m - 1) // 2 <= budget:
        return None, {}
    rng = np.random.default_rng(seed)
    sample = np.sort(rng.choice(m, size=min(m, _EDGE_SAMPLE), replace=False))
    k = len(sample)
    edges = intersection_graph(points, quads[sample]).m * (m * (m - 1)) / (k * (k - 1))
    if edges <= budget:
        return None, {}
    keep = int(m * np.sqrt(budget / edges))
    rows = np.sort(np.lexsort((np.arange(m), first_iteration))[:keep])
    seconds = time.perf_counter() - clock
    return rows, {
        "budget": budget, "estimated_edges": int(edges), "kept": keep, "of": m, "seconds": seconds,
    }  # fmt: skip
