"""Lifting and CGAL Delaunay triangulations, returned as numpy index arrays.

This is the package's only door to CGAL's triangulations: everything else gets
plain ``(m, k)`` integer arrays of row indices and never imports CGAL.

Sections:

1. exact closest pair (the scale ``c`` of the heights) and the height laws
   (``uniform``, the paper's, ``multiscale``, and any registered with
   :func:`register_height_law`; the adaptive ones are in
   :mod:`exactquads.quads.adaptive`);
2. reading a triangulation back from CGAL (``write_to_file`` into a RAM-backed
   temporary file, in processes that allow it capped just past the part that
   is read (:func:`allow_capped_writes`), a vectorized parser, an exact
   coordinate match to rows; where the file is unreadable, CGAL's cells are
   iterated, with a :class:`~exactquads.errors.PerformanceWarning`);
3. ``delaunay_tetrahedra`` (``Delaunay_triangulation_3``);
4. ``delaunay_triangles_2d`` (``Delaunay_triangulation_2``, the pairing baseline);
5. ``constrained_triangles`` (``Constrained_Delaunay_triangulation_2``, mesh
   completion); vertices CGAL adds itself (crossing constraints) would match
   no input row, so they are refused.

Why the file route: the bindings carry no vertex info and Python iteration over
``finite_cells()`` costs about 12x the insertion.  ``write_to_file(path, 17)``
prints the vertices with 17 significant digits, which round-trips every double,
so each vertex is matched to an input row by *exact* float64 equality (a sort,
no nearest-neighbour guessing), and the mapping is verified before it is used.
"""

from __future__ import annotations

import math
import os
import signal
import tempfile
import threading
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from numbers import Integral
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from exactquads.errors import CertificationError, InputError, PerformanceWarning
from exactquads.geometry.kernel import Route, route_for

try:
    import resource
except ImportError:  # not on Windows: writes are never capped there
    resource = None

__all__ = [
    "HEIGHT_LAWS",
    "HeightLaw",
    "RowIndex",
    "allow_capped_writes",
    "closest_pair_distance",
    "closest_pair_squared",
    "constrained_triangles",
    "delaunay_tetrahedra",
    "delaunay_triangles_2d",
    "height_law",
    "multiscale_heights",
    "random_heights",
    "register_height_law",
    "uniform_heights",
]

# ---------------------------------------------------------------------------
# 1. Closest pair and heights
# ---------------------------------------------------------------------------

_U = 2.0**-53  # unit roundoff of float64


def _exact_int_columns(xy: np.ndarray) -> tuple[list[int], list[int]]:
    """Return the two coordinate columns of ``xy`` as lists of Python ints."""
    a = np.asarray(xy)
    if a.ndim != 2 or a.shape[1] != 2:
        raise InputError(f"expected an (n, 2) array of integer coordinates, got shape {a.shape}")
    if a.dtype == object:
        cols = ([], [])
        for j in (0, 1):
            for v in a[:, j].tolist():
                if isinstance(v, bool) or not isinstance(v, Integral):
                    raise InputError(f"coordinate {v!r} in column {j} is not an integer")
                cols[j].append(int(v))
        return cols
    if not np.issubdtype(a.dtype, np.integer):
        raise InputError(f"expected integer coordinates, got dtype {a.dtype}")
    return a[:, 0].tolist(), a[:, 1].tolist()


