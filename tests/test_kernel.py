"""The kernel's routes against Python-int and Fraction brute force.

Each route is exercised at its threshold (the largest coordinate bound the
kernel admits for a polynomial shape) and just past it, with factors drawn
at the extremes (+-(B - 1)), near them, tiny, and random: the evaluation in
the route's number type must equal the Python-int value, and past the
threshold the kernel must pick a wider route.  The thresholds are computed
here from the definition (integer roots), not taken from the kernel.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads.geometry import kernel
from exactquads.geometry.kernel import Route, route_for
from exactquads.geometry.points import as_point_set

LIMITS = {Route.FLOAT64: 2**53, Route.INT64: 2**63}
DTYPES = {Route.FLOAT64: np.float64, Route.INT64: np.int64}


def largest_bound(limit: int, terms: int, degree: int) -> int:
    """Largest B with terms * B**degree <= limit (integer root, then fixed up)."""
    b = int(round((limit / terms) ** (1.0 / degree)))
    while terms * b**degree > limit:
        b -= 1
    while terms * (b + 1) ** degree <= limit:
        b += 1
    return b


@st.composite
def factors(draw, bound: int, count: int) -> list[int]:
    """`count` integers of magnitude below `bound`: extremes, near them, tiny, random."""
    top = bound - 1
    near = st.integers(max(0, top - 3), top)
    magnitude = st.one_of(st.just(top), near, st.integers(0, 3), st.integers(0, top))
    return [draw(magnitude) * draw(st.sampled_from([1, -1])) for _ in range(count)]


def evaluate(values: list[int], terms: int, degree: int, dtype) -> tuple[list, int]:
    """Every partial sum of the polynomial sum_k +-prod_j f_kj in `dtype`
    (numpy scalars in arrays of one), and the exact Python-int value."""
    partial, exact = [], 0
    total = np.zeros(1, dtype=dtype)
    with np.errstate(over="ignore"):
        for k in range(terms):
            row = values[k * degree : (k + 1) * degree]
            product = np.array([row[0]], dtype=dtype)
            for f in row[1:]:
                product = product * np.array([f], dtype=dtype)
            total = total + product
            exact += math.prod(row)
            partial.append((total[0], exact))
    return partial, exact


shapes = st.tuples(st.integers(1, 8), st.integers(1, 3))


@settings(max_examples=400)
@given(shapes, st.sampled_from([Route.FLOAT64, Route.INT64]), st.data())
def test_route_is_exact_at_its_threshold(shape, route, data):
    terms, degree = shape
    bound = largest_bound(LIMITS[route], terms, degree)
    assert route_for(bound, terms, degree) in (Route.FLOAT64, route)
    assert route_for(bound + 1, terms, degree) not in (Route.FLOAT64, route)
    values = data.draw(factors(bound, terms * degree))
    for computed, exact in evaluate(values, terms, degree, DTYPES[route])[0]:
        assert int(computed) == exact


@settings(max_examples=400)
@given(st.integers(1, 2**70), shapes, st.data())
def test_chosen_route_never_overflows(bound, shape, data):
    terms, degree = shape
    bound = data.draw(st.sampled_from([bound, max(1, bound >> 40), max(1, bound >> 20)]))
    route = route_for(bound, terms, degree)
    if route is Route.PYTHON:
        assert terms * bound**degree > 2**63
        return
    values = data.draw(factors(bound, terms * degree))
    for computed, exact in evaluate(values, terms, degree, DTYPES[route])[0]:
        assert int(computed) == exact


@pytest.mark.parametrize("route", [Route.FLOAT64, Route.INT64])
@pytest.mark.parametrize("terms", [2, 4, 6])
def test_threshold_is_needed(route, terms):
    """Twice past the threshold the worst case goes wrong in the route's type:
    the bound is not vacuous, and the tests above can fail."""
    bound = 2 * largest_bound(LIMITS[route], terms, 2) + 1
    top = bound - 1
    # one odd term, the others even, all positive: the sum is odd and above
    # 2**53 (float64 rounds it) or above 2**63 (int64 wraps)
    odd, even = (top - 1) | 1, (top - 1) & ~1
    values = [odd, odd] + [even, even] * (terms - 1)
    partial, exact = evaluate(values, terms, 2, DTYPES[route])
    assert int(partial[-1][0]) != exact


def test_point_set_classes():
    # PointSet.int64_safe promises every degree-2 polynomial of 8 terms in int64
    assert route_for(kernel.INT64_COORDINATES, terms=8) is Route.INT64
    assert route_for(2 * kernel.INT64_COORDINATES, terms=8) is Route.PYTHON
    assert float(kernel.FLOAT_COORDINATES - 1) == kernel.FLOAT_COORDINATES - 1
    assert float(kernel.FLOAT_COORDINATES + 1) != kernel.FLOAT_COORDINATES + 1
    for top, route in [
        (2**30 - 1, Route.INT64),
        (2**30, Route.FILTERED),
        (2**53 - 1, Route.FILTERED),
        (2**53, Route.ROUNDED),
    ]:
        ps = as_point_set([(0, 0), (top, 1)])
        assert int(ps.ints.max()) == top
        assert kernel.orient2d_route(ps) is route


def test_coordinate_bound():
    assert kernel.coordinate_bound(np.zeros((0, 2), dtype=np.int64)) == 1
    assert kernel.coordinate_bound(np.array([[3, 9], [0, 2]])) == 10
    assert kernel.coordinate_bound(np.array([[2**80, 1]], dtype=object)) == 2**80 + 1


# ------------------------------------------------------------------ orient2d


def exact_orient(rows) -> list[int]:
    out = []
    for (ax, ay), (bx, by), (cx, cy) in rows:
        det = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        out.append((det > 0) - (det < 0))
    return out


@st.composite
def near_collinear_triples(draw, bits: int) -> list:
    """Triples of integer points in [0, 2**bits) on or next to one line."""
    top = 2**bits - 1
    a = (draw(st.integers(0, top)), draw(st.integers(0, top)))
    b = (draw(st.integers(0, top)), draw(st.integers(0, top)))
    t = Fraction(draw(st.integers(-4, 4)), draw(st.integers(1, 4)))
    c = [round(a[k] + t * (b[k] - a[k])) + draw(st.integers(-1, 1)) for k in (0, 1)]
    c = tuple(min(max(v, 0), top) for v in c)
    return [a, b, c]


triples_at = st.sampled_from([3, 20, 30, 31, 52, 53, 60, 200, 1000]).flatmap(
    lambda bits: st.lists(near_collinear_triples(bits), min_size=1, max_size=30)
)


@settings(max_examples=300)
@given(triples_at)
def test_orient2d_routes_match_python_ints(triples):
    expected = exact_orient(triples)
    top = max(v for t in triples for p in t for v in p)
    columns = [np.array([t[k] for t in triples], dtype=object) for k in range(3)]
    if top < 2**31:  # orient2d_int64 promises coordinates below 2**31
        rows = [c.astype(np.int64) for c in columns]
        assert kernel.sign(kernel.orient2d_int64(*rows)).tolist() == expected
    assert kernel.sign(kernel.orient2d_python(*columns)).tolist() == expected
    route = Route.FILTERED if top < 2**53 else Route.ROUNDED
    floats = [np.array([[float(x), float(y)] for x, y in c], dtype=np.float64) for c in columns]
    det, bound = kernel.orient2d_filtered(*floats, route)
    certain = np.abs(det) > bound
    assert (np.sign(det[certain]).astype(int) == np.array(expected)[certain]).all()


def test_filters_decide_where_plain_floats_fail():
    """Points next to y = 7x/5 at 2**50 (route FILTERED) and 2**80 (ROUNDED):
    plain float signs are wrong for some triples; the filters never certify a
    wrong sign, and certify some triples."""
    rng = np.random.default_rng(7)
    for route, shift in [(Route.FILTERED, 10), (Route.ROUNDED, 40)]:
        xs = [int(v) << shift for v in rng.integers(0, 2**40, 6000)]
        offsets = rng.integers(-2, 3, 6000).tolist()
        points = [(x, x * 7 // 5 + d) for x, d in zip(xs, offsets, strict=True)]
        points[:300] = [
            (int(x) << shift, int(y) << shift) for x, y in rng.integers(0, 2**40, (300, 2))
        ]
        triples = [points[i : i + 3] for i in range(0, len(points), 3)]
        expected = np.array(exact_orient(triples))
        floats = [np.array([[float(v) for v in t[k]] for t in triples]) for k in range(3)]
        det, bound = kernel.orient2d_filtered(*(f.copy() for f in floats), route)
        certain = np.abs(det) > bound
        assert (np.sign(det[certain]).astype(int) == expected[certain]).all()
        assert certain.sum() >= 100
        plain = np.sign(kernel.orient2d_python(*floats)).astype(int)
        assert (plain != expected).any()


@settings(max_examples=300)
@given(triples_at.filter(lambda t: max(v for p in sum(t, []) for v in p) < 2**53))
def test_filtered_difference_certifies_exact_signs(triples):
    # orient2d written as validity writes it: ex (py - vy) - ey (px - vx)
    (vx, vy), (wx, wy), (px, py) = (
        np.array([t[k] for t in triples], dtype=np.float64).T for k in range(3)
    )
    det, bound = kernel.filtered_difference((wx - vx) * (py - vy), (wy - vy) * (px - vx))
    certain = np.abs(det) > bound
    expected = np.array(exact_orient(triples))
    assert (np.sign(det[certain]).astype(int) == expected[certain]).all()


def _scaled_rows(triples):
    """The three (k, 2) float rows of `triples` in one scaled copy (all their
    coordinates share the shift, as a PointSet's do)."""
    coordinates = np.array([v for t in triples for p in t for v in p], dtype=object)
    copy = kernel.scaled_floats(coordinates).reshape(len(triples), 3, 2)
    return [copy[:, k].copy() for k in range(3)]


@settings(max_examples=200)
@given(
    st.sampled_from([499, 500, 501, 1023, 1100, 5000, 13600]).flatmap(
        lambda bits: st.lists(near_collinear_triples(bits), min_size=1, max_size=20)
    )
)
def test_scaled_copies_filter_signs_exactly(triples):
    """Route ROUNDED on copies scaled by a power of two (coordinates of 2**500
    and more): every sign it certifies is the exact one, up to 13,600 bits."""
    expected = np.array(exact_orient(triples))
    det, bound = kernel.orient2d_filtered(*_scaled_rows(triples), Route.ROUNDED)
    certain = np.abs(det) > bound
    assert (np.sign(det[certain]).astype(int) == expected[certain]).all()


def test_scaled_copies_decide_generic_huge_triples():
    rng = np.random.default_rng(3)
    triples = [
        [tuple(int(v) << 13_000 for v in rng.integers(1, 2**40, 2)) for _ in range(3)]
        for _ in range(200)
    ] + [[(0, 0), (1, 0), (0, 1)]]  # small coordinates beside huge ones underflow
    expected = np.array(exact_orient(triples))
    det, bound = kernel.orient2d_filtered(*_scaled_rows(triples), Route.ROUNDED)
    certain = np.abs(det) > bound
    assert certain[:-1].all() and not certain[-1]  # the underflowed triple is left undecided
    assert (np.sign(det[certain]).astype(int) == expected[certain]).all()
