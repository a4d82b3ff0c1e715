"""Mesh completion, the CGAL constrained triangulation wrapper, and mesh files.

The completed meshes are checked by an oracle written here from scratch
(exact integer shoelace areas, a monotone-chain hull, separating-axis
disjointness, brute-force emptiness), not by the package's certify alone.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads.errors import CertificationError, InputError
from exactquads.geometry.points import as_point_set
from exactquads.io.meshfile import MESH_FORMATS, file_coordinates, read_mesh, write_mesh
from exactquads.mesh import Mesh, complete_mesh
from exactquads.quads.cgal import constrained_triangles
from exactquads.testing.strategies import lattice_circle, point_sets

# ------------------------------------------------------------------ the oracle


def _cross(o, a, b) -> int:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _area2(polygon) -> int:
    return sum(
        p[0] * q[1] - q[0] * p[1] for p, q in zip(polygon, polygon[1:] + polygon[:1], strict=True)
    )


def _hull_area2(points) -> int:
    """Doubled hull area by Andrew's monotone chain (exact ints)."""
    pts = sorted(set(points))
    if len(pts) < 3:
        return 0
    lower: list = []
    upper: list = []
    for p in pts:
        while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return _area2(lower[:-1] + upper[:-1])


def _separated(first, second) -> bool:
    """Interiors of two CCW convex polygons are disjoint iff an edge line of one
    has the other entirely on its closed outer side."""
    for polygon, other in ((first, second), (second, first)):
        for a, b in zip(polygon, polygon[1:] + polygon[:1], strict=True):
            if all(_cross(a, b, p) <= 0 for p in other):
                return True
    return False


def assert_valid_mesh(points, mesh: Mesh, *, pairwise: bool = True) -> None:
    """Exact, independent check that `mesh` is a conforming mesh of the hull."""
    ps = as_point_set(points)
    xy = ps.exact_ints()
    quads = ps.inverse[mesh.quads] if len(mesh.quads) else np.zeros((0, 4), int)
    tris = ps.inverse[mesh.triangles] if len(mesh.triangles) else np.zeros((0, 3), int)
    elements = [[xy[i] for i in row] for row in quads.tolist() + tris.tolist()]
    ids = [set(row) for row in quads.tolist() + tris.tolist()]
    # strictly convex and counter-clockwise, every turn
    for polygon in elements:
        k = len(polygon)
        assert all(
            _cross(polygon[i], polygon[(i + 1) % k], polygon[(i + 2) % k]) > 0 for i in range(k)
        ), polygon
    # areas sum to the hull's
    assert sum(_area2(p) for p in elements) == _hull_area2(xy)
    # every point is a vertex (or all points are collinear and there is nothing)
    used = set().union(*ids) if ids else set()
    if _hull_area2(xy) > 0:
        assert used == set(range(ps.n))
    if pairwise and len(elements) <= 150:
        for p, q in itertools.combinations(elements, 2):
            assert _separated(p, q), (p, q)
        # no point of S in a closed element except its own vertices
        for polygon, vertex_ids in zip(elements, ids, strict=True):
            k = len(polygon)
            for j, point in enumerate(xy):
                if j not in vertex_ids:
                    assert any(
                        _cross(polygon[i], polygon[(i + 1) % k], point) < 0 for i in range(k)
                    ), (polygon, point)
    # caller indices, canonical rows
    for rows in (mesh.quads, mesh.triangles):
        if len(rows):
            assert (rows[:, 0] == rows.min(axis=1)).all()
            assert rows.max() < ps.n_input


# ------------------------------------------------------------------- families


def _grid(k, l, step=(1, 1)):
    return [(step[0] * i, step[1] * j) for i in range(k) for j in range(l)]


rng = np.random.default_rng(7)
FAMILIES = {
    "grid": _grid(6, 5),
    "stretched grid": _grid(4, 7, (3, 1)),
    "grid plus collinear line": _grid(4, 4) + [(i, 1.5) for i in range(-2, 6)],
    "cocircular": list(lattice_circle(5525)),
    "cocircular plus centre": [*lattice_circle(1105), (0, 0)],
    "random": rng.integers(0, 1000, (60, 2)).tolist(),
    "duplicates": rng.integers(0, 8, (70, 2)).tolist(),
    "rationals": [
        ("1/3", "2/7"),
        ("5/3", "1/7"),
        ("4/3", "9/7"),
        ("0.1", "1"),
        ("2", "2/3"),
        ("1/9", "1/11"),
        ("7/5", "4/5"),
    ],
    "convex position": [
        (int(round(1000 * np.cos(t))), int(round(1000 * np.sin(t))))
        for t in np.linspace(0, 2 * np.pi, 23, endpoint=False)
    ],
    "two points on hull edges": [(0, 0), (4, 0), (4, 4), (0, 4), (2, 0), (0, 2), (1, 1), (3, 2)],
}


