"""The triangle-pairing baseline: a maximum set of disjoint convex Delaunay pairs.

Triangulate S (2D Delaunay, CGAL), keep the adjacent triangle pairs whose union
is a valid strictly convex quad (re-checked exactly by
:func:`exactquads.quads.pairs.pairing_candidates`), and take as many disjoint
pairs as possible:

- ``mis="matching"``: a maximum cardinality matching in the graph whose nodes
  are the triangles and whose edges are the valid pairs (networkx
  ``max_weight_matching`` with unit weights and ``maxcardinality=True``);
- ``mis="exact"``: an exact maximum independent set
  (:func:`exactquads.mis.milp`) in the conflict graph of the pair candidates.
  Two quads of the same triangulation overlap iff they share a triangle, so the
  candidates holding one triangle form a clique (at most 3 of them), and those
  cliques cover every edge of the conflict graph; they are handed to the solver
  as its clique cover.  Its optimum equals the matching's size.

Examples
--------
>>> r = pair_triangles([(0, 0), (2, 0), (2, 2), (0, 2), (1, 3)])
>>> r.quads.shape[0], r.h, r.q
(1, 5, 1.5)
"""

from __future__ import annotations

import time
from typing import Any, Literal

import networkx as nx
import numpy as np

from exactquads import _validate as check
from exactquads import mis as mis_solvers
from exactquads.certificate import certify
from exactquads.errors import InputError
from exactquads.geometry.points import PointSet, as_point_set
from exactquads.geometry.predicates import caller_rows
from exactquads.quads.metrics import hull_summary
from exactquads.quads.pairs import PairingCandidates, pairing_candidates
from exactquads.records import Stats
from exactquads.result import Quadrangulation, certified
from exactquads.seeds import Seed, generator, integer_seed

__all__ = ["METHODS", "conflict_cliques", "maximum_matching", "pair_triangles"]

#: Accepted values of ``mis``: the independent-set solvers of the pair graph.
METHODS = ("matching", "exact")


def conflict_cliques(pairs: np.ndarray, triangles: int) -> list[np.ndarray]:
    """For each triangle holding at least two candidates, the candidates holding it.

    ``pairs`` is the (k, 2) array of triangle rows of each candidate.  These
    cliques cover every edge of the candidates' intersection graph.
    """
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    owner = pairs.ravel()
    candidate = np.repeat(np.arange(len(pairs), dtype=np.int64), 2)
    order = np.argsort(owner, kind="stable")
    owner, candidate = owner[order], candidate[order]
    counts = np.bincount(owner, minlength=triangles)
    groups = np.split(candidate, np.cumsum(counts)[:-1])
    return [g for g in groups if len(g) >= 2]


def maximum_matching(pairs: np.ndarray, triangles: int, seed: int | None) -> np.ndarray:
    """Rows of `pairs` (triangle pairs) chosen by a maximum cardinality matching (networkx).

    `seed` shuffles the edge order, which decides among maximum matchings.
    """
    order = np.arange(len(pairs))
    if seed is not None:
        order = generator(seed).permutation(len(pairs))
    graph = nx.Graph()
    graph.add_nodes_from(range(triangles))
    row_of = {}
    for k in order.tolist():
        a, b = int(pairs[k, 0]), int(pairs[k, 1])
        graph.add_edge(a, b, weight=1)
        row_of[(a, b)] = k
    matched = nx.max_weight_matching(graph, maxcardinality=True, weight="weight")
    chosen = [row_of[(min(a, b), max(a, b))] for a, b in matched]
    return np.array(sorted(chosen), dtype=np.int64)


