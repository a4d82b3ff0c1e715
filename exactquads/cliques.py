"""Point cliques of quad intersection graphs, for the exact independent-set solver.

For a sample point ``x`` of the plane, the quads whose *interior* contains ``x``
pairwise have intersecting interiors, so they form a clique of the intersection
graph, and ``sum_{q contains x} x_q <= 1`` is a valid (and strong) row of the
independent-set program. The more sample points, the closer the LP relaxation comes
to the fractional *packing* bound, and the fewer edges need a row of their own.

Samples (all rational, decided exactly with integer arithmetic on scaled
coordinates):

- the centroid of each *corner triangle* ``(v[i-1], v[i], v[i+1])`` of every quad
  (strictly inside the quad, scale 3);
- the midpoint of each quad diagonal (strictly inside the quad, scale 2).

Each sample has an *owner* quad that contains it, so every quad containing it is the
owner or one of its neighbours: only those are tested (vectorised, bounded chunks).

Examples
--------
>>> from exactquads.graph import intersection_graph
>>> pts = [(0, 0), (4, 0), (4, 4), (0, 4), (2, 1)]
>>> quads = [[0, 1, 2, 3]]  # not empty, but cliques do not care about validity
>>> g = intersection_graph(pts, quads)
>>> [c.tolist() for c in point_cliques(pts, quads, g, min_size=1)]
[[0]]
"""

from __future__ import annotations

from typing import Any

import numpy as np

from exactquads.points import as_point_set

__all__ = ["point_cliques", "sample_points", "covered_edges"]

_CHUNK = 1 << 20  # (sample, quad) tests per chunk
_INT64_TOP = 1 << 27  # coordinates below this: scaled determinants fit in int64


def sample_points(quads: np.ndarray, n: int, *, corners: bool = True, diagonals: bool = True):
    """Distinct sample points with an owner quad each.

    Returns ``(combo, scale, owner)``: ``combo`` is an ``(s, 3)`` array of point
    indices whose coordinate sum divided by ``scale`` (2 or 3) is the sample (a
    midpoint has ``-1`` in its third column, contributing nothing), and
    ``owner`` a quad containing the sample in its interior.
    """
    quads = np.asarray(quads, dtype=np.int64).reshape(-1, 4)
    m = len(quads)
    combos, scales, owners = [], [], []
    if corners and m:
        for i in range(4):
            tri = np.sort(quads[:, [(i - 1) % 4, i, (i + 1) % 4]], axis=1)
            combos.append(tri)
            scales.append(np.full(m, 3, dtype=np.int64))
            owners.append(np.arange(m, dtype=np.int64))
    if diagonals and m:
        for i in range(2):
            ends = np.sort(quads[:, [i, i + 2]], axis=1)
            combos.append(np.column_stack([ends, np.full(m, -1, dtype=np.int64)]))
            scales.append(np.full(m, 2, dtype=np.int64))
            owners.append(np.arange(m, dtype=np.int64))
    if not combos:
        empty = np.zeros((0, 3), dtype=np.int64)
        return empty, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    combo = np.concatenate(combos)
    scale = np.concatenate(scales)
    owner = np.concatenate(owners)
    shifted = combo + 1  # -1 -> 0
    key = (shifted[:, 0] * (n + 1) + shifted[:, 1]) * (n + 1) + shifted[:, 2]
    _, first = np.unique(key, return_index=True)
    return combo[first], scale[first], owner[first]


def _coordinates(ps) -> np.ndarray:
    ints = ps.ints
    if ints.dtype != object and len(ints) and int(np.abs(ints).max()) < _INT64_TOP:
        return ints.astype(np.int64)
    return ints.astype(object)