def _pairing_quads(points):
    """Some valid interior-disjoint quads to complete: the pairs of a first pass."""
    first = complete_mesh(points, [])
    return first.quads


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_completion_of_every_family_is_a_valid_mesh(name):
    points = FAMILIES[name]
    empty = complete_mesh(points, [], check=True)
    assert_valid_mesh(points, empty)
    quads = _pairing_quads(points)
    mesh = complete_mesh(points, quads[::2], check=True)
    assert_valid_mesh(points, mesh)
    # the given quads come first, untouched (as sets of points)
    given_sets = {frozenset(r) for r in quads[::2].tolist()}
    assert {frozenset(r) for r in mesh.quads[: len(quads[::2])].tolist()} == given_sets
    assert len(mesh.quads) == len(quads[::2]) + mesh.added_quads
    assert mesh.certificate().mesh_valid


def test_completion_with_quads_from_the_pipeline():
    pipeline = pytest.importorskip("exactquads.pipeline")
    points = np.random.default_rng(3).integers(0, 10**6, (200, 2))
    result = pipeline.untiled_quadrangulate(points, iterations=10, seed=2)
    mesh = complete_mesh(result)
    assert_valid_mesh(points, mesh, pairwise=False)
    assert mesh.certificate().mesh_valid
    assert len(mesh.quads) >= len(result.quads)


@settings(max_examples=40)
@given(point_sets(form="mixed"), st.booleans())
def test_completion_on_adversarial_inputs_is_valid_or_refused(points, with_quads):
    ps = as_point_set(points)
    try:
        quads = _pairing_quads(points)[::2] if with_quads else []
        mesh = complete_mesh(points, quads, check=True)
    except CertificationError:
        assert not ps.float_exact  # only rounding may make CGAL unusable
        return
    assert_valid_mesh(points, mesh, pairwise=ps.n <= 40)


def test_pairing_count_and_grid_is_fully_quadrangulated():
    grid = _grid(3, 3)
    mesh = complete_mesh(grid, [[0, 3, 4, 1]])  # (0,0) (1,0) (1,1) (0,1)
    assert mesh.added_quads == 3 and len(mesh.triangles) == 0
    without = complete_mesh(grid, [[0, 3, 4, 1]], pair=False)
    assert without.added_quads == 0 and len(without.triangles) == 6
    assert len(without.quads) == 1


def test_pairing_is_a_maximum_matching_on_a_fan():
    # convex polygon: CDT is some triangulation; a full quadrangulation of 8 hull
    # points has 3 quads (q = n - h/2 - 1 = 3), and pairing never exceeds that
    octagon = [(2, 0), (4, 0), (6, 2), (6, 4), (4, 6), (2, 6), (0, 4), (0, 2)]
    mesh = complete_mesh(octagon, [])
    assert 2 <= mesh.added_quads <= 3
    assert len(mesh.triangles) == 6 - 2 * mesh.added_quads
    assert_valid_mesh(octagon, mesh)


def test_duplicates_use_caller_indices():
    points = [(0, 0), (1, 0), (1, 1), (0, 0), (0, 1), (1, 1)]
    mesh = complete_mesh(points, [[4, 3, 1, 5]])  # repeats of 0 and 2 are fine
    assert mesh.quads.tolist() == [[0, 1, 2, 4]]
    assert len(mesh.triangles) == 0


def test_rounded_floats_are_meshed_exactly():
    # 2**60 and 2**60 + 1 are one double: CGAL would see 4 points; the exact fallback all 5
    points = [(0, 0), (2**60, 0), (2**60 + 1, 0), (0, 2**60), (2**59, 2**59 - 1)]
    assert not as_point_set(points).float_exact
    mesh = complete_mesh(points, [], pair=False)
    assert mesh.certificate().mesh_valid
    assert len(mesh.triangles) == 2 * 5 - 4 - 2  # h = 4: (2**60, 0) lies on a hull edge


