"""Completion of a partial quadrangulation to a conforming tri/quad mesh.

:func:`complete_mesh` keeps the given quads and triangulates the rest of the
convex hull with CGAL's constrained Delaunay triangulation (the quad edges are
constraints), using only points of S; when CGAL cannot see the true points
(coordinates of 2**53 or more) with the exact constrained triangulation of
:mod:`exactquads.geometry.triangulation` instead.  Which CDT triangles lie inside a quad is
decided combinatorially, hence exactly: a triangle is inside quad Q iff its 3
vertices are 3 of Q's 4 (Q is convex and empty, so nothing else fits in it).
Leftover adjacent triangles are then paired into further strictly convex quads
by a maximum matching.  When the float copy of the coordinates is not exact
the whole mesh is re-checked by :func:`exactquads.certify` in mesh mode; a
mesh that fails raises :class:`~exactquads.errors.CertificationError` and is
never returned.

Mesh files are written and read by :mod:`exactquads.io.meshfile` (meshio).

Examples
--------
>>> grid = [(x, y) for y in range(3) for x in range(3)]
>>> mesh = complete_mesh(grid, [[0, 1, 4, 3]])
>>> len(mesh.quads), len(mesh.triangles), mesh.added_quads
(4, 0, 3)
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from exactquads.errors import CertificationError, InputError
from exactquads.geometry.points import PointSet, as_point_set
from exactquads.geometry.predicates import convex_quads, orient2d, sorted_rows
from exactquads.geometry.triangulation import constrained_triangulation

__all__ = ["Mesh", "complete_mesh"]


@dataclass(frozen=True, eq=False)
class Mesh:
    """A conforming mesh of the convex hull of S: quads plus triangles.

    Attributes
    ----------
    points
        The normalised input (distinct points and the way back to the input).
    quads
        (m, 4) int64 caller point indices, counter-clockwise, smallest index
        first: the given quads (rows sorted), then the `added_quads` quads
        made by pairing leftover triangles (rows sorted).
    triangles
        (t, 3) int64 caller point indices, counter-clockwise, smallest index
        first, rows sorted.
    added_quads
        How many quads pairing leftover triangles added (the last rows).
    stats
        Counts and timings (seconds).
    """

    points: PointSet
    quads: np.ndarray
    triangles: np.ndarray
    added_quads: int
    stats: dict[str, Any] = field(default_factory=dict)

    def certificate(self):
        """Independent exact check of the whole mesh (``.mesh_valid``)."""
        from exactquads.certificate import certify

        return certify(self.points, self.quads, triangles=self.triangles)

    def to_json(self) -> dict[str, Any]:
        """JSON-able counts (not the cells), as the other results' ``to_json``."""
        return {
            "quads": len(self.quads),
            "added_quads": self.added_quads,
            "triangles": len(self.triangles),
            **self.stats,
        }

    def summary(self) -> str:
        """One human-readable line."""
        return (
            f"mesh: {len(self.quads)} quads ({self.added_quads} added by pairing leftover "
            f"triangles), {len(self.triangles)} triangles"
        )


# ------------------------------------------------------------------- completion


