"""Tests of the liftings: exact closest pair, heights, CGAL and its index mapping
(exactquads.quads.closest_pair, lifting, cgal, tdsfile, vertex_rows, capped_writes)."""

from __future__ import annotations

import itertools
import resource
import threading

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads.errors import InputError, PerformanceWarning
from exactquads.quads import cgal, closest_pair, lifting, tdsfile, vertex_rows
from exactquads.quads.capped_writes import allow_capped_writes, can_cap

# ---------------------------------------------------------------------------
# Helpers written independently of the module under test
# ---------------------------------------------------------------------------


def first_rows(coords: np.ndarray) -> dict[tuple[float, ...], int]:
    """Map each distinct coordinate tuple to its smallest row."""
    out: dict[tuple[float, ...], int] = {}
    for i, r in enumerate(coords.tolist()):
        out.setdefault(tuple(r), i)
    return out


def slow_cells(tri, coords: np.ndarray, k: int) -> list[tuple[int, ...]]:
    """The slow route: iterate CGAL's finite cells/faces, look rows up by coordinates."""
    rows = first_rows(coords)
    it = tri.finite_cells() if k == 4 else tri.finite_faces()
    out = []
    for c in it:
        key = []
        for j in range(k):
            p = c.vertex(j).point()
            key.append(rows[(p.x(), p.y(), p.z()) if k == 4 else (p.x(), p.y())])
        out.append(tuple(key))
    return sorted(out)


def as_sorted(a: np.ndarray) -> list[tuple[int, ...]]:
    return sorted(map(tuple, a.tolist()))


def check_tetrahedra(xyz: np.ndarray) -> np.ndarray:
    """Fast route equals slow route on one CGAL triangulation; structural checks."""
    xyz = np.asarray(xyz, dtype=np.float64)
    tri = cgal._delaunay_3(xyz)
    fast = cgal._tetrahedra_of(tri, xyz)
    assert fast.dtype == np.int64 and fast.ndim == 2 and fast.shape[1] == 4
    if tri.dimension() < 3:
        assert fast.shape == (0, 4)
        return fast
    assert as_sorted(fast) == slow_cells(tri, xyz, 4)
    # Four distinct rows, with four distinct points, in every tetrahedron.
    assert all(len(set(map(tuple, xyz[t].tolist()))) == 4 for t in fast)
    # Every distinct point is a vertex (dimension 3), reported as its first row.
    assert set(fast.ravel().tolist()) == set(first_rows(xyz).values())
    # Counts: our own faces and edges against CGAL's, and Euler for a 3-ball.
    faces = {tuple(sorted(f)) for t in fast.tolist() for f in itertools.combinations(t, 3)}
    edges = {tuple(sorted(e)) for t in fast.tolist() for e in itertools.combinations(t, 2)}
    v = len(first_rows(xyz))
    assert len(fast) == tri.number_of_finite_cells()
    assert len(faces) == tri.number_of_finite_facets()
    assert len(edges) == tri.number_of_finite_edges()
    assert v - len(edges) + len(faces) - len(fast) == 1
    return fast


def check_triangles(xy: np.ndarray) -> np.ndarray:
    """Same checks for the 2D Delaunay triangulation."""
    xy = np.asarray(xy, dtype=np.float64)
    tri = cgal._delaunay_2(xy)
    fast = cgal._triangles_of(tri, xy)
    assert fast.dtype == np.int64 and fast.ndim == 2 and fast.shape[1] == 3
    if tri.dimension() < 2:
        assert fast.shape == (0, 3)
        return fast
    assert as_sorted(fast) == slow_cells(tri, xy, 3)
    assert all(len(set(map(tuple, xy[t].tolist()))) == 3 for t in fast)
    assert set(fast.ravel().tolist()) == set(first_rows(xy).values())
    edges = {tuple(sorted(e)) for t in fast.tolist() for e in itertools.combinations(t, 2)}
    assert len(first_rows(xy)) - len(edges) + len(fast) == 1  # Euler for a disk
    # Counter-clockwise (exact here: small integer-valued or well-spread floats).
    a, b, c = xy[fast[:, 0]], xy[fast[:, 1]], xy[fast[:, 2]]
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    assert (det > 0).all()
    return fast


