"""CGAL's Delaunay triangulations, returned as numpy index arrays.

This is the package's only door to CGAL: everything else gets plain ``(m, k)``
integer arrays of row indices and never imports CGAL.

- :func:`delaunay_tetrahedra` (``Delaunay_triangulation_3``, of the lifted points);
- :func:`delaunay_triangles_2d` (``Delaunay_triangulation_2``, the pairing baseline);
- :func:`constrained_triangles` (``Constrained_Delaunay_triangulation_2``, mesh
  completion); vertices CGAL adds itself (crossing constraints) would match no
  input row, so they are refused.

A triangulation is read back through ``write_to_file`` into a RAM-backed
temporary file (capped just past the part that is read where
:mod:`~exactquads.quads.capped_writes` allows it, else through a named pipe
closed there, :mod:`~exactquads.quads.fifo`), parsed
(:mod:`~exactquads.quads.tdsfile`) and matched to rows exactly
(:mod:`~exactquads.quads.vertex_rows`); where the file is unreadable, CGAL's
cells are iterated, with a :class:`~exactquads.errors.PerformanceWarning`.

Why the file route: the bindings carry no vertex info and Python iteration over
``finite_cells()`` costs about 12x the insertion.  ``write_to_file(path, 17)``
prints the vertices with 17 significant digits, which round-trips every double,
so each vertex is matched to an input row by *exact* float64 equality (a sort,
no nearest-neighbour guessing), and the mapping is verified before it is used.
"""

from __future__ import annotations

import os
import tempfile
import warnings
from collections.abc import Callable

import numpy as np

from exactquads.errors import CertificationError, InputError, PerformanceWarning
from exactquads.quads.capped_writes import can_cap, file_size_cap
from exactquads.quads.fifo import read_prefix
from exactquads.quads.tdsfile import TOKEN_MAX, VertexLines, parse_tds2_file, parse_tds3_file
from exactquads.quads.vertex_rows import RowIndex, finite_simplices, rows_of_vertices

__all__ = [
    "constrained_triangles",
    "delaunay_tetrahedra",
    "delaunay_triangles_2d",
    "read_tetrahedra",
    "warn_slow",
]

_PREC = 17  # significant digits: round-trips every float64


def _ram_dir() -> str | None:
    """A RAM-backed directory for the temporary file when there is one."""
    d = "/dev/shm"
    return d if os.path.isdir(d) and os.access(d, os.W_OK) else None


def _write_and_read(tri: object, needed: int | None = None) -> bytes:
    """Return the bytes of ``tri.write_to_file`` (17 digits), via a temporary file.

    ``needed``, an upper bound on the length of the part the caller parses, lets
    the file end there (capped where
    :func:`~exactquads.quads.capped_writes.allow_capped_writes` allows it, else
    through a named pipe, :func:`~exactquads.quads.fifo.read_prefix`), so the
    data may stop mid-line after that part.
    """
    if needed is not None and not can_cap(needed):
        data = read_prefix(lambda path: tri.write_to_file(path, _PREC), needed, _ram_dir())
        if data is not None:
            return data
    fd, path = tempfile.mkstemp(prefix="exactquads-", suffix=".tri", dir=_ram_dir())
    os.close(fd)
    try:
        with file_size_cap(needed):
            tri.write_to_file(path, _PREC)
        with open(path, "rb") as fh:
            return fh.read()
    finally:
        os.unlink(path)


def _point_constructor(d: int) -> Callable[..., object]:
    """The fastest callable that makes a CGAL ``Point_d`` from d floats.

    SWIG's proxy class (``Point_3(x, y, z)``) costs about 2 us per point, more
    than CGAL's insertion of it; the bindings' raw constructor
    (``_CGAL_Kernel.new_Point_3``) makes the same owned C++ point about 12x
    faster, and every CGAL method taking points accepts it.  The proxy class is
    the fallback when a binding release lacks the raw one.
    """
    from CGAL import CGAL_Kernel

    name = f"Point_{d}"
    raw = getattr(getattr(CGAL_Kernel, "_CGAL_Kernel", None), f"new_{name}", None)
    return raw if callable(raw) else getattr(CGAL_Kernel, name)