def closest_pair_squared(xy: np.ndarray) -> int:
    """Exact squared distance of the closest pair of points of ``xy``.

    ``xy`` is an ``(n, 2)`` array of exact integer coordinates (int64, or object
    dtype holding Python ints).  Returns a Python int; 0 when two rows are
    equal.  Expected O(n log n): a float kd-tree proposes pairs, exact integer
    arithmetic decides, and a proven error bound says which pairs must be
    checked (see the comments); when that bound is too loose (coordinates far
    beyond 2**53 times the closest distance) an exact sweep takes over.

    Raises
    ------
    InputError
        If there are fewer than two points or a coordinate is not an integer.
    """
    xs, ys = _exact_int_columns(xy)
    n = len(xs)
    if n < 2:
        raise InputError(f"a closest pair needs at least 2 points, got {n}")
    # Translate exactly so the floats carry the spread, not the offset.
    ox, oy = min(xs), min(ys)
    tx = [x - ox for x in xs]
    ty = [y - oy for y in ys]
    big = max(max(tx), max(ty))
    if big == 0:
        return 0  # all points equal
    if big >= 2**500:  # squared float distances would overflow: stay exact
        return _closest_pair_squared_sweep(tx, ty)
    if route_for(big + 1, terms=2) is not Route.PYTHON:  # dx*dx + dy*dy, |dx|, |dy| <= big
        ex = np.array(tx, dtype=np.int64)
        ey = np.array(ty, dtype=np.int64)
    else:
        ex = np.array(tx, dtype=object)
        ey = np.array(ty, dtype=object)

    def exact_sq(i: np.ndarray, j: np.ndarray) -> int:
        dx = ex[i] - ex[j]
        dy = ey[i] - ey[j]
        return int((dx * dx + dy * dy).min())

    # float(int) rounds correctly: each float coordinate is within u*big of the
    # exact one, so for every pair the float distance d_f and the true one d
    # satisfy |d_f - d| <= delta := 2*sqrt(2)*u*big (two endpoints, two axes).
    f = np.column_stack([np.array(tx, dtype=np.float64), np.array(ty, dtype=np.float64)])
    delta = 2.0 * math.sqrt(2.0) * _U * float(big)
    tree = cKDTree(f)
    _, nn = tree.query(f, k=2)
    # Column 0 is usually the point itself, but with equal floats it may be the
    # other one; take whichever neighbour is not the point.
    idx = np.arange(n)
    other = np.where(nn[:, 0] == idx, nn[:, 1], nn[:, 0])
    best = exact_sq(idx, other)  # exact, and an upper bound of the minimum
    if best == 0:
        return 0
    root = math.sqrt(best)  # correctly rounded, within u*root of sqrt(best)
    # Proof that checking the pairs within r suffices: a pair with true squared
    # distance < best has d < sqrt(best), hence d_f < sqrt(best) + delta.  The
    # kd-tree decides "distance <= r" in floating point with relative error far
    # below 1e-9, so r = (root + delta) * (1 + 1e-9) misses no such pair.
    # Bounded work: let (p, q) be a true closest pair, d* its distance.  p's
    # float nearest neighbour q' has d_f(p, q') <= d_f(p, q) <= d* + delta, so
    # sqrt(best) <= d(p, q') <= d* + 2*delta.  If delta <= sqrt(best)/4 then
    # d* >= sqrt(best)/2 and r < 3*d*, so by packing (points pairwise >= d*)
    # each point has O(1) partners within r.  Otherwise go exact.
    if delta > root / 4.0:
        return _closest_pair_squared_sweep(tx, ty, upper=best)
    r = (root + delta) * (1.0 + 1e-9)
    pairs = tree.query_pairs(r, output_type="ndarray")
    if len(pairs):
        best = min(best, exact_sq(pairs[:, 0], pairs[:, 1]))
    return best


def _closest_pair_squared_sweep(xs: list[int], ys: list[int], upper: int | None = None) -> int:
    """Exact closest pair by a sweep line over Python ints, O(n log n).

    Points are processed by increasing x; the active set holds the points whose
    x is within sqrt(best) of the sweep, ordered by (y, x).  Each new point is
    compared with the active points whose y is within sqrt(best); a packing
    argument bounds them by a constant.  ``upper`` is a known exact upper bound
    (a squared distance that some pair attains).
    """
    from sortedcontainers import SortedList

    order = sorted(range(len(xs)), key=lambda i: (xs[i], ys[i]))
    px = [xs[i] for i in order]
    py = [ys[i] for i in order]
    if upper is None:
        upper = (px[1] - px[0]) ** 2 + (py[1] - py[0]) ** 2
    best = upper
    active: SortedList = SortedList()
    left = 0
    for k in range(len(px)):
        x, y = px[k], py[k]
        if best == 0:
            return 0
        # Points with dx*dx >= best cannot improve on best.
        while left < k and (x - px[left]) ** 2 >= best:
            active.remove((py[left], px[left]))
            left += 1
        r = math.isqrt(best)  # |dy| > r implies dy*dy > best
        for qy, qx in active.irange((y - r,), (y + r + 1,), inclusive=(True, False)):
            d = (x - qx) ** 2 + (y - qy) ** 2
            if d < best:
                best = d
                r = math.isqrt(best)
        active.add((y, x))
    return best


def closest_pair_distance(xy: np.ndarray) -> float:
    """Distance of the closest pair as a float (rounded sqrt of the exact square)."""
    return math.sqrt(closest_pair_squared(xy))