# ---------------------------------------------------------------------------
# 3D Delaunay mapping
# ---------------------------------------------------------------------------


@settings(max_examples=40)
@given(st.integers(0, 60), st.integers(0, 2**32 - 1))
def test_tetrahedra_random_match_slow_route(n, seed):
    rng = np.random.default_rng(seed)
    check_tetrahedra(rng.random((n, 3)) * rng.choice([1e-6, 1.0, 1e9]))


@settings(max_examples=25)
@given(st.integers(2, 9), st.integers(2, 9), st.integers(0, 2**32 - 1))
def test_tetrahedra_grid_tiny_heights(a, b, seed):
    rng = np.random.default_rng(seed)
    g = np.array([(i, j) for i in range(a) for j in range(b)], dtype=np.float64)
    z = 1e-12 * rng.random(len(g))
    tets = check_tetrahedra(np.column_stack([g, z]))
    assert len(tets) > 0


@settings(max_examples=25)
@given(st.integers(4, 30), st.integers(0, 2**32 - 1))
def test_tetrahedra_duplicate_rows(n, seed):
    """Rows equal as doubles: CGAL merges them; indices point at the first such row."""
    rng = np.random.default_rng(seed)
    base = rng.integers(0, 5, size=(n, 3)).astype(np.float64)
    xyz = base[rng.integers(0, n, size=2 * n)]
    tets = check_tetrahedra(xyz)
    firsts = set(first_rows(xyz).values())
    assert set(tets.ravel().tolist()) <= firsts


def test_tetrahedra_negative_zero_merged():
    xyz = np.array([[0.0, 0, 0], [-0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]])
    tets = check_tetrahedra(xyz)
    assert 1 not in tets


@pytest.mark.parametrize(
    "xyz",
    [
        np.zeros((0, 3)),
        np.array([[0.0, 0, 0]]),
        np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]),
        np.array([[0.0, 0, 0]] * 7),
        np.array([[i, 2 * i, -i] for i in range(10)], dtype=float),  # collinear
        np.array([[i, j, 0] for i in range(5) for j in range(5)], dtype=float),  # z = 0
        np.array([[i, j, i + 2 * j] for i in range(5) for j in range(5)], dtype=float),  # tilted
        np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.0, 0, 0]]),  # coplanar + dup
    ],
)
def test_tetrahedra_degenerate_give_none(xyz):
    assert check_tetrahedra(xyz).shape == (0, 4)
    assert cgal.delaunay_tetrahedra(xyz).shape == (0, 4)


def test_tetrahedra_cospherical():
    pts = {(5, 0, 0)}
    for p in itertools.permutations((0, 3, 4)):
        pts.add(p)
    pts = {
        tuple(s * c for s, c in zip(signs, p, strict=True))
        for p in pts | set(itertools.permutations((5, 0, 0)))
        for signs in itertools.product((1, -1), repeat=3)
    }
    xyz = np.array(sorted(pts), dtype=float)
    assert len(xyz) == 30
    assert len(check_tetrahedra(xyz)) > 0
    assert len(check_tetrahedra(np.vstack([xyz, [[0.0, 0, 0]]]))) > 0


def test_tetrahedra_public_api_and_volume():
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(7)
    xyz = rng.random((300, 3))
    tets = cgal.delaunay_tetrahedra(xyz)
    p = xyz[tets]
    vol = np.einsum("ij,ij->i", p[:, 1] - p[:, 0], np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]))
    assert (vol > 0).all()  # CGAL cells are positively oriented
    assert np.isclose(vol.sum() / 6, ConvexHull(xyz).volume)


@pytest.mark.parametrize("bad", [np.zeros((3, 2)), np.array([[0.0, 0, np.nan]] * 5)])
def test_tetrahedra_bad_input(bad):
    with pytest.raises(InputError):
        cgal.delaunay_tetrahedra(bad)


