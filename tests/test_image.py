"""geometry.image: the float64 image CGAL sees is injective, integral below 2**53,
order-preserving on each axis, and the true points whenever they fit."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from exactquads.geometry.image import float_image
from exactquads.geometry.points import as_point_set

coordinate = st.one_of(
    st.integers(0, 2**20),
    st.integers(2**53 - 4, 2**53 + 4),
    st.integers(2**60, 2**60 + 8),
    st.integers(0, 2**700),
)
point_lists = st.lists(st.tuples(coordinate, coordinate), min_size=1, max_size=30)


def _check(points) -> None:
    ps = as_point_set(points)
    image = float_image(ps)
    xy = image.coordinates
    assert xy.shape == (ps.n, 2) and xy.dtype == np.float64
    assert np.all(xy >= 0) and np.all(np.isfinite(xy)) and np.all(xy == np.floor(xy))
    assert image.kind == "rounded" or np.all(xy < 2.0**53)
    assert len(np.unique(xy, axis=0)) == ps.n  # distinct points stay distinct
    exact = [(int(x), int(y)) for x, y in ps.ints.tolist()]
    if image.exact:
        assert [(int(x), int(y)) for x, y in xy.tolist()] == exact
    assert image.exact == ps.float_exact
    for axis in (0, 1):  # an image never reverses the order along an axis
        values = [p[axis] for p in exact]
        order = sorted(range(ps.n), key=values.__getitem__)
        mapped = xy[order, axis]
        assert np.all(np.diff(mapped) >= 0)
        if image.kind == "ranks":  # strictly increasing where the values are
            assert all(
                (mapped[i + 1] > mapped[i]) == (values[order[i + 1]] > values[order[i]])
                for i in range(ps.n - 1)
            )


@given(point_lists)
def test_images_are_injective_integral_and_monotone(points) -> None:
    _check(points)


def test_each_kind_is_reached() -> None:
    assert float_image(as_point_set([(0, 0), (3, 1), (1, 5)])).kind == "exact"
    far = [(0, 0), (2**70, 0), (0, 2**70), (2**70, 2**70 + 1)]
    assert float_image(as_point_set(far)).kind == "rounded"
    beyond = [(0, 0), (2**1100, 0), (0, 2**1100), (2**1100, 2**1100 + 1)]
    assert float_image(as_point_set(beyond)).kind == "scaled"
    unit_apart = [(2**60, 2**60), (2**60 + 1, 2**60), (2**60, 2**60 + 1), (0, 0)]
    assert float_image(as_point_set(unit_apart)).kind == "ranks"
    for points in (far, beyond, unit_apart):
        _check(points)


def test_decimals_far_below_the_float_range() -> None:
    points = [("0", "0"), ("1e-400", "0"), ("4", "0"), ("4", "4"), ("0", "4")]
    _check(points)
    assert float_image(as_point_set(points)).kind == "ranks"


# ------------------------------------------------------- through the methods


def test_any_magnitude_is_quadrangulated_and_certified() -> None:
    from exactquads import certify, quadrangulate

    cases = [
        [("0", "0"), ("1e-400", "0"), ("4", "0"), ("4", "4"), ("0", "4"), ("2", "1e-400"), (1, 3)],
        [(10**400 + 7 * i, 3 * j) for i in range(3) for j in range(3)] + [(0, 10**401)],
        [(2**600 + i, j) for i in range(4) for j in range(4)] + [(0, 2**601)],
    ]
    for points in cases:
        assert float_image(as_point_set(points)).kind != "exact"
        result = quadrangulate(points, iterations=4, seed=1)
        assert len(result.quads) > 0 and certify(points, result.quads).valid


def test_pairing_on_a_stand_in_claims_no_optimum() -> None:
    from exactquads import certify, pair_triangles
    from exactquads.certificate import hull_boundary_count

    # one unit apart at 2**60: every 53-bit image merges points, the rank image does not
    points = [(2**60 + i, 2**60 + j) for i in range(3) for j in range(3)]
    points += [(0, 0), (2**61, 0), (0, 2**61)]
    result = pair_triangles(points)
    assert result.stats["image"] == "ranks"
    h = hull_boundary_count(points)
    assert result.stats["triangles"] == 2 * 12 - h - 2  # all 12 points triangulated
    assert len(result.quads) > 0 and certify(points, result.quads).valid
    # optimal over its pairs only if CGAL's triangles triangulate S, checked independently
    none = np.zeros((0, 4), dtype=np.int64)
    tiles = certify(points, none, triangles=result.points.original[_triangles(points)]).mesh_valid
    assert (result.status == "optimal") == tiles
    exact = pair_triangles([(i, j) for i in range(3) for j in range(3)])
    assert exact.stats["image"] == "exact" and exact.status == "optimal"


def _triangles(points):
    from exactquads.quads.pairs import pairing_candidates

    return pairing_candidates(points).triangles


def test_pairing_on_a_stand_in_that_is_no_triangulation_claims_nothing() -> None:
    from exactquads import certify, pair_triangles

    far = 2**60
    points = [(far + 1, far + 3), (far, far + 1), (far, far + 2), (0, 0), (2 * far, 3)]
    points.append((5, 2 * far))
    none = np.zeros((0, 4), dtype=np.int64)
    ps = as_point_set(points)
    assert not certify(points, none, triangles=ps.original[_triangles(points)]).mesh_valid
    result = pair_triangles(points)
    assert result.status == "feasible" and result.certified
    assert certify(points, result.quads).valid