def random_heights(n: int, c: float, rng: np.random.Generator, *, scale: float = 1.0) -> np.ndarray:
    """Heights drawn uniformly from the open interval (0, scale*c), float64.

    The paper lifts point i to height h_i in (0, c), c the closest-pair
    distance; ``scale`` widens or narrows the interval (its Fig. 9 uses
    0.25c ... 4c).  Draws that round onto an end point are redrawn, so every
    value is strictly inside.
    """
    hi = float(c) * float(scale)
    if not (math.isfinite(hi) and hi > np.nextafter(0.0, 1.0)):
        raise InputError(f"the height interval (0, {hi!r}) is empty or not finite")
    if n < 0:
        raise InputError(f"number of heights must be >= 0, got {n}")
    h = hi * rng.random(n)
    bad = np.flatnonzero((h <= 0.0) | (h >= hi))
    while len(bad):
        h[bad] = hi * rng.random(len(bad))
        bad = bad[(h[bad] <= 0.0) | (h[bad] >= hi)]
    return h


#: A height law: ``law(xy, c, rng)`` returns one finite float64 height per row
#: of the ``(n, 2)`` float64 points ``xy``, drawing from the Generator ``rng``;
#: ``c`` is the height scale times the closest-pair distance of ``xy``.
HeightLaw = Callable[[np.ndarray, float, np.random.Generator], np.ndarray]


def uniform_heights(xy: np.ndarray, c: float, rng: np.random.Generator) -> np.ndarray:
    """The paper's height law: uniform in the open interval (0, c) (:func:`random_heights`)."""
    return random_heights(len(xy), c, rng)


#: Natural logarithm of the ratio of the largest to the smallest height of the
#: "multiscale" law (docs/heights.md measures 10, 20 and 40).
MULTISCALE_SPREAD = 20.0


def multiscale_heights(
    xy: np.ndarray, c: float, rng: np.random.Generator, spread: float = MULTISCALE_SPREAD
) -> np.ndarray:
    """Log-uniform heights in (0, c): ``c * exp(-spread * u)`` for the
    paper's uniform draw u in (0, 1), so neighbouring heights differ by orders of
    magnitude and the liftings differ more from one another (more distinct
    valid quads per lifting after the first few, docs/heights.md).  Where
    rounding leaves the open interval (c near the smallest double), a uniform
    height of :func:`random_heights` drawn next from ``rng``.
    """
    u = random_heights(len(xy), 1.0, rng)
    h = float(c) * np.exp(-float(spread) * u)
    outside = ~((h > 0.0) & (h < c))
    if outside.any():
        h[outside] = random_heights(len(xy), c, rng)[outside]
    return h


#: The height laws by name (``heights="uniform"``); :func:`register_height_law` adds one.
HEIGHT_LAWS: dict[str, HeightLaw] = {"uniform": uniform_heights, "multiscale": multiscale_heights}


def register_height_law(name: str, law: HeightLaw) -> None:
    """Make ``law`` (see :data:`HeightLaw`) available as ``heights=name``.

    A law used with a process pool must be picklable (a module-level function).
    """
    if not isinstance(name, str) or not name:
        raise InputError(f"a height law's name must be a non-empty string, got {name!r}")
    if not callable(law):
        raise InputError(f"height law {name!r} must be callable, got {law!r}")
    HEIGHT_LAWS[name] = law


def height_law(spec: str | HeightLaw) -> tuple[str, HeightLaw]:
    """The name and function of a height law given by registered name or as a callable."""
    if callable(spec):
        return getattr(spec, "__name__", repr(spec)), spec
    if isinstance(spec, str) and spec in HEIGHT_LAWS:
        return spec, HEIGHT_LAWS[spec]
    raise InputError(
        f"heights must be one of {', '.join(map(repr, HEIGHT_LAWS))}, a callable "
        f"law(xy, c, rng) or arrays of heights; got {spec!r}"
    )


# ---------------------------------------------------------------------------
# 2. Reading triangulations back from CGAL
# ---------------------------------------------------------------------------

_PREC = 17  # significant digits: round-trips every float64


def _ram_dir() -> str | None:
    """A RAM-backed directory for the temporary file when there is one."""
    d = "/dev/shm"
    return d if os.path.isdir(d) and os.access(d, os.W_OK) else None