def test_mapping_detects_mismatch():
    coords = np.array([[0.0, 0], [1, 0], [0, 1]])
    with pytest.raises(ValueError):
        vertex_rows.rows_of_vertices(np.array([[0.0, 0], [1, 0], [0, 2]]), coords)


@settings(max_examples=25, deadline=None)
@given(st.integers(4, 300), st.integers(0, 2**32 - 1), st.sampled_from(["spread", "grid", "line"]))
def test_row_index_matches_the_sort_route(n, seed, shape):
    """RowIndex (one binary search per vertex) maps CGAL's vertices to the same
    rows as the sorting route, and delaunay_tetrahedra gives the same cells."""
    rng = np.random.default_rng(seed)
    if shape == "spread":
        xy = rng.choice(2**29, size=(n, 2), replace=False).astype(np.float64) - 2**28
    elif shape == "grid":
        k = int(np.ceil(np.sqrt(n)))
        xy = np.array([(i, j) for i in range(k) for j in range(k)], dtype=np.float64)[:n]
    else:
        xy = np.column_stack([np.arange(n), 3 * np.arange(n) + 1]).astype(np.float64)
    index = vertex_rows.RowIndex(xy)
    assert index.ok
    xyz = np.column_stack([xy, rng.random(len(xy))])
    tri = cgal._delaunay_3(xyz)
    if tri.dimension() == 3:
        lines, _ = tdsfile.parse_tds3_file(cgal._write_and_read(tri), 3)
        verts = lines.floats()
        xy_int = lines.int_xy()  # the fast exact read of x and y
        assert xy_int is not None and xy_int.dtype == np.int64
        assert [[int(v) for v in r] for r in verts[:, :2]] == xy_int.tolist()
        assert np.array_equal(index.rows_of(xy_int), vertex_rows.rows_of_vertices(verts, xyz))
    fast = cgal.delaunay_tetrahedra(xyz, index=index)
    assert np.array_equal(fast, cgal._tetrahedra_of(tri, xyz)) or as_sorted(fast) == as_sorted(
        cgal.delaunay_tetrahedra(xyz)
    )


@pytest.mark.parametrize(
    "xy, exact",
    [
        ([[0, 0], [3, -7], [-(2**29), 5], [12, 2**29], [-1, -1]], True),
        ([[-0.0, 0.0], [1, 0], [0, 1], [1, 1], [5, 3]], True),
        ([[0.5, 0], [1, 0], [0, 1], [1, 1], [5, 3]], False),  # not an integer
        ([[1e10, 0], [1, 0], [0, 1], [1, 1], [5, 3]], False),  # 11 digits
        ([[1e17, 0], [1, 0], [0, 1], [1, 1], [5, 3]], False),  # printed as 1e+17
    ],
)
def test_int_xy_reads_integer_coordinates_exactly_or_declines(xy, exact):
    """_VertexLines.int_xy equals the float parse on integer coordinates and
    returns None on anything it cannot read as plain digits."""
    xyz = np.column_stack([np.array(xy, dtype=np.float64), [0.1, 0.7, 0.3, 0.9, 0.2]])
    tri = cgal._delaunay_3(xyz)
    lines, _ = tdsfile.parse_tds3_file(cgal._write_and_read(tri), 3)
    got = lines.int_xy()
    if exact:
        assert got is not None
        assert sorted(got.tolist()) == sorted([[int(a), int(b)] for a, b in xy])
    else:
        assert got is None
    assert sorted(map(tuple, lines.floats().tolist())) == sorted(map(tuple, xyz.tolist()))


