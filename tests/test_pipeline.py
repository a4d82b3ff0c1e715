"""QUADs end to end on every point family, degenerate ones included."""

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from fractions import Fraction
from itertools import combinations

import numpy as np
import pytest

from exactquads import InputError, certify, pair_triangles, quadrangulate
from exactquads.geometry.points import as_point_set
from exactquads.paper.pointsets import FAMILIES

SMALL = {
    "Random": 120,
    "Blocks": 100,
    "BlocksFilled": 110,
    "Graph": 120,
    "Extreme": 100,
    "DoubleCircle": 40,
    "Cross": 100,
    "curves": 120,
    "grid": 49,
    "few_lines": 40,
    "cocircular": 40,
    "duplicated": 60,
    "huge": 60,
    "tiny": 60,
    "thirds": 60,
}


def _fraction_points(points):
    ps = as_point_set(points)
    return [ps.to_exact(k) for k in range(ps.n)], ps


def _cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _independent_check(points, quads):
    """Brute force in Fractions: every quad strictly convex CCW and closed-empty,
    no two quads with overlapping interiors (separating edge line test)."""
    exact, ps = _fraction_points(points)
    polygons = []
    for quad in ps.inverse[quads].tolist():
        corners = [exact[i] for i in quad]
        assert all(
            _cross(corners[i], corners[(i + 1) % 4], corners[(i + 2) % 4]) > 0 for i in range(4)
        ), quad
        others = set(range(ps.n)) - set(quad)
        for k in others:
            assert min(_cross(corners[i], corners[(i + 1) % 4], exact[k]) for i in range(4)) < 0
        polygons.append(corners)
    for a, b in combinations(polygons, 2):
        separated = any(
            all(_cross(p[i], p[(i + 1) % 4], v) <= 0 for v in other)
            for p, other in ((a, b), (b, a))
            for i in range(4)
        )
        assert separated


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_every_family_is_certified(name):
    points = FAMILIES[name].generate(SMALL[name], seed=3)
    result = quadrangulate(points, iterations=4, seed=11)
    report = certify(points, result.quads)
    assert report.valid and report.h == result.h
    assert result.stats["mis_status"] in ("optimal", "feasible")
    if result.rate is not None:
        assert 0 < result.rate <= 100
        assert len(result.quads) <= result.q
    if result.n <= 60:
        _independent_check(points, result.quads)


def test_brute_force_on_a_small_random_set():
    points = FAMILIES["Random"].generate(30, seed=5)
    result = quadrangulate(points, iterations=10, seed=2, mis="exact")
    _independent_check(points, result.quads)
    assert result.stats["mis_status"] == "optimal"
    greedy = quadrangulate(points, iterations=10, seed=2)
    assert len(greedy.quads) <= len(result.quads)


def test_grid_is_fully_quadrangulated():
    grid = [(x, y) for x in range(5) for y in range(5)]
    result = quadrangulate(grid, iterations=5, seed=0, mis="exact")
    assert result.h == 16 and result.q == 16 and result.rate == 100.0


def test_collinear_points_have_undefined_rate():
    result = quadrangulate([(i, 2 * i) for i in range(6)], iterations=2, seed=0)
    assert len(result.quads) == 0 and result.q is None and result.rate is None
    assert result.collinear and result.h == 6


def test_too_few_points_and_bad_options():
    with pytest.raises(InputError, match="at least 4 distinct points"):
        quadrangulate([(0, 0), (1, 0), (0, 1), (0, 1)])
    with pytest.raises(InputError, match="greedy"):
        quadrangulate([(0, 0), (1, 0), (0, 1), (1, 1)], mis="fast")
    with pytest.raises(InputError, match="tetra"):
        quadrangulate([(0, 0), (1, 0), (0, 1), (1, 1)], candidates="every")


def test_duplicates_refer_to_caller_indices():
    base = FAMILIES["Random"].generate(40, seed=1)
    points = np.concatenate([base, base[:5]])
    result = quadrangulate(points, iterations=3, seed=4)
    assert result.quads.max() < 40  # first occurrences are reported
    assert {tuple(g) for g in result.points.merged} == {(i, 40 + i) for i in range(5)}
    with pytest.raises(InputError, match="equal"):
        quadrangulate(points, duplicates="error")


def test_rationals_are_read_exactly():
    thirds = [(Fraction(i, 3), Fraction(i * i % 7, 7)) for i in range(20)]
    strings = [
        (f"{x.numerator}/{x.denominator}", f"{y.numerator}/{y.denominator}") for x, y in thirds
    ]
    a = quadrangulate(thirds, iterations=3, seed=1)
    b = quadrangulate(strings, iterations=3, seed=1)
    assert np.array_equal(a.quads, b.quads)


@pytest.mark.parametrize("executor_type", [ThreadPoolExecutor, ProcessPoolExecutor])
def test_same_seed_same_output_serial_and_parallel(executor_type):
    points = FAMILIES["Graph"].generate(150, seed=2)
    serial = quadrangulate(points, iterations=6, seed=9)
    again = quadrangulate(points, iterations=6, seed=9)
    with executor_type(max_workers=2) as executor:
        parallel = quadrangulate(points, iterations=6, seed=9, executor=executor)
    assert np.array_equal(serial.quads, again.quads)
    assert np.array_equal(serial.quads, parallel.quads)
    other = quadrangulate(points, iterations=6, seed=10)
    assert other.stats["seed"] == 10