def _write_and_read(tri: object, needed: int | None = None) -> bytes:
    """Return the bytes of ``tri.write_to_file`` (17 digits), via a temporary file.

    ``needed``, an upper bound on the length of the part the caller parses, lets
    the file end there in a process that allows it (:func:`allow_capped_writes`),
    so the data may stop mid-line after that part.
    """
    fd, path = tempfile.mkstemp(prefix="exactquads-", suffix=".tri", dir=_ram_dir())
    os.close(fd)
    try:
        with _file_size_cap(needed):
            tri.write_to_file(path, _PREC)
        with open(path, "rb") as fh:
            return fh.read()
    finally:
        os.unlink(path)


_capped_writes_allowed = False


def allow_capped_writes(allowed: bool = True) -> bool:
    """Declare that this process belongs to exactquads, so that liftings may cap
    the size of the files it writes while CGAL writes one; returns the old setting.

    Why: after the part that is read, CGAL's ``Triangulation_3`` output ends
    with one empty line per cell, each flushed with ``std::endl``: about
    62,000 ``write`` calls at 1e4 points.  Capping the file size
    (``RLIMIT_FSIZE``) just past the part that is read makes CGAL's stream
    fail there and skip the rest (1e4 points, min of 15 on an idle machine:
    57 ms plain, 36 ms capped a lifting, 2 s of a 100-lifting run).  The limit
    is process-wide, so a library must not set it in its caller's process:
    capping is off unless the process's owner turns it on, as the exactquads
    command does for itself and as the initializer of its worker pool
    (``ProcessPoolExecutor(initializer=allow_capped_writes)``).  Outputs are
    the same either way.
    """
    global _capped_writes_allowed
    previous, _capped_writes_allowed = _capped_writes_allowed, bool(allowed)
    return previous


@contextmanager
def _file_size_cap(size: int | None) -> Iterator[None]:
    """Cap the files this process writes at ``size`` bytes while the block runs.

    Only where :func:`allow_capped_writes` turned capping on, and then only
    when this is the process's only Python thread (the GIL, held by the
    bindings during the write, keeps anything else in the process from
    starting a write), the ``resource`` module exists, SIGXFSZ is ignored
    (CPython's default: past the cap a write fails with EFBIG instead of
    killing the process) and the current limit is larger; else the block runs
    uncapped.  The old limit is always restored.
    """
    if (
        size is None
        or not _capped_writes_allowed
        or resource is None
        or threading.active_count() != 1
        or signal.getsignal(signal.SIGXFSZ) != signal.SIG_IGN
    ):
        yield
        return
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    unlimited = resource.RLIM_INFINITY
    if (soft != unlimited and soft <= size) or (hard != unlimited and hard < size):
        yield
        return
    resource.setrlimit(resource.RLIMIT_FSIZE, (size, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))


def _line_end(buf: np.ndarray, start: int, count: int, max_line: int) -> int:
    """Offset just past the ``count``-th newline at or after ``start``."""
    if count == 0:
        return start
    stop = min(len(buf), start + count * max_line)
    nl = np.flatnonzero(buf[start:stop] == 10)
    if len(nl) < count:
        nl = np.flatnonzero(buf[start:] == 10)
        if len(nl) < count:
            raise ValueError("truncated triangulation file")
    return start + int(nl[count - 1]) + 1


def _parse_numbers(data: bytes, start: int, count: int, dtype: type) -> np.ndarray:
    """Parse exactly ``count`` whitespace-separated numbers from ``data[start:]``.

    numpy's ``fromstring`` fills the values a short string lacks with whatever
    the memory held (numpy 2.4, no warning), so a non-number is appended: a
    short string then ends on it, which ``fromstring`` refuses (ValueError;
    older numpy warns and returns fewer values).
    """
    if count == 0:
        return np.empty(0, dtype=dtype)
    text = b"".join((memoryview(data)[start:], b" end"))
    out = np.fromstring(text, dtype=dtype, count=count, sep=" ")
    if out.size != count:
        raise ValueError("truncated triangulation file")
    return out


_TOKEN_MAX = 24  # longest %.17g double: "-2.2250738585072014e-308"