def test_row_index_refuses_what_it_cannot_key_exactly():
    assert not vertex_rows.RowIndex(np.array([[0.5, 0.0], [1.0, 2.0]])).ok  # not integers
    assert not vertex_rows.RowIndex(np.array([[0.0, 0.0], [2.0**30, 1.0]])).ok  # too large
    assert not vertex_rows.RowIndex(np.array([[1.0, 2.0], [3.0, 4.0], [1.0, 2.0]])).ok  # duplicate
    assert not vertex_rows.RowIndex(np.array([[np.nan, 0.0]])).ok
    index = vertex_rows.RowIndex(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))
    xy = np.array([[0, 0], [1, 0], [0, 1]])
    assert index.rows_of(xy[[2, 0, 1]]).tolist() == [2, 0, 1]
    for bad in (xy[[2, 0]], xy[[2, 2, 1]], xy + [1, 0], xy - [2**30, 0]):
        with pytest.raises(ValueError):
            index.rows_of(bad)
    # a refused match falls back to the sorting route: same tetrahedra
    pts = np.random.default_rng(1).integers(0, 50, (60, 2)).astype(np.float64)
    pts = np.unique(pts, axis=0)
    lifted = np.column_stack([pts, np.random.default_rng(2).random(len(pts))])
    wrong = vertex_rows.RowIndex(pts[::-1][: len(pts) - 1])  # one row short: never matches
    assert as_sorted(cgal.delaunay_tetrahedra(lifted, index=wrong)) == as_sorted(
        cgal.delaunay_tetrahedra(lifted)
    )


def _corrupt_vertex_section(data: bytes, how: str) -> bytes:
    """``data`` (a Triangulation_3 file) with its second vertex line damaged."""
    a = data.index(b"\n", data.index(b"\n", data.index(b"\n") + 1) + 1) + 1  # line 2 starts
    b = data.index(b"\n", a)
    line = data[a:b]
    bad = {
        "double space": line.replace(b" ", b"  ", 1),
        "tab": line.replace(b" ", b"\t", 1),
        "crlf": line + b"\r",
        "empty line": line + b"\n",
        "leading space": b" " + line,
    }[how]
    return data[:a] + bad + data[b:]