@pytest.mark.parametrize("mis", ["greedy", "local", "exact"])
def test_solvers_and_candidate_sources(mis):
    points = FAMILIES["Random"].generate(80, seed=7)
    pairing = pair_triangles(points)
    for candidates in ("tetra", "pairing", "both"):
        result = quadrangulate(
            points, iterations=5, seed=1, mis=mis, candidates=candidates, time_limit=5.0
        )
        assert result.certificate().valid
        if candidates != "tetra" and mis == "exact":
            # the pairing quads are candidates, so an optimal MIS is never worse than pairing
            assert len(result.quads) >= len(pairing.quads)


def test_counting_bound_closes_the_status():
    grid = [(x, y) for x in range(5) for y in range(5)]  # q = 16, reached by every solver
    for mis in ("greedy", "local", "exact"):
        result = quadrangulate(grid, iterations=3, seed=2, mis=mis, time_limit=5)
        assert len(result.quads) == 16 == result.q
        assert result.stats["mis_status"] == "optimal" and result.stats["mis_bound"] == 16
    random_points = FAMILIES["Random"].generate(60, seed=4)
    result = quadrangulate(random_points, iterations=3, seed=2)
    assert result.stats["mis_bound"] <= int(result.q)
    assert (result.stats["mis_status"] == "optimal") == (
        len(result.quads) == result.stats["mis_bound"]
    )


def test_the_typed_fields_say_what_stats_say():
    """status, bound, bound_scope, seed and certified are typed fields; the stats keys
    the CLI prints keep their meaning, and to_json only gains keys."""
    points = FAMILIES["Random"].generate(60, seed=4)
    for mis in ("greedy", "exact"):
        result = quadrangulate(points, iterations=3, mis=mis, time_limit=5)
        floor_q = (2 * result.n - result.h - 2) // 2  # floor(n - h/2 - 1), by hand
        assert result.certified and result.seed == result.stats["seed"] is not None
        assert (result.status, result.bound) == (
            result.stats["mis_status"],
            result.stats["mis_bound"],
        )
        assert len(result.quads) <= result.bound <= floor_q
        assert result.bound_scope == ("points" if result.bound == floor_q else "candidates")
        assert (result.status == "optimal") >= (len(result.quads) == result.bound)
        data = result.to_json()
        assert {"mis", "mis_status", "mis_bound", "seed", "valid_quads", "graph_edges"} <= set(data)
        assert (data["status"], data["bound"], data["certified"]) == (
            result.status,
            result.bound,
            True,
        )
        if mis == "greedy":  # the drawn seed reproduces the run
            again = quadrangulate(points, iterations=3, mis="greedy", seed=result.seed)
            assert np.array_equal(again.quads, result.quads)


def test_all_candidates_with_exact_is_the_true_optimum():
    points = FAMILIES["Random"].generate(16, seed=3)
    best = quadrangulate(points, candidates="all", mis="exact", seed=1, time_limit=30)
    assert best.stats["mis_status"] == "optimal" and best.stats["candidates"] == "all"
    assert certify(points, best.quads).valid
    for candidates in ("tetra", "both"):
        other = quadrangulate(points, candidates=candidates, mis="exact", iterations=5, seed=1)
        assert len(other.quads) <= len(best.quads) <= best.stats["mis_bound"]
    with pytest.raises(InputError, match="limited to 200 points"):
        quadrangulate(FAMILIES["Random"].generate(201, seed=3), candidates="all")


def test_the_docstring_covers_every_parameter():
    """Each parameter of quadrangulate has its own entry, and Returns is there."""
    import inspect

    doc = inspect.getdoc(quadrangulate)
    parameters, rest = doc.split("Parameters\n----------\n")[1].split("Returns\n-------\n")
    entries = {line for line in parameters.splitlines() if line and not line.startswith(" ")}
    assert entries == set(inspect.signature(quadrangulate).parameters)
    assert rest.splitlines()[0] == "Quadrangulation"


def test_the_diagonal_cliques_get_a_share_of_the_time_limit(monkeypatch):
    # The exact solver's cliques are cut off at a quarter of the time limit (a
    # partial set of diagonal groups is still a set of cliques), so building them
    # cannot take the whole budget; without a limit the default budget counts.
    import time

    from exactquads import pipeline
    from exactquads.quads.graph import diagonal_cliques

    seen = []

    def recording(*args, deadline=None, **kwargs):
        seen.append((time.perf_counter(), deadline))
        return diagonal_cliques(*args, deadline=deadline, **kwargs)

    monkeypatch.setattr(pipeline, "diagonal_cliques", recording)
    points = FAMILIES["Random"].generate(60, seed=3)
    for limit, budget in ((8.0, 8.0), (None, 60.0)):
        seen.clear()
        began = time.perf_counter()
        result = quadrangulate(points, iterations=5, seed=1, mis="exact", time_limit=limit)
        assert certify(points, result.quads).valid
        assert seen, "the exact solver asked for no cliques"
        called, deadline = seen[0]
        assert deadline is not None and began < deadline <= called + 0.25 * budget
    seen.clear()  # "local" (layered subproblems from 25 liftings) builds them as setup
    quadrangulate(points, iterations=25, seed=1, mis="local")
    assert seen and all(deadline is None for _, deadline in seen)
    seen.clear()  # ... but a caller's limit holds for the whole call: a quarter of it
    quadrangulate(points, iterations=25, seed=1, mis="local", time_limit=2.0)
    assert seen and all(called < d <= called + 0.25 * 2.0 for called, d in seen)
