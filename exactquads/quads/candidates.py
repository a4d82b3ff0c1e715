"""Candidate quads: projected Delaunay tetrahedra of lifted points, and DT pairs.

Step 1 of Algorithm QUADs.  Each iteration lifts the points to random heights
in (0, c) (c the closest-pair distance), asks CGAL for the 3D Delaunay
tetrahedra (:mod:`exactquads.quads.lifting`) and projects them back to the plane.
The projection of each tetrahedron is classified exactly; the strictly convex
quads of all iterations are deduplicated and each distinct quad is checked
for validity once, exactly (:mod:`exactquads.quads.validity`).  CGAL works on
rounded doubles, so it only *proposes*: rounding can cost quads, never
correctness.

The second source, used by the triangle-pairing baseline, is the set of
unions of two adjacent triangles of the 2D Delaunay triangulation that are
strictly convex and valid, both re-checked exactly.

Indices are rows of the points as the caller passed them (the notes of
:mod:`exactquads.quads.validity`): for raw points with duplicates, the first
row of each distinct point; for a :class:`~exactquads.geometry.points.PointSet`,
its rows (distinct points; the caller's are ``ps.original[...]``).  Sources
always work on a PointSet.

Examples
--------
>>> from exactquads.geometry.points import as_point_set
>>> grid = as_point_set([(x, y) for x in range(4) for y in range(4)])
>>> found = tetra_candidates(grid, iterations=3, seed=1)
>>> bool(found.quads.shape[0] > 0), found.quads.shape[1]
(True, 4)
>>> [sorted(s) for s in found.per_iteration[:1]] == [sorted(STAT_NAMES)]
True
>>> pairs = pairing_candidates(grid)  # 18 triangles, 27 shared edges
>>> len(pairs.triangles), len(pairs.quads) >= 9
(18, True)
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from enum import IntEnum
from fractions import Fraction
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.image import float_image
from exactquads.geometry.kernel import Route, coordinate_bound, route_for
from exactquads.geometry.points import PointSet, index_rows
from exactquads.geometry.predicates import convex_quads, orient2d
from exactquads.quads import lifting as lifting_module
from exactquads.quads.validity import CallerRows, empty_mask
from exactquads.seeds import Seed, seed_sequence

__all__ = [
    "MAX_ALL_QUADS",
    "SOURCES",
    "STAT_NAMES",
    "CandidateResult",
    "CandidateSource",
    "Lifting",
    "SourceFunction",
    "PairingCandidates",
    "Projection",
    "candidate_quads",
    "candidate_source",
    "checked_candidates",
    "pairing_candidates",
    "project_tetrahedra",
    "register_source",
    "tetra_candidates",
]

#: candidates="all" refuses sets with more valid quads: their intersection graph
#: is dense (extreme(100): 9,587 quads, 15.6 M overlapping pairs; double_circle(40):
#: 78,220 quads, far beyond memory).
MAX_ALL_QUADS = 15_000

#: Keys of each per-iteration statistics dict (counts, then seconds); ``slow_reads``
#: is 1 for a lifting that CGAL's slow cell iteration read back (the file route
#: failed, e.g. a full RAM disk), else 0.
STAT_NAMES = (
    "tetrahedra",
    "triangles",
    "degenerate",
    "quads",
    "quads_with_points",
    "valid",
    "new_valid",
    "slow_reads",
    "seconds_heights",
    "seconds_cgal",
    "seconds_projection",
)

#: Distinct quads per validity task when an executor is given.
_VALIDITY_CHUNK = 1 << 18
#: Smallest batch of rows merged into the distinct set.
_MERGE_ROWS = 1 << 20


class Projection(IntEnum):
    """What a tetrahedron projects to in the plane (decided exactly)."""

    DEGENERATE = 0  # three of its four points are collinear
    TRIANGLE = 1  # one point strictly inside the triangle of the other three
    QUAD = 2  # four points in strictly convex position


# ------------------------------------------------------------------ projection


def project_tetrahedra(points: Any, tetrahedra: Any) -> tuple[np.ndarray, np.ndarray]:
    """Exact projection of tetrahedra (rows of 4 point indices) to the plane.

    Returns
    -------
    kinds, quads
        ``kinds`` (m,) int8 :class:`Projection` codes; ``quads`` (k, 4) the
        rows with ``kinds == QUAD``, in their order, counter-clockwise with
        the smallest index first.  DEGENERATE takes precedence: a projection
        with three collinear points (including a point on an edge of the
        triangle of the others, or two rows of one point) is DEGENERATE, not
        TRIANGLE.

    Examples
    --------
    >>> from exactquads.geometry.points import as_point_set
    >>> ps = as_point_set([(0, 0), (4, 0), (4, 4), (0, 4), (3, 1), (2, 0)])
    >>> kinds, quads = project_tetrahedra(ps, [[2, 0, 3, 1], [0, 1, 2, 4], [0, 1, 5, 3]])
    >>> [Projection(k).name for k in kinds], quads.tolist()
    (['QUAD', 'TRIANGLE', 'DEGENERATE'], [[0, 1, 2, 3]])
    """
    door = CallerRows(points)
    tetra = door.rows(tetrahedra, 4, what="tetrahedra row")
    kinds, quads = _project(door.given(), tetra)  # the caller's own indices, reordered
    return kinds, quads.astype(np.int64)


def _project(ps: PointSet, tetra: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`project_tetrahedra` on checked rows; quads as int32 when n < 2**31.

    The four orientations decide everything (as in predicates.convex_quads):
    4 points are strictly convex iff exactly one of the three ways to pair
    them into two segments crosses properly; that pair is the diagonals.  The
    signs of the triples 012, 013, 023, 123 (all nonzero, else DEGENERATE)
    make a 4-bit code; :data:`_CODE_CASE` maps it to the cycle and its turn
    (or to TRIANGLE), and :data:`_ROTATIONS` maps (case, column of the
    smallest index) to the columns of the canonical row.
    """
    m = len(tetra)
    if m == 0:
        return np.zeros(0, dtype=np.int8), np.zeros((0, 4), dtype=_index_dtype(ps.n))
    columns = np.ascontiguousarray(tetra.T)  # (4, m): each vertex slot contiguous
    d012, d013, d023, d123 = _tetra_determinants(ps, columns)
    general = (d012 != 0) & (d013 != 0) & (d023 != 0) & (d123 != 0)
    code = (d012 > 0).view(np.uint8)
    code |= (d013 > 0).view(np.uint8) << 1
    code |= (d023 > 0).view(np.uint8) << 2
    code |= (d123 > 0).view(np.uint8) << 3
    del d012, d013, d023, d123
    case = _CODE_CASE[code]
    convex = general & (case >= 0)
    kinds = np.where(general, np.int8(Projection.TRIANGLE), np.int8(Projection.DEGENERATE))
    kinds[convex] = Projection.QUAD
    rows = np.flatnonzero(convex)
    t = columns[:, rows]
    # column of the smallest index (the four are distinct in a general row)
    upper = np.minimum(t[2], t[3]) < np.minimum(t[0], t[1])
    smallest = np.where(upper, (t[3] < t[2]).view(np.int8) + 2, (t[1] < t[0]).view(np.int8))
    combo = case[rows].astype(np.intp) * 4 + smallest  # row of _ROTATIONS
    flat = tetra[rows].astype(_index_dtype(ps.n)).ravel()  # the rows, row-major
    base = np.arange(0, flat.size, 4, dtype=np.intp)
    quads = np.empty((len(rows), 4), dtype=flat.dtype)
    for j in range(4):
        quads[:, j] = flat[base + _ROTATIONS[:, j][combo]]
    return kinds, quads


