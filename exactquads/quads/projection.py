"""The exact projection of tetrahedra (rows of 4 point indices) to the plane:
the kind of each (:mod:`~exactquads.quads.classification`) and its quads as
canonical rows, counter-clockwise with the smallest index first."""

from __future__ import annotations

from typing import Any

import numpy as np

from exactquads.geometry.points import PointSet
from exactquads.quads.classification import CYCLES, Projection, classify
from exactquads.quads.validity import CallerRows

__all__ = ["project", "project_tetrahedra"]


def project_tetrahedra(points: Any, tetrahedra: Any) -> tuple[np.ndarray, np.ndarray]:
    """Exact projection of tetrahedra (rows of 4 point indices) to the plane.

    Returns
    -------
    kinds, quads
        ``kinds`` (m,) int8 :class:`Projection` codes; ``quads`` (k, 4) the
        rows with ``kinds == QUAD``, in their order, counter-clockwise with
        the smallest index first.  DEGENERATE takes precedence: a projection
        with three collinear points (including a point on an edge of the
        triangle of the others, or two rows of one point) is DEGENERATE, not
        TRIANGLE.

    Examples
    --------
    >>> from exactquads.geometry.points import as_point_set
    >>> ps = as_point_set([(0, 0), (4, 0), (4, 4), (0, 4), (3, 1), (2, 0)])
    >>> kinds, quads = project_tetrahedra(ps, [[2, 0, 3, 1], [0, 1, 2, 4], [0, 1, 5, 3]])
    >>> [Projection(k).name for k in kinds], quads.tolist()
    (['QUAD', 'TRIANGLE', 'DEGENERATE'], [[0, 1, 2, 3]])
    """
    door = CallerRows(points)
    tetra = door.rows(tetrahedra, 4, what="tetrahedra row")
    kinds, quads = project(door.given(), tetra)  # the caller's own indices, reordered
    return kinds, quads.astype(np.int64)


def project(ps: PointSet, tetra: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`project_tetrahedra` on checked rows; quads as int32 when n < 2**31.

    :func:`~exactquads.quads.classification.classify` gives each row's kind
    and case (the cycle and its turn); :data:`_ROTATIONS` maps (case, column
    of the smallest index) to the columns of the canonical row.
    """
    m = len(tetra)
    if m == 0:
        return np.zeros(0, dtype=np.int8), np.zeros((0, 4), dtype=_index_dtype(ps.n))
    columns = np.ascontiguousarray(tetra.T)  # (4, m): each vertex slot contiguous
    kinds, case = classify(ps, columns)
    rows = np.flatnonzero(kinds == Projection.QUAD)
    t = columns[:, rows]
    # column of the smallest index (the four are distinct in a general row)
    upper = np.minimum(t[2], t[3]) < np.minimum(t[0], t[1])
    smallest = np.where(upper, (t[3] < t[2]).view(np.int8) + 2, (t[1] < t[0]).view(np.int8))
    combo = case[rows].astype(np.intp) * 4 + smallest  # row of _ROTATIONS
    flat = tetra[rows].astype(_index_dtype(ps.n)).ravel()  # the rows, row-major
    base = np.arange(0, flat.size, 4, dtype=np.intp)
    quads = np.empty((len(rows), 4), dtype=flat.dtype)
    for j in range(4):
        quads[:, j] = flat[base + _ROTATIONS[:, j][combo]]
    return kinds, quads


def _index_dtype(n: int):
    return np.int32 if n < 2**31 else np.int64


def _rotation_table() -> np.ndarray:
    """(case of :data:`~exactquads.quads.classification.CYCLES`, column of the
    smallest index) -> the columns of the canonical row."""
    rotations = np.zeros((len(CYCLES) * 4, 4), dtype=np.intp)
    for k, cycle in enumerate(CYCLES.tolist()):
        for smallest in range(4):
            start = cycle.index(smallest)
            rotations[k * 4 + smallest] = [cycle[(start + j) % 4] for j in range(4)]
    return rotations


_ROTATIONS = _rotation_table()
