"""geometry.triangulation: an exact constrained triangulation of any magnitude, checked by
the certificate's mesh mode (independent) and by the triangle count of Euler's formula."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from exactquads import certify, complete_mesh, quadrangulate
from exactquads.certificate import hull_boundary_count
from exactquads.errors import InputError
from exactquads.geometry.points import as_point_set
from exactquads.geometry.triangulation import constrained_triangulation

OFFSETS = (0, 2**60, 10**18, 2**200)


@st.composite
def point_sets(draw):
    """Small sets with repeated coordinates (collinear runs, grids), far from the origin."""
    side = draw(st.integers(2, 9))
    n = draw(st.integers(3, 40))
    xy = draw(
        st.lists(st.tuples(st.integers(0, side), st.integers(0, side)), min_size=n, max_size=n)
    )
    offset = draw(st.sampled_from(OFFSETS))
    return [(offset + x, offset + 3 * y) for x, y in xy]


def _check(ps, edges, triangles) -> None:
    report = certify(ps, np.zeros((0, 4), dtype=np.int64), triangles=ps.original[triangles])
    assert report.mesh_valid, report.summary()
    h = hull_boundary_count(ps)
    assert len(triangles) == 2 * ps.n - h - 2  # every triangulation of S using all points
    sides = {
        tuple(sorted(e)) for t in triangles.tolist() for e in zip(t, t[1:] + t[:1], strict=True)
    }
    assert all(tuple(sorted(e)) in sides for e in np.asarray(edges).reshape(-1, 2).tolist())


@settings(max_examples=40)
@given(point_sets(), st.integers(0, 3))
def test_triangulates_the_hull_through_every_quad_side(points, seed) -> None:
    ps = as_point_set(points)
    assume(ps.n >= 4 and not _collinear(ps))
    quads = quadrangulate(ps, iterations=2, seed=seed).quads
    edges = ps.inverse[quads][:, [0, 1, 1, 2, 2, 3, 3, 0]].reshape(-1, 2)
    _check(ps, edges, constrained_triangulation(ps, edges))


def _collinear(ps) -> bool:
    (x0, y0), (x1, y1) = ps.exact_ints()[:2]
    return all((x1 - x0) * (y - y0) == (y1 - y0) * (x - x0) for x, y in ps.exact_ints())


def test_collinear_points_give_no_triangle() -> None:
    ps = as_point_set([(k, 2 * k) for k in range(6)])
    assert constrained_triangulation(ps, []).shape == (0, 3)


def test_a_constraint_through_a_point_is_refused() -> None:
    ps = as_point_set([(0, 0), (2, 0), (2, 2), (0, 2), (1, 1)])
    with pytest.raises(InputError, match="passes through"):
        constrained_triangulation(ps, [[0, 2]])


def test_mesh_completion_far_beyond_float_precision() -> None:
    # CGAL's image of a cluster at 1e18 is not the points: the exact fallback meshes it
    points = [(10**18 + i, 10**18 + j) for i in range(5) for j in range(5)]
    points += [(0, 0), (2 * 10**18, 0), (0, 2 * 10**18)]
    result = quadrangulate(points, iterations=5, seed=1)
    mesh = complete_mesh(result)
    assert mesh.certificate().mesh_valid
    assert len(mesh.quads) >= len(result.quads)