def complete_mesh(
    points: Any,
    quads: Any = None,
    *,
    pair: bool = True,
    check: bool | None = None,
) -> Mesh:
    """Complete a partial convex quadrangulation to a conforming mesh of the hull.

    Parameters
    ----------
    points
        Anything :func:`exactquads.geometry.points.as_point_set` accepts, or a
        :class:`~exactquads.result.Quadrangulation` (then `quads` is omitted).
    quads
        (m, 4) caller point indices of interior-disjoint valid quads (any
        vertex order).
    pair
        Pair adjacent leftover triangles into further valid quads (maximum
        matching on the leftover triangles whose unions are strictly convex).
    check
        Re-check the finished mesh exactly with ``certify`` in mesh mode.  By
        default only when the float copy of the points is not exact (CGAL then
        computed on rounded coordinates).

    Returns
    -------
    Mesh

    Raises
    ------
    InputError
        Malformed quads, or quads that are not strictly convex.
    CertificationError
        The completed mesh is not a valid conforming mesh of the hull: the
        quads overlap or are not empty, or rounding misled CGAL.
    """
    started = time.perf_counter()
    if quads is None and hasattr(points, "quads") and hasattr(points, "points"):
        points, quads = points.points, points.quads
    ps = as_point_set(points)
    given = _distinct_quads(ps, quads)
    if check is None:
        check = not ps.float_exact
    collinear = _all_collinear(ps)
    if collinear:  # the hull has no interior: the empty mesh is the exact answer
        triangles = np.zeros((0, 3), dtype=np.int64)
        check = False
    else:
        edges = given[:, [0, 1, 1, 2, 2, 3, 3, 0]].reshape(-1, 2)
        triangles = _constrained_triangles(ps, edges)
    triangulated = time.perf_counter()
    inside = _triangles_in_quads(triangles, given)
    leftover = triangles[inside < 0]
    added = np.zeros((0, 4), dtype=np.int64)
    if pair and len(leftover) > 1:
        added, leftover = _pair_leftover(ps, leftover)
    paired = time.perf_counter()

    original = ps.original
    quads_out = np.vstack([sorted_rows(original[given]), sorted_rows(original[added])])
    triangles_out = sorted_rows(original[leftover])
    mesh = Mesh(
        points=ps,
        quads=quads_out,
        triangles=triangles_out,
        added_quads=len(added),
        stats={
            "quads_given": len(given),
            "cdt_triangles": len(triangles),
            "checked": bool(check),
            "collinear": collinear,
            "timings": {"triangulate": triangulated - started, "pair": paired - triangulated},
        },
    )
    if check:
        report = mesh.certificate()
        mesh.stats["timings"]["certify"] = time.perf_counter() - paired
        if not report.mesh_valid:
            shown = "; ".join(p.message for p in report.problems[:3])
            raise CertificationError(f"the completed mesh failed its exact check: {shown}")
    return mesh


def _constrained_triangles(ps: PointSet, edges: np.ndarray) -> np.ndarray:
    """CGAL's constrained Delaunay triangulation when it sees the true points, else
    the exact one of :mod:`exactquads.geometry.triangulation` (any magnitude)."""
    if ps.float_exact:
        from exactquads.quads.cgal import constrained_triangles

        return constrained_triangles(ps.floats, edges)
    return constrained_triangulation(ps, edges)


def _all_collinear(ps: PointSet) -> bool:
    """Exactly: do all distinct points lie on one line (fewer than 3 included)?"""
    if ps.n < 3:
        return True
    others = np.arange(2, ps.n)
    return not orient2d(ps, np.zeros_like(others), np.ones_like(others), others).any()


def _distinct_quads(ps: PointSet, quads: Any) -> np.ndarray:
    """Quads as distinct-point rows, counter-clockwise; InputError if not convex."""
    array = np.asarray([] if quads is None else quads)
    if array.size == 0:
        return np.zeros((0, 4), dtype=np.int64)
    if array.ndim != 2 or array.shape[1] != 4 or array.dtype.kind not in "iu":
        raise InputError(f"quads must be an (m, 4) integer array, got shape {array.shape}")
    array = array.astype(np.int64)
    if array.min() < 0 or array.max() >= ps.n_input:
        raise InputError(f"quad index out of range (points 0..{ps.n_input - 1})")
    is_convex, ordered = convex_quads(ps, ps.inverse[array])
    if not is_convex.all():
        bad = int(np.flatnonzero(~is_convex)[0])
        raise InputError(f"quad row {bad} {array[bad].tolist()} is not strictly convex")
    return ordered