class _VertexLines(NamedTuple):
    """The vertex section of a triangulation file: ``n`` lines of ``dim``
    numbers in ``data[start:stop]``; ``ends[i, j]`` is the offset from
    ``start`` of the separator after number j of line i.  Parsed on demand."""

    data: bytes
    start: int
    stop: int
    n: int
    dim: int
    ends: np.ndarray

    def floats(self) -> np.ndarray:
        """The vertices as an ``(n, dim)`` float64 array (17 digits: exact)."""
        return _parse_numbers(self.data, self.start, self.n * self.dim, np.float64).reshape(
            self.n, self.dim
        )

    def int_xy(self) -> np.ndarray | None:
        """The first two coordinates as exact ``(n, 2)`` int64, or None.

        Integer-valued doubles below 1e17 are printed as plain digits
        (``%.17g``), so when every x and y token is an optional '-' and 1 to 10
        digits this reads them exactly, without the costly float parse of the
        rest of the line; anything else gives None (use :meth:`floats`).
        """
        if self.n == 0 or self.dim < 2:
            return None
        blk = np.frombuffer(
            self.data, dtype=np.uint8, count=self.stop - self.start, offset=self.start
        )
        last = self.ends[:, :2].ravel()  # token ends: x0, y0, x1, y1, ...
        first = np.empty_like(last)
        first[0] = 0
        first[2::2] = self.ends[:-1, -1] + 1  # line starts
        first[1::2] = last[::2] + 1
        negative = blk[first] == 45  # '-'
        first += negative
        lengths = last - first
        if lengths.min() < 1 or lengths.max() > 10:
            return None
        back = np.arange(lengths.max(), 0, -1)[:, None]
        digits = blk.take(last - back, mode="clip") - np.uint8(48)  # right-aligned digit rows
        outside = back > lengths
        if not ((digits <= 9) | outside).all():
            return None
        digits[outside] = 0
        values = digits[0].astype(np.int64)
        for row in digits[1:]:  # Horner, most significant digit first
            values *= 10
            values += row
        values[negative] *= -1
        return values.reshape(self.n, 2)


def _vertex_lines(data: bytes, buf: np.ndarray, start: int, n: int, dim: int) -> _VertexLines:
    """Locate ``n`` vertex lines of ``dim`` numbers at ``data[start:]``.

    One scan for separators finds the lines and every number's end (which
    :meth:`_VertexLines.int_xy` reuses).  CGAL separates the numbers by one
    space and ends each line with a newline; any other layout (an empty
    number, another whitespace byte) raises ``ValueError``.  Room for typical
    lines is scanned first, for the longest possible ones only if that falls
    short.
    """
    count = n * dim
    for size in (n * (12 * dim + 8), n * dim * (_TOKEN_MAX + 1)):
        ends = np.flatnonzero(buf[start : start + size] <= 32)
        if len(ends) >= count:
            break
    else:
        raise ValueError("truncated triangulation file")
    ends = ends[:count]
    layout = np.full(dim, 32, dtype=np.uint8)
    layout[-1] = 10
    empty = np.diff(ends, prepend=-1) < 2  # two separators in a row
    ends = ends.reshape(n, dim)
    if empty.any() or not (buf[start + ends] == layout).all():
        raise ValueError("unexpected vertex line in triangulation file")
    stop = start + int(ends[-1, -1]) + 1 if n else start
    return _VertexLines(data, start, stop, n, dim, ends)


def _parse_tds3_file(data: bytes, dim: int) -> tuple[_VertexLines, np.ndarray]:
    """Vertex lines (``n`` of ``dim`` numbers) and cells ``(m, dim + 1)`` of a
    Triangulation_3 file.

    Layout: dimension, n, the n points (``finite_vertices()`` order), the
    number m of cells including infinite ones, m lines of dim+1 vertex indices
    (0 is the infinite vertex, the points are 1..n), then neighbours (unread).
    """
    buf = np.frombuffer(data, dtype=np.uint8)
    p = _line_end(buf, 0, 2, 64)
    head = data[:p].split()
    if int(head[0]) != dim:
        raise ValueError("unexpected dimension in triangulation file")
    lines = _vertex_lines(data, buf, p, int(head[1]), dim)
    p2 = _line_end(buf, lines.stop, 1, 64)
    m = int(data[lines.stop : p2])
    # One number more (the first neighbour index), so the last cell's last index
    # is known to be complete even when the data end soon after (a capped write).
    numbers = _parse_numbers(data, p2, m * (dim + 1) + 1, np.int64)
    return lines, numbers[:-1].reshape(m, dim + 1)


