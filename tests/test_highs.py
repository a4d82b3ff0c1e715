"""The HiGHS binding against brute force: small LPs by exact vertex enumeration,
small MILPs by enumerating every integer point (Fraction and integer arithmetic)."""

from __future__ import annotations

import itertools
import time
from fractions import Fraction

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads.highs import Model

TOLERANCE = 1e-6


@st.composite
def programs(draw, rows_max=3, columns_max=3, bound_max=3):
    """(A, b, c, u): max c.x s.t. A x <= b, 0 <= x <= u, small integers."""
    m = draw(st.integers(1, rows_max))
    n = draw(st.integers(1, columns_max))
    entry = st.integers(-3, 3)
    a = np.array(draw(st.lists(st.lists(entry, min_size=n, max_size=n), min_size=m, max_size=m)))
    b = np.array(draw(st.lists(st.integers(-2, 6), min_size=m, max_size=m)))
    c = np.array(draw(st.lists(entry, min_size=n, max_size=n)))
    u = np.array(draw(st.lists(st.integers(0, bound_max), min_size=n, max_size=n)))
    return a, b, c, u


def _solve_exact(matrix: list[list[Fraction]], rhs: list[Fraction]) -> list[Fraction] | None:
    """The unique solution of a square system, by Gaussian elimination (None: singular)."""
    n = len(rhs)
    rows = [list(r) + [v] for r, v in zip(matrix, rhs, strict=True)]
    for k in range(n):
        pivot = next((i for i in range(k, n) if rows[i][k] != 0), None)
        if pivot is None:
            return None
        rows[k], rows[pivot] = rows[pivot], rows[k]
        for i in range(n):
            if i != k and rows[i][k] != 0:
                f = rows[i][k] / rows[k][k]
                rows[i] = [x - f * y for x, y in zip(rows[i], rows[k], strict=True)]
    return [rows[i][n] / rows[i][i] for i in range(n)]


def _lp_optimum(a, b, c, u) -> Fraction | None:
    """max c.x over the polytope, exactly: the best feasible vertex (None: empty)."""
    m, n = a.shape
    # every constraint as (g, h): g.x <= h
    constraints = [([Fraction(int(v)) for v in a[i]], Fraction(int(b[i]))) for i in range(m)]
    for j in range(n):
        unit = [Fraction(int(k == j)) for k in range(n)]
        constraints.append(([-v for v in unit], Fraction(0)))
        constraints.append((unit, Fraction(int(u[j]))))
    best = None
    for chosen in itertools.combinations(constraints, n):
        x = _solve_exact([g for g, _ in chosen], [h for _, h in chosen])
        if x is None:
            continue
        if all(sum(gi * xi for gi, xi in zip(g, x, strict=True)) <= h for g, h in constraints):
            value = sum(Fraction(int(ci)) * xi for ci, xi in zip(c, x, strict=True))
            best = value if best is None else max(best, value)
    return best


def _milp_optimum(a, b, c, u, equal: bool = False) -> int | None:
    """max c.x over the integer points of the box meeting A x <= b (or = b)."""
    best = None
    for point in itertools.product(*(range(int(k) + 1) for k in u)):
        x = np.array(point, dtype=np.int64)
        lhs = a @ x
        if (lhs == b).all() if equal else (lhs <= b).all():
            value = int(c @ x)
            best = value if best is None else max(best, value)
    return best


def _model(a, b, c, u, *, integer=False, equal=False, **options) -> Model:
    model = Model(maximize=True, **options)
    rhs = b.astype(np.float64)
    model.add_rows(rhs if equal else np.full(len(b), -np.inf), rhs)
    model.add_columns(c, np.zeros(len(c)), u, sp.csc_array(a), integer=integer)
    return model


@settings(max_examples=60, deadline=None)
@given(programs())
def test_lp_objective_and_duals_match_the_best_vertex(program):
    a, b, c, u = program
    optimum = _lp_optimum(a, b, c, u)
    solution = _model(a, b, c, u).solve()
    if optimum is None:
        assert solution.status == "infeasible"
        return
    assert solution.status == "optimal"
    assert abs(solution.objective - float(optimum)) < TOLERANCE
    x = solution.values
    assert (a @ x <= b + TOLERANCE).all() and (x >= -TOLERANCE).all() and (x <= u + TOLERANCE).all()
    # the row duals of the maximisation: y >= 0 and the weak-duality bound is tight
    y = solution.duals
    assert (y >= -TOLERANCE).all()
    dual = b @ y + u @ np.maximum(0.0, c - y @ a)
    assert abs(dual - float(optimum)) < TOLERANCE


