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
    assert np.all(xy >= 0) and np.all(xy < 2.0**53) and np.all(xy == np.floor(xy))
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
    assert float_image(as_point_set(far)).kind == "scaled"
    unit_apart = [(2**60, 2**60), (2**60 + 1, 2**60), (2**60, 2**60 + 1), (0, 0)]
    assert float_image(as_point_set(unit_apart)).kind == "ranks"
    for points in (far, unit_apart):
        _check(points)


def test_decimals_far_below_the_float_range() -> None:
    points = [("0", "0"), ("1e-400", "0"), ("4", "0"), ("4", "4"), ("0", "4")]
    _check(points)
    assert float_image(as_point_set(points)).kind == "ranks"
