"""The lifting loop, the source "tetra" (step 1 of Algorithm QUADs).

Each iteration lifts the points to random heights in (0, c) (c the
closest-pair distance), asks CGAL for the 3D Delaunay tetrahedra
(:mod:`exactquads.quads.cgal`) and projects them back to the plane
(:mod:`exactquads.quads.projection`).  The strictly convex quads of all
iterations are deduplicated and each distinct quad is checked for validity
once, exactly (:mod:`exactquads.quads.distinct`).  CGAL works on rounded
doubles, so it only *proposes*: rounding can cost quads, never correctness.

Indices are rows of the points as the caller passed them (the notes of
:mod:`exactquads.quads.validity`): for raw points with duplicates, the first
row of each distinct point; for a :class:`~exactquads.geometry.points.PointSet`,
its rows (distinct points; the caller's are ``ps.original[...]``).

Examples
--------
>>> from exactquads.geometry.points import as_point_set
>>> grid = as_point_set([(x, y) for x in range(4) for y in range(4)])
>>> found = tetra_candidates(grid, iterations=3, seed=1)
>>> bool(found.quads.shape[0] > 0), found.quads.shape[1]
(True, 4)
>>> [sorted(s) for s in found.per_iteration[:1]] == [sorted(STAT_NAMES)]
True
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, replace
from fractions import Fraction
from functools import partial
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.image import float_image
from exactquads.geometry.points import PointSet, index_rows
from exactquads.plugins import Plugin, as_executor, law_heights
from exactquads.quads import adaptive
from exactquads.quads.candidate_result import CandidateResult, to_caller
from exactquads.quads.cgal import read_tetrahedra, warn_slow
from exactquads.quads.classification import Projection
from exactquads.quads.closest_pair import closest_pair_squared
from exactquads.quads.distinct import distinct_quads
from exactquads.quads.lifting import HEIGHT_LAWS, height_law
from exactquads.quads.projection import project
from exactquads.quads.validity import CallerRows
from exactquads.quads.vertex_rows import RowIndex
from exactquads.seeds import Seed, seed_sequence

__all__ = ["STAT_NAMES", "Lifting", "as_lifting", "tetra_candidates"]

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


def as_lifting(lifting: Lifting | None, options: dict[str, Any]) -> Lifting:
    """`lifting` with `options` (Lifting's fields as keywords) replacing its fields."""
    if lifting is None:
        return Lifting(**options)
    if not isinstance(lifting, Lifting):
        raise InputError(f"lifting must be a Lifting, got {lifting!r}")
    return replace(lifting, **options) if options else lifting


def _closest_distance(ps: PointSet, xy: np.ndarray) -> float:
    """c: distance of the closest pair of `xy`, the image CGAL sees of `ps`."""
    squared = closest_pair_squared(ps.ints if xy is ps.floats else xy.astype(np.int64))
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
        plugin, function = law
        drawn = plugin.call(function, xy, c, np.random.default_rng(seed))
        heights = drawn if plugin.builtin else law_heights(plugin, drawn, ps.n)
    xyz = np.column_stack([xy, heights])
    lifted = time.perf_counter()
    tetrahedra, slow = read_tetrahedra(xyz, index)
    built = time.perf_counter()
    kinds, quads = project(ps, _trusted_rows(tetrahedra, ps.n))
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


def _trusted_rows(rows: np.ndarray, n: int) -> np.ndarray:
    """Rows from :mod:`exactquads.quads.cgal`, checked in two reductions (no copy);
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
            values = np.asarray(values)
            if values.dtype.kind not in "biuf":  # complex heights are refused, not cast
                raise TypeError(values.dtype)
            values = values.astype(np.float64)
        except (TypeError, ValueError):
            raise InputError(f"heights[{k}]: not an array of real numbers") from None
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
    drawn = as_lifting(lifting, options)
    door = CallerRows(points)
    ps = door.points
    scale = _check_scale(drawn.height_scale)
    law, law_name = None, None
    if _is_law(drawn.heights):
        law_name, function = height_law("uniform" if drawn.heights is None else drawn.heights)
        named = HEIGHT_LAWS.get(law_name) is function or isinstance(function, adaptive.AdaptiveLaw)
        law = (Plugin.of("height law", function, law_name if named else None), function)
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

    executor, progress = as_executor(drawn.executor), drawn.progress
    distinct = distinct_quads(ps, count, executor)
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
        index = RowIndex(xy)  # CGAL vertex -> row, shared by the liftings
        shipped = None if xy is ps.floats else xy
        mapper = map if executor is None else executor.map
        for span, round_law in adaptive.rounds(law, count, partial(_found, ps, distinct)):
            tasks = [
                (ps, shipped, seeds[i], height_arrays[i], round_law, c * scale, index) for i in span
            ]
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
    per_iteration = _per_iteration(results, tallies)
    for stage in ("heights", "cgal", "projection"):
        timings[stage] = sum(r[f"seconds_{stage}"] for r in results)
    slow = sum(r["slow_reads"] for r in results)
    if slow:
        warn_slow("tetra_candidates", slow)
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
        "heights": "caller" if law is None else law_name,
    }
    found = CandidateResult(quads=valid_quads, first_iteration=valid_first, stats=stats)
    return to_caller(door, found)


def _found(ps: PointSet, distinct: Any, liftings: int) -> adaptive.Found:
    """What an adaptive law reads before a round: the distinct valid quads so far."""
    distinct.flush()
    quads, first = distinct.result()
    return adaptive.Found(ps, quads, first, liftings)


def _per_iteration(
    results: list[dict[str, Any]], tallies: dict[str, np.ndarray]
) -> list[dict[str, Any]]:
    """Each lifting's statistics (keys :data:`STAT_NAMES`): its own counts and
    seconds, and the distinct set's tallies of its quads."""
    per_iteration = []
    for i, result in enumerate(results):
        row = {name: result[name] for name in STAT_NAMES if name in result}
        row.update({name: int(values[i]) for name, values in tallies.items()})
        per_iteration.append({name: row[name] for name in STAT_NAMES})
    return per_iteration


def _no_tetrahedra() -> dict[str, Any]:
    zero = {name: 0 for name in STAT_NAMES}
    zero.update(seconds_heights=0.0, seconds_cgal=0.0, seconds_projection=0.0)
    zero["quads_array"] = np.zeros((0, 4), dtype=np.int64)
    return zero