@settings(max_examples=60, deadline=None)
@given(programs(), st.booleans())
def test_milp_matches_every_integer_point(program, equal):
    a, b, c, u = program
    optimum = _milp_optimum(a, b, c, u, equal=equal)
    solution = _model(a, b, c, u, integer=True, equal=equal).solve()
    if optimum is None:
        assert solution.status == "infeasible"
        assert not solution.feasible
        return
    assert solution.status == "optimal" and solution.feasible
    x = np.rint(solution.values).astype(np.int64)
    assert int(c @ x) == optimum
    assert ((a @ x == b) if equal else (a @ x <= b)).all()
    assert abs(solution.bound - optimum) < TOLERANCE


@settings(max_examples=40, deadline=None)
@given(programs(columns_max=4))
def test_columns_added_later_give_the_larger_programs_optimum(program):
    """Column generation: solve on the first columns, add the rest, solve again."""
    a, b, c, u = program
    n = a.shape[1]
    first = (n + 1) // 2
    model = Model(maximize=True)
    model.add_rows(np.full(len(b), -np.inf), b)
    model.add_columns(c[:first], np.zeros(first), u[:first], sp.csc_array(a[:, :first]))
    before = model.solve()
    model.add_columns(c[first:], np.zeros(n - first), u[first:], sp.csc_array(a[:, first:]))
    after = model.solve()
    small, large = _lp_optimum(a[:, :first], b, c[:first], u[:first]), _lp_optimum(a, b, c, u)
    for solution, optimum in ((before, small), (after, large)):
        if optimum is None:
            assert solution.status == "infeasible"
        else:
            assert abs(solution.objective - float(optimum)) < TOLERANCE
    assert model.columns == n and after.duals is not None and len(after.duals) == len(b)


def test_minimisation_costs_are_not_negated():
    model = Model()  # min x - y, x + y >= 1, 0 <= x, y <= 2
    model.add_rows([1.0], [np.inf])
    model.add_columns([1.0, -1.0], [0.0, 0.0], [2.0, 2.0], sp.csc_array([[1, 1]]))
    solution = model.solve()
    assert solution.status == "optimal" and abs(solution.objective + 2.0) < TOLERANCE
    assert solution.duals is not None and abs(solution.duals[0]) < TOLERANCE  # row slack


def test_new_costs_and_a_start():
    """Costs replaced and a start, under a time limit."""
    a = np.array([[1, 1, 0], [0, 1, 1]])  # a path: x0 + x1 <= 1, x1 + x2 <= 1
    model = _model(a, np.ones(2), np.ones(3), np.ones(3), integer=True, time_limit=5)
    assert model.solve().objective == pytest.approx(2.0)  # {0, 2}
    model.set_costs([0.0, 5.0, 0.0])
    model.set_start([1.0, 0.0, 1.0])
    solution = model.solve()
    assert solution.objective == pytest.approx(5.0) and solution.values[1] == pytest.approx(1.0)


def test_time_limit_counts_from_the_next_solve():
    # HiGHS compares its limit with a model's run time summed over its solves
    rng = np.random.default_rng(0)
    model = Model(maximize=True)
    model.add_rows(np.full(300, -np.inf), np.full(300, 10.0))
    matrix = sp.random(300, 600, density=0.05, random_state=0, format="csc")
    model.add_columns(rng.random(600), np.zeros(600), np.full(600, np.inf), matrix)
    longest = 0.0
    # solves from scratch until their summed run time is 0.5 s and 4 of the longest
    while model._highs.getRunTime() < max(0.5, 4 * longest):
        model._highs.clearSolver()
        clock = time.perf_counter()
        assert model.solve().status == "optimal"
        longest = max(longest, time.perf_counter() - clock)
    model._highs.clearSolver()
    model.set_time_limit(2 * longest)  # half the sum or less, twice the longest solve
    assert model.solve().status == "optimal"
