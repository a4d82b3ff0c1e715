"""CGAL's 2D constrained Delaunay triangulation, returned as a numpy index array.

The mesh completion's only door to CGAL: everything else gets plain ``(t, 3)``
integer rows and never imports CGAL.

CGAL computes on float64 coordinates with exact predicates, so the result is
exact when the floats are (``PointSet.float_exact``); otherwise it is only a
proposal that the caller re-checks exactly.

How indices come back: the bindings carry no vertex info.  The points are
inserted one at a time, keeping their vertex handles; without removals CGAL
lists ``finite_vertices()`` in insertion order, so ``write_to_file`` numbers
vertex ``k + 1`` for the ``k``-th inserted point.  That numbering is verified
(every printed coordinate equals the inserted float64 exactly) before it is
used, with a handle-by-handle walk as fallback, so a wrong index never comes out.

Examples
--------
>>> import numpy as np
>>> xy = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.5]])
>>> tris = constrained_triangles(xy, np.array([[0, 2]]))
>>> len(tris), bool(((tris == 0).any(axis=1) & (tris == 2).any(axis=1)).sum() == 2)
(4, True)
"""

from __future__ import annotations

import os
import tempfile

import numpy as np

from exactquads.errors import CertificationError, InputError

__all__ = ["constrained_triangles"]

_PREC = 17  # significant digits: round-trips every float64


def constrained_triangles(xy_float: np.ndarray, constraints: np.ndarray) -> np.ndarray:
    """Finite triangles of CGAL's constrained Delaunay triangulation.

    Parameters
    ----------
    xy_float
        (n, 2) float64 coordinates.
    constraints
        (k, 2) rows of point indices: segments that must be edges.

    Returns
    -------
    numpy.ndarray
        (t, 3) int64 rows of point indices, counter-clockwise (CGAL's order).
        Rows equal as doubles are one vertex, reported as the smallest row.
        Collinear input or fewer than 3 distinct points give shape (0, 3).

    Raises
    ------
    InputError
        Malformed arrays or indices out of range.
    CertificationError
        Two constraints cross (as CGAL sees the doubles), so CGAL had to add a
        vertex that is not an input point.  A constraint through an input
        point is split there and is not an error.
    """
    xy = np.ascontiguousarray(xy_float, dtype=np.float64)
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise InputError(f"expected an (n, 2) array of coordinates, got shape {xy.shape}")
    if not np.isfinite(xy).all():
        raise InputError("coordinates must be finite")
    constraints = np.asarray(constraints, dtype=np.int64).reshape(-1, 2)
    if len(constraints) and (constraints.min() < 0 or constraints.max() >= len(xy)):
        raise InputError("constraint index out of range")
    # distinct doubles, numbered by first occurrence (CGAL would merge them anyway)
    _, first, inverse = np.unique(xy, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    row_of_vertex = first[order]  # input row of the k-th inserted vertex
    vertex_of_row = rank[inverse.ravel()]
    if len(row_of_vertex) < 3:
        return np.empty((0, 3), dtype=np.int64)
    tri, handles = _build(xy[row_of_vertex], vertex_of_row[constraints])
    if tri.number_of_vertices() != len(row_of_vertex):
        raise CertificationError(
            f"constraints cross in floating point: CGAL added "
            f"{tri.number_of_vertices() - len(row_of_vertex)} vertices"
        )
    if tri.dimension() < 2:
        return np.empty((0, 3), dtype=np.int64)
    try:
        faces = _faces_from_file(tri, xy[row_of_vertex])
    except ValueError:  # pragma: no cover - defensive: the file route checks itself
        faces = _faces_by_handles(tri, handles)
    return row_of_vertex[faces]


def _build(xy: np.ndarray, segments: np.ndarray) -> tuple[object, list[object]]:
    """Insert the points one by one (order kept), then the constraints by handle."""
    from CGAL.CGAL_Kernel import Point_2
    from CGAL.CGAL_Triangulation_2 import Constrained_Delaunay_triangulation_2

    tri = Constrained_Delaunay_triangulation_2()
    handles = [tri.insert(Point_2(x, y)) for x, y in xy.tolist()]
    for a, b in segments.tolist():
        if a != b:
            tri.insert_constraint(handles[a], handles[b])
    return tri, handles


def _faces_from_file(tri: object, xy: np.ndarray) -> np.ndarray:
    """Finite faces as vertex numbers (insertion order), via ``write_to_file``.

    Layout: "n+1 m dim", the n points (``finite_vertices()`` order), m lines of
    3 vertex numbers (0 is the infinite vertex), then neighbours and
    constraint flags (unread).  Raises ValueError if anything disagrees.
    """
    folder = "/dev/shm" if os.access("/dev/shm", os.W_OK) else None
    handle, name = tempfile.mkstemp(prefix="exactquads-cdt-", suffix=".tri", dir=folder)
    os.close(handle)
    try:
        tri.write_to_file(name, _PREC)
        with open(name, "rb") as stream:
            tokens = stream.read().split()
    finally:
        os.unlink(name)
    count, faces, dimension = (int(t) for t in tokens[:3])
    n = count - 1
    if n != len(xy) or dimension != 2 or len(tokens) < 3 + 2 * n + 3 * faces:
        raise ValueError("unexpected triangulation file header")
    printed = np.array(tokens[3 : 3 + 2 * n], dtype=np.float64).reshape(n, 2)
    if not np.array_equal(printed, xy):
        raise ValueError("CGAL vertices are not in insertion order")
    start = 3 + 2 * n
    cells = np.array(tokens[start : start + 3 * faces], dtype=np.int64).reshape(faces, 3)
    finite = cells[(cells != 0).all(axis=1)] - 1
    if len(finite) != tri.number_of_faces() or (len(finite) and finite.max() >= n):
        raise ValueError("face count or vertex number disagrees with CGAL")
    return finite


def _faces_by_handles(tri: object, handles: list[object]) -> np.ndarray:
    """Slow exact fallback: walk the finite faces, map vertex handles to numbers."""
    number = {h: k for k, h in enumerate(handles)}
    rows = [[number[f.vertex(j)] for j in range(3)] for f in tri.finite_faces()]
    return np.array(rows, dtype=np.int64).reshape(-1, 3)