def _trusted_rows(rows: np.ndarray, n: int) -> np.ndarray:
    """Rows from :mod:`exactquads.quads.lifting`, checked in two reductions (no copy);
    anything unexpected goes through :func:`index_rows`, which names it."""
    if (
        isinstance(rows, np.ndarray)
        and rows.ndim == 2
        and rows.shape[1] == 4
        and rows.dtype.kind == "i"
        and (rows.size == 0 or (rows.min() >= 0 and rows.max() < n))
    ):
        return rows
    return index_rows(rows, 4, count=n, what="tetrahedra row")


def _index_dtype(n: int):
    return np.int32 if n < 2**31 else np.int64


def _sign_table() -> tuple[np.ndarray, np.ndarray]:
    """The 4-bit code of the signs of (012, 013, 023, 123) -> case of
    :data:`_CYCLES` (-1: the projection is a triangle), computed from the
    sign rules; and (case, column of the smallest index) -> output columns."""
    case = np.full(16, -1, dtype=np.int8)
    for code in range(16):
        s012, s013, s023, s123 = (1 if code >> bit & 1 else -1 for bit in range(4))
        cycle_0123 = s012 * s023 > 0 and s013 * s123 > 0  # diagonals 02, 13
        cycle_0213 = s012 * s013 < 0 and s023 * s123 < 0  # diagonals 01, 23
        cycle_0132 = s013 * s023 < 0 and s012 * s123 < 0  # diagonals 03, 12
        if cycle_0123 or cycle_0213 or cycle_0132:  # as the vectorised rule had it
            clockwise = (
                (cycle_0123 and s012 < 0) or (cycle_0213 and s012 > 0) or (cycle_0132 and s013 < 0)
            )
            case[code] = (2 if cycle_0213 else 4 if cycle_0132 else 0) + clockwise
    rotations = np.zeros((len(_CYCLES) * 4, 4), dtype=np.intp)
    for k, cycle in enumerate(_CYCLES.tolist()):
        for smallest in range(4):
            start = cycle.index(smallest)
            rotations[k * 4 + smallest] = [cycle[(start + j) % 4] for j in range(4)]
    return case, rotations


#: Columns of the tetrahedron row for each (cycle, clockwise) case.
_CYCLES = np.array(
    [[0, 1, 2, 3], [3, 2, 1, 0], [0, 2, 1, 3], [3, 1, 2, 0], [0, 1, 3, 2], [2, 3, 1, 0]],
    dtype=np.int64,
)
_CODE_CASE, _ROTATIONS = _sign_table()


def _tetra_determinants(ps: PointSet, columns: np.ndarray) -> tuple[np.ndarray, ...]:
    """Exact orientation determinants of the triples 012, 013, 023, 123 of the
    (4, m) index columns, or on the kernel's Python-int route their exact signs.

    With differences from vertex 0, d012, d013, d023 are 2x2 determinants and
    d123 = d023 - d013 + d012 (the signed area of 123 split at vertex 0): a
    polynomial of 6 terms, evaluated in float64 or int64 when
    :func:`exactquads.geometry.kernel.route_for` proves it exact there, else
    by :func:`exactquads.geometry.predicates.orient2d`.
    """
    route = route_for(coordinate_bound(ps.ints), terms=6)
    if route is Route.PYTHON:
        t0, t1, t2, t3 = columns
        triples = ((t0, t1, t2), (t0, t1, t3), (t0, t2, t3), (t1, t2, t3))
        return tuple(orient2d(ps, *triple) for triple in triples)
    if route is Route.FLOAT64:
        x = np.take(np.ascontiguousarray(ps.floats[:, 0]), columns)
        y = np.take(np.ascontiguousarray(ps.floats[:, 1]), columns)
    else:
        x = np.take(np.ascontiguousarray(ps.ints[:, 0], dtype=np.int64), columns)
        y = np.take(np.ascontiguousarray(ps.ints[:, 1], dtype=np.int64), columns)
    x[1:] -= x[0]  # from vertex 0 to 1, 2, 3 (in place: fewer temporaries)
    y[1:] -= y[0]
    d012 = x[1] * y[2]
    d012 -= y[1] * x[2]
    d013 = x[1] * y[3]
    d013 -= y[1] * x[3]
    d023 = x[2] * y[3]
    d023 -= y[2] * x[3]
    d123 = d023 - d013
    d123 += d012
    return d012, d013, d023, d123