def _triangles_in_quads(triangles: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """For each triangle the quad containing it (-1: none), verifying that every
    quad is split into exactly 2 triangles along one of its diagonals."""
    inside = np.full(len(triangles), -1, dtype=np.int64)
    if not len(quads):
        return inside
    # the 4 triples of a quad: leave out corner k (k = 0..3)
    triples = np.stack([np.delete(quads, k, axis=1) for k in range(4)], axis=1).reshape(-1, 3)
    keys = np.vstack([np.sort(triangles, axis=1), np.sort(triples, axis=1)])
    _, label = np.unique(keys, axis=0, return_inverse=True)
    label = label.ravel()
    owner = np.full(len(keys), -1, dtype=np.int64)
    owner[label[len(triangles) :]] = np.arange(len(triples))  # triple number = 4 * quad + k
    hit = owner[label[: len(triangles)]]
    found = hit >= 0
    inside[found] = hit[found] // 4
    left_out = np.zeros((len(quads), 4), dtype=np.int64)
    np.add.at(left_out, (hit[found] // 4, hit[found] % 4), 1)
    # a diagonal split leaves out corners {0, 2} or {1, 3}, one triangle each
    split = (left_out.sum(axis=1) == 2) & (
        ((left_out[:, 0] == 1) & (left_out[:, 2] == 1))
        | ((left_out[:, 1] == 1) & (left_out[:, 3] == 1))
    )
    if not split.all():
        bad = int(np.flatnonzero(~split)[0])
        raise CertificationError(
            f"quad {bad} is not split into 2 triangles by the constrained triangulation "
            f"(the quads overlap or are not empty, or rounding misled CGAL)"
        )
    return inside


def _pair_leftover(ps: PointSet, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Maximum matching of adjacent leftover triangles with strictly convex unions.

    Two triangles of a triangulation of S using every point contain no other
    point, so the union of adjacent ones is a valid quad iff it is strictly
    convex.  Returns (added quads, remaining triangles), distinct indices.
    """
    t = len(triangles)
    # edges of each triangle, the opposite corner, and who shares them
    u = triangles[:, [0, 1, 2]].ravel()
    v = triangles[:, [1, 2, 0]].ravel()
    apex = triangles[:, [2, 0, 1]].ravel()
    owner = np.repeat(np.arange(t), 3)
    low, high = np.minimum(u, v), np.maximum(u, v)
    order = np.lexsort((high, low))
    same = (low[order][1:] == low[order][:-1]) & (high[order][1:] == high[order][:-1])
    first, second = order[:-1][same], order[1:][same]
    if not len(first):
        return np.zeros((0, 4), dtype=np.int64), triangles
    # union apex(first), u, apex(second), v: convex iff strictly convex in this order
    candidate = np.column_stack([apex[first], u[first], apex[second], v[first]])
    is_convex, ordered = convex_quads(ps, candidate)
    a, b, ordered = owner[first][is_convex], owner[second][is_convex], ordered[is_convex]
    chosen = _maximum_matching(t, a, b)
    used = np.zeros(t, dtype=bool)
    used[a[chosen]] = used[b[chosen]] = True
    return ordered[chosen], triangles[~used]


def _maximum_matching(n: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Indices of a maximum matching among the edges (a[k], b[k]) of a graph on n
    nodes: components of one edge directly, larger ones by networkx's blossom."""
    if not len(a):
        return np.zeros(0, dtype=np.int64)
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(n, n))
    _, component = connected_components(graph, directed=False)
    edge_component = component[a]
    sizes = np.bincount(edge_component, minlength=component.max() + 1)
    chosen = list(np.flatnonzero(sizes[edge_component] == 1))
    big = np.flatnonzero(sizes[edge_component] > 1)
    if len(big):
        import networkx as nx

        edge_of = {}
        graph_nx = nx.Graph()
        for k in big.tolist():
            key = (int(a[k]), int(b[k]))
            edge_of[key] = edge_of[key[::-1]] = k
            graph_nx.add_edge(*key)
        for component_nodes in nx.connected_components(graph_nx):
            sub = graph_nx.subgraph(component_nodes)
            matching = nx.max_weight_matching(sub, maxcardinality=True)
            chosen.extend(edge_of[pair] for pair in matching)
    return np.array(sorted(chosen), dtype=np.int64)