def _parse_tds2_file(data: bytes) -> tuple[_VertexLines, np.ndarray, int]:
    """Vertex lines (``n`` of 2 numbers), faces ``(m, dim + 1)`` and dimension
    of a Triangulation_2 file.

    Layout: "n+1 m dim" (n+1 counts the infinite vertex, index 0, not
    printed), the n points, m lines of dim+1 vertex indices (all faces,
    infinite ones included), then neighbours (and, for constrained
    triangulations, constraint flags), unread.
    """
    buf = np.frombuffer(data, dtype=np.uint8)
    p = _line_end(buf, 0, 1, 64)
    nv, m, dim = (int(t) for t in data[:p].split())
    n = nv - 1 if nv > 0 else 0
    lines = _vertex_lines(data, buf, p, n, 2)
    k = dim + 1 if dim >= 0 else 1
    faces = _parse_numbers(data, lines.stop, m * k, np.int64).reshape(m, k)
    return lines, faces, dim


def _rows_of_vertices(vertices: np.ndarray, coords: np.ndarray) -> np.ndarray:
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


def _finite_simplices(cells: np.ndarray, vertex_rows: np.ndarray) -> np.ndarray:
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
        (``(n, 2)`` int64, :meth:`_VertexLines.int_xy`); a ``ValueError``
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
    parse: Callable[[bytes], tuple[_VertexLines, np.ndarray]],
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
        rows = _rows_of_vertices(lines.floats(), coords)
    return _finite_simplices(cells, rows)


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


def _warn_slow(what: str, count: int = 1) -> None:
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
# 3. 3D Delaunay of the lifted points
# ---------------------------------------------------------------------------


def _delaunay_3(xyz: np.ndarray) -> object:
    """CGAL ``Delaunay_triangulation_3`` of the rows of a float64 array (bulk insert)."""
    from CGAL.CGAL_Triangulation_3 import Delaunay_triangulation_3

    t = Delaunay_triangulation_3()
    t.insert(list(map(_point_constructor(3), *xyz.T.tolist())))
    return t


def _tds3_prefix(tri: object) -> int:
    """An upper bound on the bytes of a ``Triangulation_3`` file up to the first
    neighbour index: what :func:`_parse_tds3_file` reads.

    Two header lines, n lines of three doubles (each at most ``_TOKEN_MAX``
    characters and a separator), the cell count, m lines of four indices in
    0..n (each at most ``len(str(n))`` digits and a separator), then one
    neighbour index in 0..m-1; an integer line is at most 21 bytes.
    """
    n = tri.number_of_vertices()
    m = tri.number_of_cells()  # infinite cells included, as in the file
    vertices = n * 3 * (_TOKEN_MAX + 1)
    return 3 * 21 + vertices + m * 4 * (len(str(n)) + 1) + len(str(m)) + 1


def _tetrahedra_of(tri: object, xyz: np.ndarray, index: RowIndex | None = None) -> np.ndarray:
    """Finite cells of a CGAL ``Delaunay_triangulation_3`` built from ``xyz`` as rows.

    ``tri`` must contain exactly the points of ``xyz`` (float64 rows).  Returns
    an ``(m, 4)`` int64 array; ``(0, 4)`` when ``tri.dimension() < 3``.
    """
    if tri.dimension() < 3:
        return np.empty((0, 4), dtype=np.int64)
    tets = _extract(tri, lambda b: _parse_tds3_file(b, 3), xyz, index, _tds3_prefix(tri))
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
    tets, slow = _tetrahedra(arr, index)
    if slow:
        _warn_slow("delaunay_tetrahedra")
    return tets


def _tetrahedra(arr: np.ndarray, index: RowIndex | None = None) -> tuple[np.ndarray, bool]:
    """:func:`delaunay_tetrahedra` of checked float64 rows, and whether the slow
    route read them (no warning: liftings in worker processes report it in
    their statistics, and the caller warns once)."""
    if len(arr) < 4:
        return np.empty((0, 4), dtype=np.int64), False
    tri = _delaunay_3(arr)
    return _read_back(tri, lambda: _tetrahedra_of(tri, arr, index), tri.finite_cells, 4, arr)


# ---------------------------------------------------------------------------
# 4. 2D triangulations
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

    def parse(data: bytes) -> tuple[_VertexLines, np.ndarray]:
        lines, faces, dim = _parse_tds2_file(data)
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
        _warn_slow("delaunay_triangles_2d")
    return tris


# ---------------------------------------------------------------------------
# 5. Constrained 2D triangulations (mesh completion)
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
        _warn_slow("constrained_triangles")
    return tris