def point_cliques(
    points: Any,
    quads: Any,
    graph: Any,
    *,
    corners: bool = True,
    diagonals: bool = True,
    min_size: int = 2,
) -> list[np.ndarray]:
    """Cliques of quads sharing an interior sample point (see the module docstring).

    Parameters
    ----------
    points, quads
        The point set and the ``(m, 4)`` counter-clockwise quads of the graph.
    graph
        Their intersection graph (CSR ``indptr``, ``indices`` attributes or a pair).
    min_size
        Cliques with fewer members are dropped.

    Returns
    -------
    list of numpy.ndarray
        Distinct sorted cliques (no clique listed twice).
    """
    ps = as_point_set(points)
    quads = np.asarray(quads, dtype=np.int64).reshape(-1, 4)
    indptr, indices = (
        (graph.indptr, graph.indices) if hasattr(graph, "indptr") else (graph[0], graph[1])
    )
    indptr = np.asarray(indptr, dtype=np.int64)
    indices = np.asarray(indices, dtype=np.int64)
    m = len(quads)
    if m == 0:
        return []
    combo, scale, owner = sample_points(quads, ps.n, corners=corners, diagonals=diagonals)
    P = _coordinates(ps)
    # Sample numerators: sum of the combo points (index -1 contributes nothing).
    padded = np.concatenate([P, np.zeros((1, 2), dtype=P.dtype)])
    num = padded[combo[:, 0]] + padded[combo[:, 1]] + padded[combo[:, 2]]
    sample_scale = scale.astype(P.dtype)
    degree = indptr[owner + 1] - indptr[owner]
    sizes = degree + 1
    bounds = np.zeros(len(owner) + 1, dtype=np.int64)
    np.cumsum(sizes, out=bounds[1:])
    sample_ids, members = [], []
    start = 0
    while start < len(owner):
        stop = int(np.searchsorted(bounds, bounds[start] + _CHUNK, side="right")) - 1
        stop = max(stop, start + 1)
        ids = np.arange(start, stop)
        own = owner[ids]
        lengths = sizes[ids]
        sid = np.repeat(ids, lengths)
        total = int(lengths.sum())
        # candidates per sample: the owner, then its neighbours
        offsets = np.arange(total) - np.repeat(np.cumsum(lengths) - lengths, lengths)
        cand = np.repeat(own, lengths)
        later = offsets > 0
        cand[later] = indices[(np.repeat(indptr[own] - 1, lengths) + offsets)[later]]
        X, Y, D = num[sid, 0], num[sid, 1], sample_scale[sid]
        inside = np.ones(total, dtype=bool)
        for e in range(4):
            a = P[quads[cand, e]]
            b = P[quads[cand, (e + 1) % 4]]
            det = (b[:, 0] - a[:, 0]) * (Y - D * a[:, 1]) - (b[:, 1] - a[:, 1]) * (X - D * a[:, 0])
            inside &= det > 0
        sample_ids.append(sid[inside])
        members.append(cand[inside])
        start = stop
    sid = np.concatenate(sample_ids)
    mem = np.concatenate(members)
    order = np.lexsort((mem, sid))
    sid, mem = sid[order], mem[order]
    cuts = np.flatnonzero(sid[1:] != sid[:-1]) + 1
    groups = [g for g in np.split(mem, cuts) if len(g) >= min_size]
    unique = {g.tobytes(): g for g in groups}
    return [unique[k] for k in sorted(unique)]


def covered_edges(cliques: list[np.ndarray], n: int):
    """Sparse 0/1 matrix of the vertex pairs inside some clique (diagonal included)."""
    import scipy.sparse as sp

    if not cliques:
        return sp.csr_array((n, n), dtype=np.int8)
    lengths = np.array([len(c) for c in cliques])
    rows = np.repeat(np.arange(len(cliques)), lengths)
    incidence = sp.csr_array(
        (np.ones(len(rows), dtype=np.int32), (rows, np.concatenate(cliques))),
        shape=(len(cliques), n),
    )
    together = (incidence.T @ incidence).tocsr()
    together.data[:] = 1
    return together