@dataclass(frozen=True, eq=False)
class PairingCandidates:
    """Convex unions of adjacent triangles of the 2D Delaunay triangulation.

    Attributes
    ----------
    triangles
        (t, 3) the triangles CGAL returned for ``ps.floats`` (counter-clockwise).
    pairs
        (k, 2) rows of `triangles` (first < second) sharing an edge whose
        union is a valid quad; sorted.
    quads
        (k, 4) those unions, counter-clockwise, smallest index first; row i
        is the union of the triangles ``pairs[i]``.
    stats
        Counts: triangles, adjacent (pairs sharing an edge), convex, valid.
    """

    triangles: np.ndarray
    pairs: np.ndarray
    quads: np.ndarray
    stats: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class CandidateResult:
    """Distinct valid candidate quads with where they came from.

    Attributes
    ----------
    quads
        (m, 4) distinct valid quads, counter-clockwise, smallest index first,
        rows sorted lexicographically.
    first_iteration
        (m,) iteration (0-based) in which each quad first appeared as a
        projected tetrahedron; -1 for quads found only by DT pairing (or by
        the exhaustive source "all").
    stats
        ``{"iterations": [per-iteration dict, keys STAT_NAMES], "totals":
        {...}, "timings": {stage: seconds}, "seed": ..., ...}``.
    pairing
        The :class:`PairingCandidates` when pairing was a source, else None.
    """

    quads: np.ndarray
    first_iteration: np.ndarray
    stats: dict[str, Any]
    pairing: PairingCandidates | None = None

    @property
    def per_iteration(self) -> list[dict[str, Any]]:
        """Per-iteration statistics (the data of the paper's Figs. 5, 7 and 9)."""
        return self.stats["iterations"]

    @property
    def timings(self) -> dict[str, float]:
        """Seconds per stage, summed over iterations."""
        return self.stats["timings"]

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict: quads and first iterations as lists, and the stats."""
        return {
            "quads": self.quads.tolist(),
            "first_iteration": self.first_iteration.tolist(),
            "stats": self.stats,
        }


# ------------------------------------------------------------------ iterations


@dataclass(frozen=True, eq=False)
class Lifting:
    """How a candidate source draws its liftings: one value that
    :func:`candidate_quads` hands to the source and ``quadrangulate`` builds
    from its keywords.

    Attributes
    ----------
    iterations
        K, the number of liftings (None: 100, or as many as height arrays given,
        which `iterations` must then match).
    seed
        Anything :mod:`exactquads.seeds` accepts.  Iteration i draws its heights
        from ``default_rng(children[i])`` with ``children =
        seed_sequence(seed).spawn(K)``, so results never depend on the execution
        order.  The entropy is reported in ``stats["seed"]``.
    height_scale
        The law's scale ``c`` is height_scale times the closest-pair distance
        (the paper's Fig. 9 varies it from 0.25 to 4).
    heights
        A height law: a name of :data:`~exactquads.quads.lifting.HEIGHT_LAWS`
        ("uniform", the paper's heights in (0, c)) or a callable ``law(xy, c,
        rng)`` (:data:`~exactquads.quads.lifting.HeightLaw`); or the heights
        themselves: one value per input point (one iteration) or a (K, N)
        array / list of such arrays, in the caller's units.
    executor
        Any :class:`concurrent.futures.Executor`: iterations (and validity
        chunks) run through ``executor.map``; the output is identical to the
        serial run.  Laws then must be picklable for a process pool.
    progress
        Called as ``progress(done, K)`` after each iteration.
    """

    iterations: int | None = None
    seed: Seed = None
    height_scale: float = 1.0
    heights: Any = "uniform"
    executor: Executor | None = None
    progress: Callable[[int, int], None] | None = None


def _lifting(lifting: Lifting | None, options: dict[str, Any]) -> Lifting:
    """`lifting` with `options` (Lifting's fields as keywords) replacing its fields."""
    if lifting is None:
        return Lifting(**options)
    if not isinstance(lifting, Lifting):
        raise InputError(f"lifting must be a Lifting, got {lifting!r}")
    return replace(lifting, **options) if options else lifting


def _closest_distance(ps: PointSet, xy: np.ndarray) -> float:
    """c: distance of the closest pair of `xy`, the image CGAL sees of `ps`."""
    squared = lifting_module.closest_pair_squared(
        ps.ints if xy is ps.floats else xy.astype(np.int64)
    )
    try:
        return math.sqrt(squared)
    except OverflowError:
        return math.inf


def _lift_and_project(task: tuple) -> dict[str, Any]:
    """One iteration: heights, CGAL tetrahedra, exact projection (picklable).

    `image` is None when CGAL sees the points themselves (``ps.floats``)."""
    ps, image, seed, heights, law, c, index = task
    xy = ps.floats if image is None else image
    clock = time.perf_counter()
    if heights is None:
        name, function = law
        heights = _law_heights(function(xy, c, np.random.default_rng(seed)), ps.n, name)
    xyz = np.column_stack([xy, heights])
    lifted = time.perf_counter()
    tetrahedra, slow = lifting_module._tetrahedra(xyz, index)
    built = time.perf_counter()
    kinds, quads = _project(ps, _trusted_rows(tetrahedra, ps.n))
    counts = np.bincount(kinds, minlength=3)
    done = time.perf_counter()
    return {
        "quads_array": quads,
        "tetrahedra": len(tetrahedra),
        "triangles": int(counts[Projection.TRIANGLE]),
        "degenerate": int(counts[Projection.DEGENERATE]),
        "quads": int(counts[Projection.QUAD]),
        "slow_reads": int(slow),
        "seconds_heights": lifted - clock,
        "seconds_cgal": built - lifted,
        "seconds_projection": done - built,
    }


def _law_heights(values: Any, n: int, name: str) -> np.ndarray:
    """The heights a law returned, checked: n finite float64 values."""
    try:
        heights = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(
            f"height law {name!r} returned {type(values).__name__}, not numbers"
        ) from None
    if heights.shape != (n,):
        raise InputError(f"height law {name!r} returned shape {heights.shape}, expected ({n},)")
    if not np.isfinite(heights).all():
        bad = int(np.flatnonzero(~np.isfinite(heights))[0])
        raise InputError(f"height law {name!r} returned {heights[bad]!r} at row {bad}")
    return heights


def _empty_task(task: tuple) -> np.ndarray:
    ps, quads = task
    return empty_mask(ps, quads)


def _is_law(heights: Any) -> bool:
    """Whether `heights` names a law (None, a string, a callable) rather than values."""
    return heights is None or isinstance(heights, str) or callable(heights)


def _heights_list(ps: PointSet, heights: Any, iterations: int | None) -> list[np.ndarray]:
    """Caller heights (one array, or one per iteration) in the units of ps.floats."""
    if isinstance(heights, np.ndarray) and heights.ndim == 1:
        arrays = [heights]
    elif isinstance(heights, np.ndarray) and heights.ndim == 2:
        arrays = list(heights)
    elif isinstance(heights, Sequence) and heights and not isinstance(heights[0], numbers.Number):
        arrays = list(heights)
    else:
        arrays = [heights]
    if iterations is not None and iterations != len(arrays):
        raise InputError(
            f"iterations={iterations} but heights were given for {len(arrays)} iteration(s)"
        )
    factor = float(Fraction(1) / ps.unit)  # caller units -> ps.floats units
    result = []
    for k, values in enumerate(arrays):
        try:
            values = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"heights[{k}]: not an array of numbers") from None
        if values.shape != (ps.n_input,):
            raise InputError(
                f"heights[{k}]: expected one height per input point ({ps.n_input}), "
                f"got shape {values.shape}"
            )
        bad = np.flatnonzero(~np.isfinite(values))
        if len(bad):
            raise InputError(f"heights[{k}][{int(bad[0])}] = {values[bad[0]]!r} is not finite")
        scaled = values[ps.original] * factor
        if not np.isfinite(scaled).all():
            raise InputError(f"heights[{k}]: too large for the scale of these points")
        result.append(scaled)
    return result


def _check_iterations(iterations: Any) -> int:
    if isinstance(iterations, bool) or not isinstance(iterations, numbers.Integral):
        raise InputError(f"iterations must be an integer, got {iterations!r}")
    if iterations < 1:
        raise InputError(f"iterations must be at least 1, got {iterations}")
    return int(iterations)


def _check_scale(height_scale: Any) -> float:
    try:
        scale = float(height_scale)
    except (TypeError, ValueError):
        raise InputError(f"height_scale must be a number, got {height_scale!r}") from None
    if not (math.isfinite(scale) and scale > 0):
        raise InputError(f"height_scale must be finite and positive, got {height_scale!r}")
    return scale


def _row_keys(quads: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Two int64 keys whose lexicographic order is the rows' (needs n < 3e9)."""
    wide = quads.astype(np.int64, copy=False)
    return wide[:, 0] * n + wide[:, 1], wide[:, 2] * n + wide[:, 3]


def tetra_candidates(
    points: Any, lifting: Lifting | None = None, **options: Any
) -> CandidateResult:
    """Valid quads from K liftings: projected 3D Delaunay tetrahedra.

    Parameters
    ----------
    points
        A PointSet or anything :func:`exactquads.geometry.points.as_point_set` accepts.
    lifting, **options
        A :class:`Lifting` (iterations, seed, height_scale, heights, executor,
        progress), its fields given as keywords, or both (the keywords win).

    Returns
    -------
    CandidateResult
        Per-iteration statistics (keys :data:`STAT_NAMES`) count in
        ``slow_reads`` the liftings read back by CGAL's slow cell iteration;
        when there are any, a :class:`~exactquads.errors.PerformanceWarning`
        says so.
    """
    clock = time.perf_counter()
    drawn = _lifting(lifting, options)
    door = CallerRows(points)
    ps = door.points
    scale = _check_scale(drawn.height_scale)
    law = None
    if _is_law(drawn.heights):
        law = lifting_module.height_law("uniform" if drawn.heights is None else drawn.heights)
        count = 100 if drawn.iterations is None else _check_iterations(drawn.iterations)
        sequence = seed_sequence(drawn.seed)
        seeds = sequence.spawn(count)
        height_arrays: list[np.ndarray | None] = [None] * count
    else:
        height_arrays = list(_heights_list(ps, drawn.heights, drawn.iterations))
        count = len(height_arrays)
        sequence = None
        seeds = [None] * count
    timings = {"input": time.perf_counter() - clock}

    executor, progress = drawn.executor, drawn.progress
    distinct = (_DistinctQuads if _keyed(ps.n) else _LexDistinctQuads)(ps, count, executor)
    results: list[dict[str, Any]] = []
    if ps.n < 4:
        results = [_no_tetrahedra() for _ in range(count)]
    else:
        clock = time.perf_counter()
        # What CGAL sees: with a height law, the points or a faithful stand-in; with
        # explicit heights (in the caller's units), the nearest doubles of the points.
        xy = float_image(ps).coordinates if law is not None else ps.floats
        if not np.isfinite(xy).all():
            raise InputError("explicit heights need coordinates within the float64 range")
        c = 0.0 if law is None else _closest_distance(ps, xy)
        timings["closest_pair"] = time.perf_counter() - clock
        index = lifting_module.RowIndex(xy)  # CGAL vertex -> row, shared by the liftings
        shipped = None if xy is ps.floats else xy
        tasks = [
            (ps, shipped, s, h, law, c * scale, index)
            for s, h in zip(seeds, height_arrays, strict=True)
        ]
        mapper = map if executor is None else executor.map
        for result in mapper(_lift_and_project, tasks):
            distinct.add(len(results), result.pop("quads_array"))
            results.append(result)
            if progress is not None:
                progress(len(results), count)
    distinct.flush()
    timings["dedup"] = distinct.seconds_dedup
    timings["validity"] = distinct.seconds_validity
    tallies = distinct.tallies
    valid_quads, valid_first = distinct.result()
    per_iteration = []
    for i, result in enumerate(results):
        row = {name: result[name] for name in STAT_NAMES if name in result}
        row.update({name: int(values[i]) for name, values in tallies.items()})
        per_iteration.append({name: row[name] for name in STAT_NAMES})
    for stage in ("heights", "cgal", "projection"):
        timings[stage] = sum(r[f"seconds_{stage}"] for r in results)
    slow = sum(r["slow_reads"] for r in results)
    if slow:
        lifting_module._warn_slow("tetra_candidates", slow)
    stats = {
        "iterations": per_iteration,
        "totals": {
            "iterations": count,
            "points": ps.n,
            "tetrahedra": sum(r["tetrahedra"] for r in results),
            "candidates": len(distinct.quads),
            "valid": len(valid_quads),
            "valid_per_point": len(valid_quads) / max(ps.n, 1),
            "slow_reads": slow,
        },
        "timings": timings,
        "seed": None if sequence is None else sequence.entropy,
        "height_scale": scale,
        "heights": "caller" if law is None else law[0],
    }
    found = CandidateResult(quads=valid_quads, first_iteration=valid_first, stats=stats)
    return _to_caller(door, found)


def _runs(ordered: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and length of each run of equal values in a sorted array."""
    head = np.ones(len(ordered), dtype=bool)
    np.not_equal(ordered[1:], ordered[:-1], out=head[1:])
    starts = np.flatnonzero(head)
    return starts, np.diff(starts, append=len(ordered))


class _Distinct:
    """What both distinct-quad sets share: the arrays, the pending batch and the
    per-iteration tallies; subclasses merge a batch in ``flush``."""

    def __init__(self, ps: PointSet, iterations: int, executor: Executor | None) -> None:
        self.ps, self.executor = ps, executor
        self.dtype = np.int32 if ps.n < 2**31 else np.int64
        self.quads = np.zeros((0, 4), dtype=self.dtype)
        self.first = np.zeros(0, dtype=np.int32)
        self.valid = np.zeros(0, dtype=bool)
        self.tallies = {
            name: np.zeros(iterations, dtype=np.int64)
            for name in ("valid", "quads_with_points", "new_valid")
        }
        self.pending: list[tuple[int, np.ndarray]] = []
        self.pending_rows = 0
        self.seconds_dedup = self.seconds_validity = 0.0

    def add(self, iteration: int, quads: np.ndarray) -> None:
        self.pending.append((iteration, quads.astype(self.dtype, copy=False)))
        self.pending_rows += len(quads)
        if self.pending_rows >= max(len(self.quads), _MERGE_ROWS):
            self.flush()

    def flush(self) -> None:
        raise NotImplementedError

    def _tally(self, valid_labels, invalid_labels, new_labels) -> None:
        """Count rows per iteration: valid, holding points, and first valid sightings."""
        count = len(self.tallies["valid"])
        self.tallies["valid"] += np.bincount(valid_labels, minlength=count)
        self.tallies["quads_with_points"] += np.bincount(invalid_labels, minlength=count)
        self.tallies["new_valid"] += np.bincount(new_labels, minlength=count)


class _DistinctQuads(_Distinct):
    """The distinct quads seen so far, each with its first iteration and
    validity, merged from batches of iterations (in iteration order).

    Every quad has one int64 key (:func:`_quad_keys`, up to
    :data:`_SET_KEY_POINTS` points; beyond, :class:`_LexDistinctQuads`).  The
    rows, first iterations and validity are stored in order of discovery
    (appended); ``keys`` is kept sorted, with ``slot[i]`` the stored row of
    ``keys[i]``, so a merge inserts 12 bytes per new quad, not its row.  A
    batch is merged once it holds as many rows as the distinct set (so memory
    stays about twice the distinct set, not K times an iteration): the batch
    alone is sorted, its distinct keys are looked up in the set by binary
    search, only the new ones are checked for validity (once each, exactly)
    and stored.  Rows and iterations are stored as int32 (point indices below
    2**31): the distinct set, mostly invalid quads, is the largest array of
    the stage.  ``result()`` gives the valid quads in lexicographic row order.
    """

    def __init__(self, ps: PointSet, iterations: int, executor: Executor | None) -> None:
        super().__init__(ps, iterations, executor)
        self.keys = np.zeros(0, dtype=np.int64)
        self.slot = np.zeros(0, dtype=np.int64)
        self.iterations = iterations
        # key * K + iteration fits in int64: one plain sort does the batch
        self.packed = ps.n <= _LEX_KEY_POINTS and ps.n**4 * max(iterations, 1) < _PACKED_LIMIT

    def flush(self) -> None:
        if not self.pending:
            return
        if self.packed:
            self._flush_packed()
            return
        clock = time.perf_counter()
        rows = np.concatenate([q for _, q in self.pending])
        label = np.concatenate([np.full(len(q), i, dtype=np.int32) for i, q in self.pending])
        self.pending, self.pending_rows = [], 0
        keys = _quad_keys(rows, self.ps.n)
        order = np.argsort(keys)
        ordered = keys[order]
        del keys
        starts, sizes = _runs(ordered)
        # earliest row of each group: rows are in iteration order
        earliest = np.minimum.reduceat(order, starts) if len(order) else order
        distinct = ordered[starts]
        del ordered, starts
        sorted_label = label[order]  # labels in key order, as the groups
        del order
        at, known = self._lookup(distinct)
        self.seconds_dedup += time.perf_counter() - clock
        self._store(
            distinct, at, known, sizes, sorted_label, label[earliest], rows[earliest[~known]]
        )

    def _flush_packed(self) -> None:
        """:meth:`flush` when ``key * K + iteration`` fits in int64 (lexicographic
        keys, n**4 K < 2**63): the batch is one sorted int64 array, without an
        argsort or gathers.  A canonical row is a function of its vertex set
        (one strictly convex cyclic order), so a quad seen in several
        iterations has the same key each time, its smallest packed value holds
        its first iteration, and its row is decoded from the key."""
        clock = time.perf_counter()
        count, n = self.iterations, self.ps.n
        packed = np.concatenate(
            [_quad_keys(q, n) * count + i for i, q in self.pending if len(q)]
            or [np.zeros(0, dtype=np.int64)]
        )
        self.pending, self.pending_rows = [], 0
        packed.sort()
        keys = packed // count
        label = (packed - keys * count).astype(np.int32)  # iterations, in key order
        del packed
        starts, sizes = _runs(keys)
        distinct = keys[starts]
        earliest = label[starts]  # first iteration of each distinct key
        del keys, starts
        at, known = self._lookup(distinct)
        rows = _lex_rows(distinct[~known], n, self.dtype)
        self.seconds_dedup += time.perf_counter() - clock
        self._store(distinct, at, known, sizes, label, earliest, rows)

    def _lookup(self, distinct: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Where the sorted distinct batch keys go in ``keys``, and which are there."""
        at = np.searchsorted(self.keys, distinct)
        known = np.zeros(len(distinct), dtype=bool)
        inside = at < len(self.keys)
        known[inside] = self.keys[at[inside]] == distinct[inside]
        return at, known

    def _store(
        self,
        distinct: np.ndarray,
        at: np.ndarray,
        known: np.ndarray,
        sizes: np.ndarray,
        key_label: np.ndarray,
        first: np.ndarray,
        rows: np.ndarray,
    ) -> None:
        """Merge a batch of distinct keys: validity of the new ones (``rows``,
        exactly), tallies and storage.  ``sizes``: batch rows per distinct key;
        ``key_label``: the iteration of every batch row, in key order;
        ``first``: the first iteration of each distinct key."""
        clock = time.perf_counter()
        fresh = ~known
        valid = np.empty(len(distinct), dtype=bool)
        valid[known] = self.valid[self.slot[at[known]]]
        valid[fresh] = _empty_all(self.ps, rows, self.executor)
        self.seconds_validity += time.perf_counter() - clock

        clock = time.perf_counter()
        row_valid = np.repeat(valid, sizes)
        self._tally(key_label[row_valid], key_label[~row_valid], first[fresh & valid])
        del row_valid
        where = at[fresh]  # sorted: the new keys are sorted and absent from the set
        stored = len(self.quads)
        new_slots = np.arange(stored, stored + len(where), dtype=np.int64)
        self.keys, self.slot = _merge_sorted(
            (self.keys, self.slot), where, (distinct[fresh], new_slots)
        )
        self.quads = np.concatenate([self.quads, rows])
        self.first = np.concatenate([self.first, first[fresh]])
        self.valid = np.concatenate([self.valid, valid[fresh]])
        self.seconds_dedup += time.perf_counter() - clock

    def result(self) -> tuple[np.ndarray, np.ndarray]:
        """The valid quads (int64, rows in lexicographic order) and their first
        iterations."""
        slot = self.slot[self.valid[self.slot]]  # valid ones, in key order
        quads = self.quads[slot].astype(np.int64)
        first = self.first[slot].astype(np.int64)
        if self.ps.n > _LEX_KEY_POINTS:  # set keys: not in row order
            hi, lo = _row_keys(quads, self.ps.n)
            order = np.lexsort((lo, hi))
            quads, first = quads[order], first[order]
        return quads, first


def _merge_sorted(
    arrays: tuple[np.ndarray, ...], where: np.ndarray, values: tuple[np.ndarray, ...]
) -> tuple[np.ndarray, ...]:
    """``np.insert(array, where, value)`` for aligned arrays, positions computed once
    (`where` sorted, as from ``searchsorted``)."""
    old = len(arrays[0])
    total = old + len(where)
    new_positions = where + np.arange(len(where), dtype=np.int64)
    is_new = np.zeros(total, dtype=bool)
    is_new[new_positions] = True
    is_old = ~is_new
    merged = []
    for array, value in zip(arrays, values, strict=True):
        out = np.empty(total, dtype=array.dtype)
        out[new_positions] = value
        out[is_old] = array
        merged.append(out)
    return tuple(merged)


#: Largest n for which ``((a n + b) n + c) n + d`` fits in int64 (n**4 < 2**63).
_LEX_KEY_POINTS = 55_108
#: Bound on ``n**4 * K`` for packing the iteration into the key (int64 range).
_PACKED_LIMIT = 2**63
#: Largest n for which the combinatorial key of a 4-set fits (C(n, 4) < 2**63).
_SET_KEY_POINTS = 121_977


def _keyed(n: int) -> bool:
    """Whether quads of n points have an int64 key (:func:`_quad_keys`)."""
    return n <= _SET_KEY_POINTS


def _quad_keys(rows: np.ndarray, n: int) -> np.ndarray:
    """One int64 key per canonical quad row (a, b, c, d), injective.

    Up to :data:`_LEX_KEY_POINTS` points it is ``((a n + b) n + c) n + d``,
    whose order is the rows' lexicographic order.  Up to
    :data:`_SET_KEY_POINTS` it is the rank of the vertex set {w < x < y < z}
    in the combinatorial number system, C(z, 4) + C(y, 3) + C(x, 2) + w,
    below C(n, 4) (a set of 4 points has one strictly convex cyclic order, so
    the set determines the canonical row).
    """
    wide = rows.astype(np.int64, copy=False)
    if n <= _LEX_KEY_POINTS:
        return ((wide[:, 0] * n + wide[:, 1]) * n + wide[:, 2]) * n + wide[:, 3]
    # canonical rows start with their smallest index: sort the other three
    w, b, c, d = wide.T
    low, high = np.minimum(b, c), np.maximum(b, c)
    x, rest = np.minimum(low, d), np.maximum(low, d)
    y, z = np.minimum(high, rest), np.maximum(high, rest)
    return _binomials(n, 4)[z] + _binomials(n, 3)[y] + _binomials(n, 2)[x] + w


def _lex_rows(keys: np.ndarray, n: int, dtype) -> np.ndarray:
    """The rows (a, b, c, d) of lexicographic keys ``((a n + b) n + c) n + d``."""
    rows = np.empty((len(keys), 4), dtype=dtype)
    rest = keys.copy()
    for column in (3, 2, 1):
        rest, rows[:, column] = np.divmod(rest, n)
    rows[:, 0] = rest
    return rows


def _binomials(n: int, k: int) -> np.ndarray:
    """C(v, k) for v = 0 .. n - 1 as int64 (exact: computed in Python ints)."""
    tables = _BINOMIALS.get(n)
    if tables is None:
        _BINOMIALS.clear()  # one point-set size at a time
        tables = _BINOMIALS[n] = {}
    if k not in tables:
        tables[k] = np.array([math.comb(v, k) for v in range(n)], dtype=np.int64)
    return tables[k]


_BINOMIALS: dict[int, dict[int, np.ndarray]] = {}


class _LexDistinctQuads(_Distinct):
    """:class:`_DistinctQuads` for point sets too large for an int64 quad key:
    the set is kept in lexicographic row order and re-sorted with each batch.

    A batch is merged once it holds as many rows as the distinct set (so the
    sorting work stays proportional to the rows seen, amortised) and memory
    stays about twice the distinct set, not K times an iteration.  Each new
    distinct quad is checked for validity once, when its batch is merged.
    Rows and iterations are stored as int32 (point indices below 2**31): the
    distinct set, mostly invalid quads, is the largest array of the stage.
    """

    def flush(self) -> None:
        if not self.pending:
            return
        clock = time.perf_counter()
        old = len(self.quads)
        rows = np.concatenate([self.quads] + [q for _, q in self.pending])
        label = np.concatenate(
            [self.first] + [np.full(len(q), i, dtype=np.int32) for i, q in self.pending]
        )
        self.pending, self.pending_rows = [], 0
        hi, lo = _row_keys(rows, self.ps.n)
        # stable: known quads (earlier iterations) first, then batch rows in iteration order
        order = np.lexsort((lo, hi))
        hi, lo = hi[order], lo[order]
        head = np.ones(len(order), dtype=bool)
        head[1:] = (hi[1:] != hi[:-1]) | (lo[1:] != lo[:-1])
        del hi, lo
        group = np.cumsum(head, dtype=np.int64) - 1
        heads = order[head]
        known = heads < old
        self.seconds_dedup += time.perf_counter() - clock

        clock = time.perf_counter()
        valid = np.empty(len(heads), dtype=bool)
        valid[known] = self.valid[heads[known]]
        valid[~known] = _empty_all(self.ps, rows[heads[~known]], self.executor)
        self.seconds_validity += time.perf_counter() - clock

        clock = time.perf_counter()
        batch = order >= old  # sorted positions holding rows of this batch
        row_valid = valid[group[batch]]
        row_label = label[order[batch]]
        row_new = head[batch] & row_valid  # first appearance (heads of new groups)
        self._tally(row_label[row_valid], row_label[~row_valid], row_label[row_new])
        self.quads, self.first, self.valid = rows[heads], label[heads], valid
        self.seconds_dedup += time.perf_counter() - clock

    def result(self) -> tuple[np.ndarray, np.ndarray]:
        """The valid quads (int64, rows in lexicographic order) and their first
        iterations."""
        return self.quads[self.valid].astype(np.int64), self.first[self.valid].astype(np.int64)


def _no_tetrahedra() -> dict[str, Any]:
    zero = {name: 0 for name in STAT_NAMES}
    zero.update(seconds_heights=0.0, seconds_cgal=0.0, seconds_projection=0.0)
    zero["quads_array"] = np.zeros((0, 4), dtype=np.int64)
    return zero


def _empty_all(ps: PointSet, quads: np.ndarray, executor: Executor | None) -> np.ndarray:
    """Exact emptiness of distinct quads, in chunks through `executor` if given."""
    if executor is None or len(quads) <= _VALIDITY_CHUNK:
        return empty_mask(ps, quads)
    chunks = [(ps, quads[k : k + _VALIDITY_CHUNK]) for k in range(0, len(quads), _VALIDITY_CHUNK)]
    return np.concatenate(list(executor.map(_empty_task, chunks)))


# ------------------------------------------------------------------ pairing


def pairing_candidates(points: Any) -> PairingCandidates:
    """Valid quads formed by two adjacent triangles of the 2D Delaunay triangulation.

    CGAL triangulates the float image of the points
    (:func:`~exactquads.geometry.image.float_image`: the points themselves below
    2**53, else a faithful stand-in, and then ``stats["image"]`` says which and
    the triangles are those of the stand-in); every union is then re-checked
    exactly: the two opposite vertices lie strictly on either side of the shared
    edge, the four points are in strictly convex position, and no other point
    lies in the closed quad.
    """
    door = CallerRows(points)
    ps = door.points
    clock = time.perf_counter()
    image = float_image(ps)
    if ps.n < 3:
        triangles = np.zeros((0, 3), dtype=np.int64)
    else:
        triangles = lifting_module.delaunay_triangles_2d(image.coordinates)
    cgal = time.perf_counter() - clock
    clock = time.perf_counter()
    t = len(triangles)
    # every edge (u < v) of every triangle, with its triangle and opposite vertex
    u = triangles[:, [0, 1, 2]].ravel()
    v = triangles[:, [1, 2, 0]].ravel()
    opposite = triangles[:, [2, 0, 1]].ravel()
    owner = np.repeat(np.arange(t), 3)
    low, high = np.minimum(u, v), np.maximum(u, v)
    order = np.lexsort((owner, high, low))
    low, high, opposite, owner = low[order], high[order], opposite[order], owner[order]
    shared = np.flatnonzero((low[1:] == low[:-1]) & (high[1:] == high[:-1]))
    a, b = low[shared], high[shared]
    c, d = opposite[shared], opposite[shared + 1]
    pairs = np.column_stack([owner[shared], owner[shared + 1]])
    separated = (orient2d(ps, a, b, c).astype(np.int16) * orient2d(ps, a, b, d)) < 0
    convex, ordered = convex_quads(ps, np.column_stack([a, c, b, d]))
    keep = np.flatnonzero(separated & convex)
    valid = empty_mask(ps, ordered[keep])
    keep = keep[valid]
    pairs, quads = pairs[keep], ordered[keep]
    order = np.lexsort((pairs[:, 1], pairs[:, 0]))
    stats = {
        "image": image.kind,
        "triangles": t,
        "adjacent": len(shared),
        "convex": int((separated & convex).sum()),
        "valid": len(keep),
        "seconds_cgal": cgal,
        "seconds_exact": time.perf_counter() - clock,
    }
    return PairingCandidates(
        triangles=door.caller(triangles),
        pairs=pairs[order],
        quads=door.caller(quads[order]),
        stats=stats,
    )


# ------------------------------------------------------------------ sources


#: What a candidate source is: ``function(ps, lifting)`` of a
#: :class:`~exactquads.geometry.points.PointSet` and a :class:`Lifting` returns
#: a :class:`CandidateResult` (taken as it is: only from quads already checked)
#: or an ``(m, 4)`` array of point rows, which :func:`checked_candidates` filters.
SourceFunction = Callable[[PointSet, Lifting], "CandidateResult | np.ndarray"]


@dataclass(frozen=True)
class CandidateSource:
    """A candidate source with its name and whether it draws liftings (``lifts``:
    then ``iterations``, ``seed``, heights and an executor matter to it)."""

    name: str
    function: SourceFunction
    lifts: bool
    description: str = ""


#: The candidate sources by name, the choices of ``candidates=``;
#: :func:`register_source` adds one.
SOURCES: dict[str, CandidateSource] = {}


def register_source(
    name: str, function: SourceFunction, *, lifts: bool, description: str = ""
) -> CandidateSource:
    """Make ``function`` (see :data:`SourceFunction`) available as ``candidates=name``.

    ``lifts`` says whether it draws liftings; ``description`` is one line for
    help texts.  Registering a name again replaces the source.
    """
    if not isinstance(name, str) or not name:
        raise InputError(f"a candidate source's name must be a non-empty string, got {name!r}")
    if not callable(function):
        raise InputError(f"candidate source {name!r} must be callable, got {function!r}")
    source = CandidateSource(name, function, bool(lifts), description)
    SOURCES[name] = source
    return source


def candidate_source(spec: str | SourceFunction) -> CandidateSource:
    """The source given by registered name, or a callable as an unregistered source."""
    if callable(spec):
        return CandidateSource(getattr(spec, "__name__", repr(spec)), spec, lifts=True)
    if isinstance(spec, str) and spec in SOURCES:
        return SOURCES[spec]
    raise InputError(
        f"candidates must be one of {', '.join(map(repr, SOURCES))} or a callable "
        f"source(ps, lifting); got {spec!r}"
    )


def candidate_quads(
    points: Any,
    *,
    candidates: str | SourceFunction = "tetra",
    lifting: Lifting | None = None,
    **options: Any,
) -> CandidateResult:
    """Valid candidate quads from a source: a name of :data:`SOURCES` or a callable.

    The built-in sources: "tetra" is :func:`tetra_candidates`; "pairing" the
    DT pairs of :func:`pairing_candidates` (first_iteration -1, no
    iterations); "both" their union (a quad found by both keeps its first
    iteration); "all" every valid quad
    (:func:`exactquads.quads.allquads.all_valid_quads`, first_iteration -1; at
    most 200 points and :data:`MAX_ALL_QUADS` quads), the candidate set no
    lifting can improve on.  ``lifting`` and ``options`` (:class:`Lifting`'s
    fields as keywords) say how a source that lifts draws its liftings.
    """
    source = candidate_source(candidates)
    door = CallerRows(points)
    found = source.function(door.points, _lifting(lifting, options))
    if not isinstance(found, CandidateResult):
        found = checked_candidates(door.points, found)
    return _to_caller(door, found)


def checked_candidates(points: Any, quads: Any) -> CandidateResult:
    """The distinct valid quads among ``quads`` (rows of 4 point indices, any
    order), decided exactly, as the result of a source without liftings.

    Rows that are not 4 points in strictly convex position, or whose closed
    quad holds another point, are dropped (a source only proposes);
    ``stats["totals"]["candidates"]`` counts the rows proposed.
    """
    door = CallerRows(points)
    ps = door.points
    clock = time.perf_counter()
    rows = door.distinct(door.rows(quads, 4, what="candidate quad"))
    convex, ordered = convex_quads(ps, rows)
    ordered = ordered[convex]
    ordered = ordered[empty_mask(ps, ordered)].astype(np.int64)
    distinct = np.unique(ordered, axis=0).reshape(-1, 4)
    found = _fixed_source(ps, distinct, {"checked": time.perf_counter() - clock})
    found.stats["totals"]["candidates"] = len(rows)
    return _to_caller(door, found)


def _to_caller(door: CallerRows, found: CandidateResult) -> CandidateResult:
    """`found` (on the distinct points) in the caller's indices."""
    if not door.mapped:
        return found
    pairing = found.pairing
    if pairing is not None:
        pairing = replace(
            pairing, triangles=door.caller(pairing.triangles), quads=door.caller(pairing.quads)
        )
    return replace(found, quads=door.caller(found.quads), pairing=pairing)


def _pairing_source(ps: PointSet, lifting: Lifting) -> CandidateResult:
    pairing = pairing_candidates(ps)
    timings = {
        "cgal_2d": pairing.stats["seconds_cgal"],
        "pairing": pairing.stats["seconds_exact"],
    }
    return _fixed_source(ps, _sorted_rows(pairing.quads, ps.n), timings, pairing)


def _all_source(ps: PointSet, lifting: Lifting) -> CandidateResult:
    from exactquads.quads.allquads import all_valid_quads

    clock = time.perf_counter()
    quads = all_valid_quads(ps, max_points=200)  # beyond, their graph exceeds MAX_ALL_QUADS
    if len(quads) > MAX_ALL_QUADS:
        raise InputError(
            f'candidates="all": these {ps.n} points have {len(quads)} valid quads, more '
            f"than {MAX_ALL_QUADS} (their intersection graph would not fit in memory); "
            'use "tetra" or "both"'
        )
    return _fixed_source(ps, quads, {"allquads": time.perf_counter() - clock})


def _both_source(ps: PointSet, lifting: Lifting) -> CandidateResult:
    found = tetra_candidates(ps, lifting)
    pairing = pairing_candidates(ps)
    union = np.concatenate([found.quads, pairing.quads])
    first = np.concatenate([found.first_iteration, np.full(len(pairing.quads), -1)])
    hi, lo = _row_keys(union, ps.n)
    order = np.lexsort((lo, hi))  # stable: the tetra copy of a shared quad comes first
    keep = np.ones(len(order), dtype=bool)
    keep[1:] = (hi[order][1:] != hi[order][:-1]) | (lo[order][1:] != lo[order][:-1])
    stats = dict(found.stats)
    stats["timings"] = dict(
        found.timings, cgal_2d=pairing.stats["seconds_cgal"], pairing=pairing.stats["seconds_exact"]
    )
    stats["totals"] = dict(
        found.stats["totals"],
        valid=int(keep.sum()),
        valid_per_point=int(keep.sum()) / max(ps.n, 1),
        pairing_only=int((first[order][keep] == -1).sum()),
    )
    stats["pairing"] = pairing.stats
    return CandidateResult(
        quads=union[order[keep]], first_iteration=first[order[keep]], stats=stats, pairing=pairing
    )


register_source(
    "tetra", tetra_candidates, lifts=True, description="projected tetrahedra of random liftings"
)
register_source(
    "pairing", _pairing_source, lifts=False, description="unions of two adjacent Delaunay triangles"
)
register_source("both", _both_source, lifts=True, description="tetra and pairing together")
register_source("all", _all_source, lifts=False, description="every valid quad (small sets only)")


def _fixed_source(
    ps: PointSet, quads: np.ndarray, timings: dict[str, float], pairing=None
) -> CandidateResult:
    """The CandidateResult of a source without liftings (first_iteration -1)."""
    stats = {
        "iterations": [],
        "totals": {
            "points": ps.n,
            "candidates": len(quads),
            "valid": len(quads),
            "valid_per_point": len(quads) / max(ps.n, 1),
        },
        "timings": timings,
    }
    if pairing is not None:
        stats["pairing"] = pairing.stats
    first = np.full(len(quads), -1, dtype=np.int64)
    return CandidateResult(quads=quads, first_iteration=first, stats=stats, pairing=pairing)


def _sorted_rows(quads: np.ndarray, n: int) -> np.ndarray:
    hi, lo = _row_keys(quads, n)
    return quads[np.lexsort((lo, hi))]