@pytest.mark.parametrize("how", ["double space", "tab", "crlf", "empty line", "leading space"])
def test_malformed_vertex_lines_raise_and_the_slow_route_answers(how, monkeypatch):
    """The parser refuses any vertex layout but CGAL's "x y z\n" (or a
    truncated file); delaunay_tetrahedra then answers by the slow route."""
    rng = np.random.default_rng(4)
    xy = rng.choice(1000, size=(40, 2), replace=False).astype(np.float64)
    xyz = np.column_stack([xy, rng.random(40)])
    good = cgal._write_and_read(cgal._delaunay_3(xyz))
    tdsfile.parse_tds3_file(good, 3)  # the unharmed file parses
    for bad in (_corrupt_vertex_section(good, how), good[: len(good) // 8]):
        with pytest.raises(ValueError):
            tdsfile.parse_tds3_file(bad, 3)
    expected = as_sorted(cgal.delaunay_tetrahedra(xyz, index=vertex_rows.RowIndex(xy)))
    monkeypatch.setattr(
        cgal, "_write_and_read", lambda tri, needed=None: _corrupt_vertex_section(good, how)
    )
    with pytest.warns(PerformanceWarning):
        assert as_sorted(cgal.delaunay_tetrahedra(xyz, index=vertex_rows.RowIndex(xy))) == expected


def test_long_vertex_lines_are_found_by_the_second_scan():
    """Lines longer than the first guess (11-character coordinates, 22-character
    heights) are located by the scan that allows the longest %.17g numbers."""
    rng = np.random.default_rng(6)
    xy = -(2**29) - rng.choice(2**29, size=(50, 2), replace=False).astype(np.float64)
    xyz = np.column_stack([xy, 1e-5 + 1e-6 * rng.random(50)])
    data = cgal._write_and_read(cgal._delaunay_3(xyz))
    lines, _ = tdsfile.parse_tds3_file(data, 3)
    assert lines.stop - lines.start > 50 * (12 * 3 + 8)  # beyond the first guess
    assert lines.int_xy().tolist() == lines.floats()[:, :2].astype(np.int64).tolist()
    assert sorted(map(tuple, lines.floats().tolist())) == sorted(map(tuple, xyz.tolist()))


def _first_neighbour_end(data: bytes) -> int:
    """Offset just past the first neighbour index of a whole Triangulation_3
    file, found by splitting it into lines (independent of the parser)."""
    lines = data.split(b"\n")
    n = int(lines[1])
    m = int(lines[2 + n])
    return len(b"\n".join(lines[: 3 + n + m])) + 1 + len(lines[3 + n + m].split(b" ")[0])


_coordinates = st.sampled_from(["small ints", "negative 2**29", "tiny", "huge", "mixed signs"])


@settings(max_examples=30, deadline=None)
@given(st.integers(5, 80), _coordinates, st.integers(0, 2**32 - 1))
def test_capped_write_keeps_all_the_parser_reads(n, kind, seed):
    """The bound of _tds3_prefix covers the part the parser reads (checked on
    the whole file, split independently), the capped file is a prefix of the
    whole one that parses to the same vertices and cells, and the process's
    file-size limit is back as it was."""
    rng = np.random.default_rng(seed)
    xy = {
        "small ints": lambda: rng.choice(400, size=(n, 2), replace=False).astype(np.float64),
        "negative 2**29": lambda: -(2.0**29) - rng.choice(2**29, size=(n, 2), replace=False),
        "tiny": lambda: rng.random((n, 2)) * 1e-300,
        "huge": lambda: -rng.random((n, 2)) * 1e300,
        "mixed signs": lambda: rng.standard_normal((n, 2)) * 1e-7,
    }[kind]()
    xyz = np.column_stack([xy, rng.random(n) * 10.0 ** rng.integers(-300, 300)])
    tri = cgal._delaunay_3(xyz)
    whole = cgal._write_and_read(tri)
    bound = cgal._tds3_prefix(tri)
    assert bound >= _first_neighbour_end(whole)
    limit = resource.getrlimit(resource.RLIMIT_FSIZE)
    previous = allow_capped_writes()  # as in the package's own processes
    try:
        capped = cgal._write_and_read(tri, bound)
    finally:
        allow_capped_writes(previous)
    assert resource.getrlimit(resource.RLIMIT_FSIZE) == limit
    assert whole.startswith(capped) and len(capped) >= _first_neighbour_end(whole)
    lines, cells = tdsfile.parse_tds3_file(capped, 3)
    whole_lines, whole_cells = tdsfile.parse_tds3_file(whole, 3)
    assert np.array_equal(cells, whole_cells)
    assert np.array_equal(lines.floats(), whole_lines.floats())


@pytest.fixture
def capped_writes():
    """This test process allows capped writes (as the package's own processes do)."""
    previous = allow_capped_writes()
    yield
    allow_capped_writes(previous)


def test_capped_write_stops_early_only_when_no_other_thread_runs(capped_writes, monkeypatch):
    """Where allowed, at 3,000 points the cap drops the tail of the file (the
    one-line-a-cell part after the neighbours); with a second Python thread
    alive nothing is capped, since the limit is process-wide: the named pipe
    then gives the same prefix, and without the pipe the whole file is read."""
    rng = np.random.default_rng(8)
    xy = rng.choice(10**6, size=(3000, 2), replace=False).astype(np.float64)
    tri = cgal._delaunay_3(np.column_stack([xy, rng.random(3000)]))
    whole = cgal._write_and_read(tri)
    bound = cgal._tds3_prefix(tri)
    assert bound < len(whole) - tri.number_of_cells()
    assert cgal._write_and_read(tri, bound) == whole[:bound]  # capped, or the pipe
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        assert not can_cap(bound)
        assert cgal._write_and_read(tri, bound) == whole[:bound]  # the pipe
        monkeypatch.setattr(cgal, "read_prefix", lambda *args: None)
        assert cgal._write_and_read(tri, bound) == whole  # the plain file
    finally:
        release.set()
        other.join()


def _uniform_lift(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    xy = rng.choice(10**6, size=(n, 2), replace=False).astype(np.float64)
    return np.column_stack([xy, rng.random(n)])


def test_the_callers_file_size_limit_is_never_touched(monkeypatch):
    """By default (a library in someone else's process) no lifting, serial or
    through candidates, calls setrlimit; the prefix comes through the pipe."""
    calls = []
    monkeypatch.setattr(resource, "setrlimit", lambda *args: calls.append(args))
    limit = resource.getrlimit(resource.RLIMIT_FSIZE)
    xyz = _uniform_lift(3000, 3)
    tri = cgal._delaunay_3(xyz)
    bound = cgal._tds3_prefix(tri)
    assert cgal._write_and_read(tri, bound) == cgal._write_and_read(tri)[:bound]
    cgal.delaunay_tetrahedra(xyz)
    from exactquads.quads.tetra import tetra_candidates

    tetra_candidates(xyz[:200, :2].astype(np.int64), iterations=2, seed=0)
    assert calls == [] and resource.getrlimit(resource.RLIMIT_FSIZE) == limit


def test_capped_writes_in_owned_workers_give_the_same_candidates():
    """A pool whose workers allow capped writes (the CLI's) gives the serial
    result; this process's limit and setting stay as they were."""
    from concurrent.futures import ProcessPoolExecutor

    from exactquads.quads.tetra import tetra_candidates

    points = _uniform_lift(2000, 5)[:, :2].astype(np.int64)
    limit = resource.getrlimit(resource.RLIMIT_FSIZE)
    serial = tetra_candidates(points, iterations=3, seed=1)
    with ProcessPoolExecutor(2, initializer=allow_capped_writes) as pool:
        parallel = tetra_candidates(points, iterations=3, seed=1, executor=pool)
        assert all(pool.map(allow_capped_writes, [True, True]))  # they were on
    assert np.array_equal(serial.quads, parallel.quads)
    assert np.array_equal(serial.first_iteration, parallel.first_iteration)
    assert resource.getrlimit(resource.RLIMIT_FSIZE) == limit
    assert allow_capped_writes(False) is False  # still off here


def test_an_unreadable_file_is_a_visible_slow_route(monkeypatch):
    """A file cut short (a full RAM disk) gives the same tetrahedra by cell
    iteration, with a PerformanceWarning and slow_reads in the statistics."""
    from exactquads.quads.tetra import tetra_candidates

    xyz = _uniform_lift(300, 7)
    points = xyz[:, :2].astype(np.int64)
    expected = as_sorted(cgal.delaunay_tetrahedra(xyz))
    fast = tetra_candidates(points, iterations=2, seed=4)
    assert fast.stats["totals"]["slow_reads"] == 0
    real = cgal._write_and_read
    monkeypatch.setattr(cgal, "_write_and_read", lambda tri, needed=None: real(tri)[:1000])
    with pytest.warns(PerformanceWarning, match="iterating CGAL's cells"):
        assert as_sorted(cgal.delaunay_tetrahedra(xyz)) == expected
    with pytest.warns(PerformanceWarning, match="2 triangulation"):
        slow = tetra_candidates(points, iterations=2, seed=4)
    assert [row["slow_reads"] for row in slow.per_iteration] == [1, 1]
    assert np.array_equal(slow.quads, fast.quads)
    with pytest.warns(PerformanceWarning, match="delaunay_triangles_2d"):
        cgal.delaunay_triangles_2d(xyz[:, :2])


@pytest.mark.parametrize("text", [b"", b"1 2", b"1 2 ", b"1 2\n"])
def test_parse_numbers_refuses_short_input(text):
    """Three numbers asked of fewer: ValueError, never made-up values."""
    with pytest.raises(ValueError):
        tdsfile._parse_numbers(text, 0, 3, np.int64)
    assert tdsfile._parse_numbers(b"7 1 2 3 4", 1, 3, np.int64).tolist() == [1, 2, 3]


def test_cells_cut_short_raise():
    """A file that ends inside or right after the last cell's indices (no
    neighbour index after them) is refused, never read as shorter numbers."""
    rng = np.random.default_rng(9)
    xyz = np.column_stack([rng.choice(500, size=(30, 2), replace=False), rng.random(30)])
    whole = cgal._write_and_read(cgal._delaunay_3(xyz.astype(np.float64)))
    end = _first_neighbour_end(whole)
    first = len(whole[:end].rsplit(b"\n", 1)[1])  # the first neighbour index's digits
    for cut in (end - first - 1, end - first - 2):  # after the last cell; inside its last index
        with pytest.raises(ValueError):
            tdsfile.parse_tds3_file(whole[:cut], 3)
    tdsfile.parse_tds3_file(whole[:end], 3)


# ---------------------------------------------------------------------------
# 2D Delaunay mapping
# ---------------------------------------------------------------------------


@settings(max_examples=40)
@given(st.integers(0, 80), st.integers(0, 2**32 - 1))
def test_triangles_random_match_slow_route(n, seed):
    rng = np.random.default_rng(seed)
    check_triangles(rng.random((n, 2)))


@settings(max_examples=25)
@given(st.integers(1, 10), st.integers(1, 10), st.integers(0, 2**32 - 1))
def test_triangles_grid_with_duplicates(a, b, seed):
    rng = np.random.default_rng(seed)
    g = np.array([(i, j) for i in range(a) for j in range(b)], dtype=np.float64)
    xy = g[rng.permutation(np.r_[np.arange(len(g)), rng.integers(0, len(g), 5)])]
    tris = check_triangles(xy)
    assert len(tris) == (0 if min(a, b) == 1 else 2 * (a - 1) * (b - 1))
    assert len(cgal.delaunay_triangles_2d(xy)) == len(tris)


@pytest.mark.parametrize(
    "xy",
    [np.zeros((0, 2)), np.array([[1.0, 2]]), np.array([[0.0, 0]] * 4), np.c_[range(6), range(6)]],
)
def test_triangles_degenerate(xy):
    assert cgal.delaunay_triangles_2d(np.asarray(xy, dtype=float)).shape == (0, 3)


# ---------------------------------------------------------------------------
# Closest pair
# ---------------------------------------------------------------------------


def brute_closest(pts: list[tuple[int, int]]) -> int:
    return min((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 for a, b in itertools.combinations(pts, 2))


def to_array(pts: list[tuple[int, int]]) -> np.ndarray:
    if all(-(2**63) <= v < 2**63 for p in pts for v in p):
        return np.array(pts, dtype=np.int64).reshape(-1, 2)
    a = np.empty((len(pts), 2), dtype=object)
    for i, (x, y) in enumerate(pts):
        a[i, 0], a[i, 1] = x, y
    return a


coord = st.one_of(
    st.integers(-20, 20),
    st.integers(-(2**40), 2**40),
    st.integers(-(2**70), 2**70),
    st.integers(-(2**600), 2**600),
)


@settings(max_examples=150)
@given(st.lists(st.tuples(coord, coord), min_size=2, max_size=60, unique=True))
def test_closest_pair_random(pts):
    assert closest_pair.closest_pair_squared(to_array(pts)) == brute_closest(pts)


@settings(max_examples=100)
@given(
    st.lists(st.tuples(st.integers(-50, 50), st.integers(-50, 50)), min_size=2, max_size=60),
    st.sampled_from([0, 2**62, 2**63 + 12345, -(2**80), 3**200]),
    st.sampled_from([1, 7, 2**40, 2**70]),
)
def test_closest_pair_offset_and_scale(pts, offset, scale):
    """Huge offsets with small spread (sweep fallback), huge scales (float path)."""
    pts = [(offset + scale * x, offset - scale * y) for x, y in pts]
    assert closest_pair.closest_pair_squared(to_array(pts)) == brute_closest(pts)


@settings(max_examples=60)
@given(st.lists(st.tuples(coord, coord), min_size=2, max_size=60, unique=True))
def test_closest_pair_sweep_directly(pts):
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    assert closest_pair._closest_pair_squared_sweep(xs, ys) == brute_closest(pts)


@pytest.mark.parametrize("k", [2, 3, 10, 40])
def test_closest_pair_grids(k):
    for s in (1, 3, 2**35, 2**66 + 1):
        pts = [(s * i, s * j) for i in range(k) for j in range(k)]
        assert closest_pair.closest_pair_squared(to_array(pts)) == s * s
    pts = [(i, 0) for i in range(k)] + [(0, 10**30)]
    assert closest_pair.closest_pair_squared(to_array(pts)) == 1


def test_closest_pair_duplicates_and_errors():
    assert closest_pair.closest_pair_squared(np.array([[1, 2], [5, 5], [1, 2]])) == 0
    assert closest_pair.closest_pair_squared(to_array([(2**70, 1), (2**70, 1), (0, 0)])) == 0
    assert closest_pair.closest_pair_distance(np.array([[0, 0], [3, 4]])) == 5.0
    with pytest.raises(InputError):
        closest_pair.closest_pair_squared(np.array([[1, 2]]))
    with pytest.raises(InputError):
        closest_pair.closest_pair_squared(np.array([[0.5, 1.0], [2.0, 3.0]]))
    with pytest.raises(InputError):
        closest_pair.closest_pair_squared(np.array([[1, 2, 3], [4, 5, 6]]))


def test_closest_pair_larger_uniform():
    rng = np.random.default_rng(3)
    xy = np.unique(rng.integers(0, 10**5, size=(3000, 2)), axis=0)
    d = closest_pair.closest_pair_squared(xy)
    from scipy.spatial.distance import pdist

    assert d == int(pdist(xy, "sqeuclidean").min())  # exact here: values < 2**53
    assert closest_pair._closest_pair_squared_sweep(xy[:, 0].tolist(), xy[:, 1].tolist()) == d


# ---------------------------------------------------------------------------
# Heights
# ---------------------------------------------------------------------------


@settings(max_examples=50)
@given(
    st.integers(0, 500),
    st.floats(min_value=1e-300, max_value=1e300),
    st.sampled_from([0.25, 1.0, 4.0]),
    st.integers(0, 2**32 - 1),
)
def test_heights_open_interval(n, c, scale, seed):
    h = lifting.random_heights(n, c, np.random.default_rng(seed), scale=scale)
    assert h.dtype == np.float64 and h.shape == (n,)
    assert ((h > 0) & (h < c * scale)).all()
    again = lifting.random_heights(n, c, np.random.default_rng(seed), scale=scale)
    assert np.array_equal(h, again)


class _Stuck:
    """A generator stand-in whose first draws hit the closed end 0."""

    def __init__(self) -> None:
        self.calls = 0

    def random(self, n: int) -> np.ndarray:
        self.calls += 1
        return np.zeros(n) if self.calls == 1 else np.full(n, 0.5)


def test_heights_redraw_end_points():
    h = lifting.random_heights(5, 2.0, _Stuck())
    assert (h == 1.0).all()
    tiny = lifting.random_heights(1000, 2 * np.nextafter(0.0, 1.0), np.random.default_rng(0))
    assert ((tiny > 0) & (tiny < 2 * np.nextafter(0.0, 1.0))).all()


@pytest.mark.parametrize("c", [0.0, -1.0, float("inf"), float("nan"), 5e-324])
def test_heights_empty_interval(c):
    with pytest.raises(InputError):
        lifting.random_heights(3, c, np.random.default_rng(0))


def test_slow_fallback_matches_fast_route():
    rng = np.random.default_rng(11)
    xyz = rng.integers(0, 4, size=(40, 3)).astype(np.float64)  # with duplicate rows
    tri = cgal._delaunay_3(xyz)
    slow = cgal._extract_by_iteration(tri, tri.finite_cells(), 4, xyz)
    assert as_sorted(slow) == as_sorted(cgal._tetrahedra_of(tri, xyz))
    xy = rng.random((40, 2))
    tri2 = cgal._delaunay_2(xy)
    slow2 = cgal._extract_by_iteration(tri2, tri2.finite_faces(), 3, xy)
    assert as_sorted(slow2) == as_sorted(cgal._triangles_of(tri2, xy))


def test_triangles_of_reads_constrained_triangulation():
    from CGAL.CGAL_Kernel import Point_2
    from CGAL.CGAL_Triangulation_2 import Constrained_Delaunay_triangulation_2

    xy = np.random.default_rng(5).random((60, 2))
    pts = [Point_2(x, y) for x, y in xy.tolist()]
    tri = Constrained_Delaunay_triangulation_2()
    tri.insert(pts)
    tri.insert_constraint(pts[0], pts[1])
    assert as_sorted(cgal._triangles_of(tri, xy)) == slow_cells(tri, xy, 3)
