"""CGAL's vertices matched to the input rows exactly: by float64 equality
after a sort (:func:`rows_of_vertices`), or by an integer key built once per
point set (:class:`RowIndex`); every mapping is checked before it is used, so
a wrong index can never come out."""

from __future__ import annotations

import numpy as np

__all__ = ["RowIndex", "finite_simplices", "rows_of_vertices"]


def rows_of_vertices(vertices: np.ndarray, coords: np.ndarray) -> np.ndarray:
    """For each CGAL vertex, the smallest input row with exactly equal coordinates.

    CGAL merges equal points, so its vertices are the distinct input rows.
    Sorting both sides lexicographically must pair them one to one; this is
    checked exactly (float64 equality) and a ``ValueError`` is raised on any
    mismatch, so a wrong index can never come out.
    """
    d = coords.shape[1]
    # Fast path: a plain sort on x when no two input x are equal; otherwise a
    # stable lexicographic sort, so equal rows keep index order (smallest first).
    order = np.argsort(coords[:, 0])
    sx = coords[order, 0]
    ties = len(sx) > 1 and not (sx[1:] > sx[:-1]).all()
    if ties:
        order = np.lexsort(coords.T[::-1])
    sc = coords[order]
    first = np.ones(len(sc), dtype=bool)
    first[1:] = np.any(sc[1:] != sc[:-1], axis=1)
    rows = order[first]
    uniq = sc[first]
    if not ties:  # the check below then also proves the vertex x are distinct
        vorder = np.argsort(vertices[:, 0])
    else:
        vorder = np.lexsort(vertices.T[::-1]) if len(vertices) else np.empty(0, np.int64)
    if vertices.shape != (len(uniq), d) or not np.array_equal(vertices[vorder], uniq):
        raise ValueError("CGAL vertices do not match the input rows exactly")
    out = np.empty(len(vertices), dtype=np.int64)
    out[vorder] = rows
    return out


def finite_simplices(cells: np.ndarray, vertex_rows: np.ndarray) -> np.ndarray:
    """Drop simplices with the infinite vertex 0 and map 1..n to input rows."""
    keep = np.ones(len(cells), dtype=bool)
    keep[np.flatnonzero(cells == 0) // cells.shape[1]] = False  # few: the hull's facets
    finite = cells.compress(keep, axis=0)
    if len(finite) and (finite.min() < 1 or finite.max() > len(vertex_rows)):
        raise ValueError("vertex index out of range in triangulation file")
    return np.concatenate([[-1], vertex_rows]).take(finite)  # file index k: vertex k - 1


class RowIndex:
    """Exact lookup of the rows of an ``(n, 2)`` float64 array by value, built
    once per point set and reused for every lifting of it.

    Usable (``ok``) when every coordinate is an integer of absolute value below
    2**30 and no two rows are equal: then ``(x + 2**30) * 2**31 + (y + 2**30)``
    is an exact int64 key, and each CGAL vertex is matched by binary search
    instead of sorting the vertices and the input again.
    """

    def __init__(self, xy: np.ndarray) -> None:
        xy = np.asarray(xy, dtype=np.float64)
        self.ok = bool(
            xy.ndim == 2
            and xy.shape[1] == 2
            and len(xy)
            and np.isfinite(xy).all()
            and (np.abs(xy) < 2**30).all()
            and (xy == np.round(xy)).all()
        )
        if not self.ok:
            return
        keys = _planar_keys(xy)
        self.order = np.argsort(keys)
        self.keys = keys[self.order]
        self.ok = bool((self.keys[1:] > self.keys[:-1]).all())

    def rows_of(self, xy: np.ndarray) -> np.ndarray:
        """The row of every CGAL vertex from its exact integer ``(x, y)``
        (``(n, 2)`` int64, :meth:`exactquads.quads.tdsfile.VertexLines.int_xy`); a ``ValueError``
        unless the vertices are the indexed rows one to one.

        The heights need no check: the indexed ``(x, y)`` are distinct and
        CGAL keeps every inserted point as given, so the vertex with row r's
        ``(x, y)`` is row r's lifted point.
        """
        xy = np.asarray(xy, dtype=np.int64)
        if not self.ok or xy.shape != (len(self.keys), 2) or (np.abs(xy) >= 2**30).any():
            raise ValueError("CGAL vertices do not match the input rows exactly")
        keys = _planar_keys(xy)
        at = np.searchsorted(self.keys, keys)
        at[at == len(self.keys)] = 0
        if not np.array_equal(self.keys[at], keys):
            raise ValueError("CGAL vertices do not match the input rows exactly")
        rows = self.order[at]
        if np.bincount(rows, minlength=len(rows)).max(initial=0) > 1:
            raise ValueError("CGAL vertices do not match the input rows exactly")
        return rows


def _planar_keys(xy: np.ndarray) -> np.ndarray:
    """Exact int64 keys of integer rows with |coordinates| < 2**30."""
    x = xy[:, 0].astype(np.int64) + 2**30
    return x * 2**31 + (xy[:, 1].astype(np.int64) + 2**30)