def _exact(pairs: np.ndarray, triangles: int, seed: int | None, time_limit: float | None):
    cliques = conflict_cliques(pairs, triangles)
    k = len(pairs)
    if cliques:
        rows = np.concatenate(
            [np.repeat(c, len(c)) for c in cliques]
        )  # every ordered pair inside each clique
        cols = np.concatenate([np.tile(c, len(c)) for c in cliques])
        off = rows != cols
        rows, cols = rows[off], cols[off]
    else:
        rows = cols = np.zeros(0, dtype=np.int64)
    import scipy.sparse as sp

    adjacency = sp.csr_array((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(k, k))
    return mis_solvers.milp(adjacency, cliques=cliques or None, seed=seed, time_limit=time_limit)


def _triangulates(ps: PointSet, candidates: PairingCandidates) -> bool:
    """Are CGAL's triangles a triangulation of S? Always when it saw the points
    themselves; else decided exactly (the certificate's mesh mode)."""
    if candidates.stats["image"] == "exact":
        return True
    none = np.zeros((0, 4), dtype=np.int64)
    return bool(certify(ps, none, triangles=ps.original[candidates.triangles]).mesh_valid)


def pair_triangles(
    points: Any,
    *,
    mis: Literal["matching", "exact"] = "matching",
    seed: Seed = None,
    time_limit: float | None = None,
    duplicates: str = "merge",
) -> Quadrangulation:
    """The triangle-pairing baseline of the paper (Table 1, right-hand columns).

    Parameters
    ----------
    points
        Anything :func:`exactquads.geometry.points.as_point_set` accepts.
    mis
        ``"matching"`` (networkx maximum cardinality matching) or ``"exact"``
        (exact maximum independent set of the pair candidates, HiGHS).
    seed
        Tie-breaking: which of several maximum pairings is returned
        (:mod:`exactquads.seeds`; None draws one, reported in ``stats.seed``).
    time_limit
        Seconds for ``mis="exact"`` (None: its default, 60; its status says
        whether it proved the optimum).
    duplicates
        "merge" (default) or "error", as in :func:`exactquads.geometry.points.as_point_set`.

    Returns
    -------
    Quadrangulation
        Certified, with ``method="pairing"``; ``stats.mis`` names the solver,
        ``status`` (also ``stats["mis_status"]``) says whether the size is proven
        maximum among the pairings, and ``bound`` (also ``stats["mis_bound"]``) is
        a proven upper bound: the matching's size, the solver's bound or
        floor(q(n, h)), whichever is least.

    Raises
    ------
    CertificationError
        If the result failed the independent certificate (an internal error).

    Notes
    -----
    networkx's blossom matching is O(t^3) in the worst case; measured: about 1 s
    at n = 700 and minutes at n = 1e4.
    """
    if mis not in METHODS:
        raise InputError(f"mis must be one of {', '.join(METHODS)}; got {mis!r}")
    time_limit = mis_solvers.time_budget("exact", check.seconds(time_limit))
    seed = integer_seed(seed)
    ps = as_point_set(points, duplicates=duplicates).require(4)  # as quadrangulate
    timings: dict[str, float] = {}

    start = time.perf_counter()
    summary = hull_summary(ps)
    timings["hull"] = time.perf_counter() - start

    start = time.perf_counter()
    candidates = pairing_candidates(ps.distinct_view)  # distinct-point indices
    timings["candidates"] = time.perf_counter() - start
    t = len(candidates.triangles)

    start = time.perf_counter()
    if len(candidates.pairs) == 0:
        chosen = np.zeros(0, dtype=np.int64)
        status, bound = "optimal", 0
    elif mis == "matching":
        chosen = maximum_matching(candidates.pairs, t, seed)
        status, bound = "optimal", len(chosen)  # a maximum matching: no pairing is larger
    else:
        result = _exact(candidates.pairs, t, seed, time_limit)
        chosen, status, bound = result.vertices, result.status, result.bound
    timings[mis] = time.perf_counter() - start
    ceiling = summary.ceiling
    scope = "points" if bound >= ceiling else "candidates"
    bound = min(bound, ceiling)
    if len(chosen) == bound:
        status = "optimal"
    if scope == "candidates" and not _triangulates(ps, candidates):
        # CGAL triangulated a stand-in of the points (2**53 or more) and its triangles
        # are no triangulation of S: the pairs are valid quads, the optimum unproven
        status = "feasible"

    result = Quadrangulation(
        points=ps,
        quads=caller_rows(ps, candidates.quads[chosen].reshape(-1, 4)),
        method="pairing",
        h=summary.h,
        collinear=summary.collinear,
        status=status,
        bound=bound,
        bound_scope=scope,
        seed=seed,
        stats=Stats(
            mis=mis,
            mis_status=status,
            mis_bound=bound,
            candidates="pairing",
            triangles=t,
            image=candidates.stats["image"],
            adjacent=candidates.stats.get("adjacent"),
            convex=candidates.stats.get("convex"),
            valid_quads=len(candidates.pairs),
            seed=seed,
            timings=timings,
        ),
    )
    return certified(result)