def test_bad_quads_are_input_errors_or_refused():
    grid = _grid(3, 3)
    with pytest.raises(InputError):
        complete_mesh(grid, [[0, 1, 2, 3]])  # 0, 1, 2 collinear
    with pytest.raises(InputError):
        complete_mesh(grid, [[0, 1, 4]])
    with pytest.raises(InputError):
        complete_mesh(grid, [[0, 1, 4, 99]])
    with pytest.raises(CertificationError):
        complete_mesh(grid, [[0, 6, 8, 2]])  # convex but not empty
    with pytest.raises(CertificationError):
        complete_mesh(grid, [[0, 3, 4, 1], [0, 6, 7, 1]], check=True)  # overlapping


def test_collinear_and_tiny_inputs_give_empty_meshes():
    for points in ([(0, 0)], [(0, 0), (1, 1)], [(i, 2 * i) for i in range(6)]):
        mesh = complete_mesh(points, [])
        assert mesh.quads.shape == (0, 4) and mesh.triangles.shape == (0, 3)


# ----------------------------------------------------- constrained triangulation


def test_constrained_triangles_honours_constraints_and_indices():
    xy = np.array([[0, 0], [4, 0], [4, 4], [0, 4], [2, 1], [2, 3], [0, 0]], dtype=float)
    free = constrained_triangles(xy, np.zeros((0, 2)))
    forced = constrained_triangles(xy, np.array([[0, 2]]))
    for tris in (free, forced):
        assert tris.max() <= 5  # the repeated row 6 is reported as row 0
        assert set(tris.ravel().tolist()) == set(range(6))
        a, b, c = (xy[tris[:, k]] for k in range(3))
        area2 = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (
            c[:, 0] - a[:, 0]
        )
        assert (area2 > 0).all() and area2.sum() == 32
    edges = {frozenset(e) for t in forced.tolist() for e in itertools.combinations(t, 2)}
    assert frozenset((0, 2)) in edges
    with pytest.raises(CertificationError):
        constrained_triangles(xy, np.array([[0, 2], [1, 3]]))  # crossing constraints


# ------------------------------------------------------------------ mesh files


def _canonical(rows) -> set[tuple[int, ...]]:
    out = set()
    for row in np.asarray(rows).tolist():
        k = row.index(min(row))
        out.add(tuple(row[k:] + row[:k]))
    return out


@pytest.fixture(scope="module")
def sample_mesh():
    points = FAMILIES["grid plus collinear line"] + [(0, 0)]  # one duplicate too
    mesh = complete_mesh(points, [], pair=True)
    assert len(mesh.quads) and len(mesh.triangles)  # both cell kinds present
    return points, mesh


@pytest.mark.parametrize("suffix", MESH_FORMATS)
def test_round_trip_each_format(tmp_path, capfd, sample_mesh, suffix):
    points, mesh = sample_mesh
    path = tmp_path / f"mesh{suffix}"
    write_mesh(path, mesh)
    assert path.is_file() and path.stat().st_size > 0
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary left
    xy, quads, triangles = read_mesh(path)
    assert _canonical(quads) == _canonical(mesh.quads)
    assert _canonical(triangles) == _canonical(mesh.triangles)
    assert np.array_equal(xy, file_coordinates(mesh)[0])  # exactly what was written
    out, err = capfd.readouterr()
    assert out == "" and err == ""  # meshio was kept quiet


def test_unknown_suffixes_are_refused_with_the_list(tmp_path, sample_mesh):
    _, mesh = sample_mesh
    for name in ("mesh.stl", "mesh.off", "mesh", "mesh.xyz"):
        with pytest.raises(InputError, match=r"supported: \.vtk"):
            write_mesh(tmp_path / name, mesh)
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(InputError, match="no such file"):
        read_mesh(tmp_path / "missing.vtk")
    (tmp_path / "broken.vtu").write_text("not xml")
    with pytest.raises(InputError, match="cannot read"):
        read_mesh(tmp_path / "broken.vtu")


def test_mesh_summary_and_json_name_the_counts():
    grid = [(x, y) for y in range(3) for x in range(3)]
    mesh = complete_mesh(grid, [[0, 1, 4, 3]])
    data = mesh.to_json()
    assert (data["quads"], data["added_quads"], data["triangles"]) == (4, 3, 0)
    assert mesh.summary() == "mesh: 4 quads (3 added by pairing leftover triangles), 0 triangles"
