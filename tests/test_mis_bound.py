"""The integer weak-duality bound against brute force: every 0/1 point of small
programs (inequality and equality rows), every independent set of small graphs,
and an independent Fraction evaluation of the bound of the duals it used."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from test_mis import brute_force_alpha, small_graphs

from exactquads.errors import InputError
from exactquads.mis.bound import dual_bound, weak_duality_bound

FLOATS = st.one_of(
    st.floats(-3, 3), st.just(math.nan), st.just(math.inf), st.just(-math.inf), st.just(1e300)
)


def _fraction_bound(a: np.ndarray, b, c, y: list[Fraction]) -> Fraction:
    """y.b + sum_j max(0, c_j - (A^T y)_j), in Fractions."""
    m, n = a.shape
    value = sum((y[i] * int(b[i]) for i in range(m)), Fraction(0))
    for j in range(n):
        reduced = int(c[j]) - sum((int(a[i, j]) * y[i] for i in range(m)), Fraction(0))
        value += max(Fraction(0), reduced)
    return value


def _check_exact(bound, a, b, c, duals, equalities):
    """The bound is B of the duals it reports, those are a rounding of the given
    ones of the right sign, and ``value`` is its floor."""
    y = [Fraction(int(v), bound.scale) for v in bound.duals]
    assert Fraction(bound.total, bound.scale) == _fraction_bound(a, b, c, y)
    assert bound.value == math.floor(Fraction(bound.total, bound.scale))
    assert equalities or all(v >= 0 for v in y)
    reduced = [Fraction(int(r), bound.scale) for r in bound.reduced]
    assert reduced == [
        int(c[j]) - sum(int(a[i, j]) * y[i] for i in range(len(y))) for j in range(len(c))
    ]
    for given_value, used in zip(duals, y, strict=True):
        if math.isfinite(given_value) and abs(given_value) < 1e6:
            target = given_value if equalities else max(given_value, 0.0)
            assert abs(Fraction(target) - used) <= Fraction(1, bound.scale)


@st.composite
def programs(draw):
    m, n = draw(st.integers(1, 4)), draw(st.integers(1, 6))
    entries = st.lists(st.lists(st.integers(-2, 2), min_size=n, max_size=n), min_size=m, max_size=m)
    a = np.array(draw(entries))
    b = np.array(draw(st.lists(st.integers(-2, 3), min_size=m, max_size=m)))
    c = np.array(draw(st.lists(st.integers(-2, 3), min_size=n, max_size=n)))
    duals = np.array(draw(st.lists(FLOATS, min_size=m, max_size=m)))
    return a, b, c, duals


@settings(max_examples=80, deadline=None)
@given(programs(), st.booleans())
def test_bound_holds_for_every_feasible_binary_point(program, equalities):
    a, b, c, duals = program
    bound = weak_duality_bound(sp.csr_array(a), b, c, duals, equalities=equalities)
    _check_exact(bound, a, b, c, duals, equalities)
    for point in itertools.product((0, 1), repeat=a.shape[1]):
        x = np.array(point)
        if ((a @ x == b) if equalities else (a @ x <= b)).all():
            assert c @ x <= bound.value


def _clique_rows(n: int, edges: list[tuple[int, int]]) -> np.ndarray:
    """One row per edge and one per vertex (x_v <= 1), dense 0/1."""
    rows = [[int(v in edge) for v in range(n)] for edge in edges]
    rows += [[int(v == u) for v in range(n)] for u in range(n)]
    return np.array(rows, dtype=np.int64).reshape(-1, n)


@settings(max_examples=60, deadline=None)
@given(small_graphs(max_n=10), st.data())
def test_clique_bound_is_at_least_every_independent_set(graph, data):
    n, edges = graph
    if n == 0:
        return
    a = _clique_rows(n, edges)
    duals = np.array(data.draw(st.lists(FLOATS, min_size=len(a), max_size=len(a))))
    alpha = brute_force_alpha(n, edges)
    assert dual_bound(sp.csr_array(a), duals) >= alpha
    ones = np.ones(len(a), np.int64)
    bound = weak_duality_bound(sp.csr_array(a), ones, np.ones(n, np.int64), duals)
    _check_exact(bound, a, ones, np.ones(n), duals, False)
    assert bound.value >= alpha


def test_lp_optimal_duals_give_the_lp_floor():
    """The 5-cycle: y = 1/2 on every edge gives L = 5/2, so 2 = alpha."""
    edges = [(i, (i + 1) % 5) for i in range(5)]
    a = sp.csr_array(_clique_rows(5, edges)[:5])
    assert dual_bound(a, np.full(5, 0.5)) == 2 == brute_force_alpha(5, edges)
    bound = weak_duality_bound(a, np.ones(5), np.ones(5), np.full(5, 0.5))
    assert Fraction(bound.total, bound.scale) == Fraction(5, 2) and bound.slack(2) > 0


def test_non_integral_data_is_refused():
    with pytest.raises(InputError, match="integral"):
        weak_duality_bound(sp.csr_array([[0.5, 1.0]]), [1], [1, 1], [0.5])