def _as_float_points(a: np.ndarray, d: int, what: str) -> np.ndarray:
    """Validate an ``(n, d)`` array of finite floats and return it as float64."""
    arr = np.asarray(a)
    if arr.ndim != 2 or arr.shape[1] != d:
        raise InputError(f"{what}: expected an (n, {d}) array, got shape {arr.shape}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    if not np.isfinite(arr).all():
        bad = int(np.flatnonzero(~np.isfinite(arr).all(axis=1))[0])
        raise InputError(f"{what}: row {bad} is not finite")
    return arr


def _extract(
    tri: object,
    parse: Callable[[bytes], tuple[VertexLines, np.ndarray]],
    coords: np.ndarray,
    index: RowIndex | None = None,
    needed: int | None = None,
) -> np.ndarray:
    """Finite simplices of ``tri`` as input rows, through the file route
    (``needed``: see :func:`_write_and_read`)."""
    lines, cells = parse(_write_and_read(tri, needed))
    rows = None
    xy = lines.int_xy() if index is not None and index.ok else None
    if xy is not None:
        try:
            rows = index.rows_of(xy)
        except ValueError:
            rows = None
    if rows is None:
        rows = rows_of_vertices(lines.floats(), coords)
    return finite_simplices(cells, rows)


def _read_back(
    tri: object,
    read: Callable[[], np.ndarray],
    cells: Callable[[], object],
    k: int,
    arr: np.ndarray,
) -> tuple[np.ndarray, bool]:
    """The simplices of ``tri`` by ``read()`` (the file route), or where its checks
    fail by iterating ``cells()``; and whether that slow route was taken."""
    try:
        return read(), False
    except ValueError:
        return _extract_by_iteration(tri, cells(), k, arr), True


def warn_slow(what: str, count: int = 1) -> None:
    """Tell the caller that ``count`` triangulations were read by cell iteration."""
    warnings.warn(
        f"{what}: {count} triangulation(s) read back by iterating CGAL's cells, about "
        "12x slower than the file route, whose file was unreadable (a full "
        f"{_ram_dir() or tempfile.gettempdir()}?); the result is exact all the same",
        PerformanceWarning,
        stacklevel=3,
    )


def _extract_by_iteration(tri: object, cells: object, k: int, coords: np.ndarray) -> np.ndarray:
    """Slow exact fallback: iterate CGAL's finite cells/faces, match handles by coordinates.

    Used when the file route's own checks fail (a temporary file cut short
    because its directory is full); it keeps the promise "never a wrong
    index" without trusting the file.
    """
    row_of: dict[tuple[float, ...], int] = {}
    for i, r in enumerate(coords.tolist()):
        row_of.setdefault(tuple(r), i)
    d = coords.shape[1]
    vrow: dict[object, int] = {}
    for v in tri.finite_vertices():
        p = v.point()
        key = (p.x(), p.y(), p.z()) if d == 3 else (p.x(), p.y())
        vrow[v] = row_of[key]
    out = [[vrow[c.vertex(j)] for j in range(k)] for c in cells]
    return np.array(out, dtype=np.int64).reshape(-1, k)


# ---------------------------------------------------------------------------
# 1. 3D Delaunay of the lifted points
# ---------------------------------------------------------------------------


def _delaunay_3(xyz: np.ndarray) -> object:
    """CGAL ``Delaunay_triangulation_3`` of the rows of a float64 array (bulk insert)."""
    from CGAL.CGAL_Triangulation_3 import Delaunay_triangulation_3

    t = Delaunay_triangulation_3()
    t.insert(list(map(_point_constructor(3), *xyz.T.tolist())))
    return t


def _tds3_prefix(tri: object) -> int:
    """An upper bound on the bytes of a ``Triangulation_3`` file up to the first
    neighbour index: what :func:`parse_tds3_file` reads.

    Two header lines, n lines of three doubles (each at most ``TOKEN_MAX``
    characters and a separator), the cell count, m lines of four indices in
    0..n (each at most ``len(str(n))`` digits and a separator), then one
    neighbour index in 0..m-1; an integer line is at most 21 bytes.
    """
    n = tri.number_of_vertices()
    m = tri.number_of_cells()  # infinite cells included, as in the file
    vertices = n * 3 * (TOKEN_MAX + 1)
    return 3 * 21 + vertices + m * 4 * (len(str(n)) + 1) + len(str(m)) + 1


def _tetrahedra_of(tri: object, xyz: np.ndarray, index: RowIndex | None = None) -> np.ndarray:
    """Finite cells of a CGAL ``Delaunay_triangulation_3`` built from ``xyz`` as rows.

    ``tri`` must contain exactly the points of ``xyz`` (float64 rows).  Returns
    an ``(m, 4)`` int64 array; ``(0, 4)`` when ``tri.dimension() < 3``.
    """
    if tri.dimension() < 3:
        return np.empty((0, 4), dtype=np.int64)
    tets = _extract(tri, lambda b: parse_tds3_file(b, 3), xyz, index, _tds3_prefix(tri))
    if len(tets) != tri.number_of_finite_cells():
        raise ValueError("finite cell count differs from CGAL's")
    return tets


def delaunay_tetrahedra(xyz: np.ndarray, *, index: RowIndex | None = None) -> np.ndarray:
    """Finite tetrahedra of CGAL's 3D Delaunay triangulation of the rows of ``xyz``.

    ``xyz`` is an ``(n, 3)`` float64 array (the lifted points).  Returns an
    ``(m, 4)`` int64 array of row indices, each row one finite cell in CGAL's
    vertex order.  Rows that are equal as doubles are one CGAL vertex; it is
    reported as the smallest such row.  Degenerate lifts (fewer than 4 distinct
    points, all coplanar or collinear) give shape ``(0, 4)``.  The result is
    only a candidate set: CGAL computes on the rounded doubles.  ``index``, a
    :class:`RowIndex` of ``xyz[:, :2]`` built once for many liftings of the
    same points, speeds up matching CGAL's vertices to rows (same result).
    """
    arr = _as_float_points(xyz, 3, "delaunay_tetrahedra")
    tets, slow = read_tetrahedra(arr, index)
    if slow:
        warn_slow("delaunay_tetrahedra")
    return tets


def read_tetrahedra(arr: np.ndarray, index: RowIndex | None = None) -> tuple[np.ndarray, bool]:
    """:func:`delaunay_tetrahedra` of checked float64 rows, and whether the slow
    route read them (no warning: liftings in worker processes report it in
    their statistics, and the caller warns once)."""
    if len(arr) < 4:
        return np.empty((0, 4), dtype=np.int64), False
    tri = _delaunay_3(arr)
    return _read_back(tri, lambda: _tetrahedra_of(tri, arr, index), tri.finite_cells, 4, arr)


# ---------------------------------------------------------------------------
# 2. 2D triangulations
# ---------------------------------------------------------------------------


def _delaunay_2(xy: np.ndarray) -> object:
    """CGAL ``Delaunay_triangulation_2`` of the rows of a float64 array (bulk insert)."""
    from CGAL.CGAL_Triangulation_2 import Delaunay_triangulation_2

    t = Delaunay_triangulation_2()
    t.insert(list(map(_point_constructor(2), *xy.T.tolist())))
    return t


def _triangles_of(tri: object, xy: np.ndarray) -> np.ndarray:
    """Finite faces of a CGAL 2D triangulation built from ``xy``, as rows ``(t, 3)``.

    Works for any triangulation whose ``write_to_file`` starts with the
    Triangulation_2 layout (``Delaunay_triangulation_2``, constrained ones).
    ``(0, 3)`` when ``tri.dimension() < 2``.
    """
    if tri.dimension() < 2:
        return np.empty((0, 3), dtype=np.int64)

    def parse(data: bytes) -> tuple[VertexLines, np.ndarray]:
        lines, faces, dim = parse_tds2_file(data)
        if dim != 2:
            raise ValueError("unexpected dimension in triangulation file")
        return lines, faces

    tris = _extract(tri, parse, xy)
    if len(tris) != tri.number_of_faces():
        raise ValueError("finite face count differs from CGAL's")
    return tris


def delaunay_triangles_2d(xy: np.ndarray) -> np.ndarray:
    """Finite triangles of CGAL's 2D Delaunay triangulation of the rows of ``xy``.

    ``xy`` is an ``(n, 2)`` float64 array.  Returns a ``(t, 3)`` int64 array of
    row indices (counter-clockwise, CGAL's order); rows equal as doubles are one
    vertex, reported as the smallest row.  Collinear or fewer than 3 distinct
    points give shape ``(0, 3)``.  Used by the triangle-pairing baseline.
    """
    arr = _as_float_points(xy, 2, "delaunay_triangles_2d")
    if len(arr) < 3:
        return np.empty((0, 3), dtype=np.int64)
    tri = _delaunay_2(arr)
    tris, slow = _read_back(tri, lambda: _triangles_of(tri, arr), tri.finite_faces, 3, arr)
    if slow:
        warn_slow("delaunay_triangles_2d")
    return tris


# ---------------------------------------------------------------------------
# 3. Constrained 2D triangulations (mesh completion)
# ---------------------------------------------------------------------------


def constrained_triangles(xy_float: np.ndarray, constraints: np.ndarray) -> np.ndarray:
    """Finite triangles of CGAL's constrained Delaunay triangulation.

    ``xy_float`` is an ``(n, 2)`` float64 array, ``constraints`` ``(k, 2)`` rows
    of point indices that must become edges.  Returns ``(t, 3)`` int64 rows of
    point indices (counter-clockwise); rows equal as doubles are one vertex,
    reported as the smallest row; collinear input gives shape ``(0, 3)``.
    A constraint through an input point is split there.  Raises
    CertificationError when two constraints cross as CGAL sees the doubles
    (CGAL would add a vertex that is not an input point).

    Examples
    --------
    >>> xy = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.5]])
    >>> tris = constrained_triangles(xy, np.array([[0, 2]]))
    >>> len(tris), int(((tris == 0).any(axis=1) & (tris == 2).any(axis=1)).sum())
    (4, 2)
    """
    from CGAL.CGAL_Triangulation_2 import Constrained_Delaunay_triangulation_2

    arr = _as_float_points(xy_float, 2, "constrained_triangles")
    constraints = np.asarray(constraints, dtype=np.int64).reshape(-1, 2)
    if len(constraints) and (constraints.min() < 0 or constraints.max() >= len(arr)):
        raise InputError("constrained_triangles: constraint index out of range")
    if len(arr) < 3:
        return np.empty((0, 3), dtype=np.int64)
    tri = Constrained_Delaunay_triangulation_2()
    point = _point_constructor(2)
    handles = [tri.insert(point(x, y)) for x, y in arr.tolist()]
    for a, b in constraints.tolist():
        if handles[a] != handles[b]:
            tri.insert_constraint(handles[a], handles[b])
    added = tri.number_of_vertices() - len(np.unique(arr, axis=0))
    if added:
        raise CertificationError(
            f"constraints cross in floating point: CGAL added {added} vertices"
        )
    tris, slow = _read_back(tri, lambda: _triangles_of(tri, arr), tri.finite_faces, 3, arr)
    if slow:
        warn_slow("constrained_triangles")
    return tris
