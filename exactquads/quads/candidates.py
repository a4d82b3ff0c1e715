"""Candidate sources behind one registry: :data:`SOURCES` by name, the choices
of ``candidates=``; :func:`register_source` adds one and :func:`candidate_quads`
runs one.

The built-in sources: "tetra", the projected tetrahedra of random liftings
(:mod:`exactquads.quads.tetra`); "pairing", the unions of two adjacent
Delaunay triangles (:mod:`exactquads.quads.pairs`); "both" their union; "all"
every valid quad of a small set (:mod:`exactquads.quads.allquads`).  Sources
always work on a PointSet; what a source proposes as rows is checked exactly
(:func:`checked_candidates`).

Examples
--------
>>> from exactquads.geometry.points import as_point_set
>>> grid = as_point_set([(x, y) for x in range(4) for y in range(4)])
>>> found = candidate_quads(grid, candidates="pairing")
>>> found.quads.shape[1], bool((found.first_iteration == -1).all())
(4, True)
>>> [name for name, source in SOURCES.items() if source.tiled]
['tetra', 'pairing', 'both']
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.points import PointSet, index_rows
from exactquads.geometry.predicates import convex_quads
from exactquads.plugins import Plugin, own
from exactquads.quads.candidate_result import CandidateResult, to_caller
from exactquads.quads.pairs import pairing_candidates
from exactquads.quads.quadkeys import row_keys
from exactquads.quads.tetra import Lifting, as_lifting, tetra_candidates
from exactquads.quads.validity import CallerRows, empty_mask

__all__ = [
    "MAX_ALL_QUADS",
    "SOURCES",
    "CandidateSource",
    "SourceFunction",
    "candidate_quads",
    "candidate_source",
    "checked_candidates",
    "register_source",
]

#: candidates="all" refuses sets with more valid quads: their intersection graph
#: is dense (extreme(100): 9,587 quads, 15.6 M overlapping pairs; double_circle(40):
#: 78,220 quads, far beyond memory).
MAX_ALL_QUADS = 15_000


#: What a candidate source is: ``function(ps, lifting)`` of a
#: :class:`~exactquads.geometry.points.PointSet` and a :class:`Lifting` returns
#: a :class:`CandidateResult` (taken as it is: only from quads already checked)
#: or an ``(m, 4)`` array of point rows, which :func:`checked_candidates` filters.
SourceFunction = Callable[[PointSet, Lifting], "CandidateResult | np.ndarray"]


@dataclass(frozen=True)
class CandidateSource:
    """A candidate source with its name, whether it draws liftings (``lifts``:
    then ``iterations``, ``seed``, heights and an executor matter to it) and
    whether tiled QUADs can run it inside each tile on the tile's own points
    (``tiled``)."""

    name: str
    function: SourceFunction
    lifts: bool
    description: str = ""
    tiled: bool = False


#: The candidate sources by name, the choices of ``candidates=``;
#: :func:`register_source` adds one.
SOURCES: dict[str, CandidateSource] = {}


def register_source(
    name: str,
    function: SourceFunction,
    *,
    lifts: bool,
    description: str = "",
    tiled: bool = False,
) -> CandidateSource:
    """Make ``function`` (see :data:`SourceFunction`) available as ``candidates=name``.

    ``lifts`` says whether it draws liftings, ``tiled`` whether tiled QUADs may
    run it in each tile; ``description`` is one line for help texts.
    Registering a name again replaces the source.
    """
    if not isinstance(name, str) or not name:
        raise InputError(f"a candidate source's name must be a non-empty string, got {name!r}")
    if not callable(function):
        raise InputError(f"candidate source {name!r} must be callable, got {function!r}")
    source = CandidateSource(name, function, bool(lifts), description, bool(tiled))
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
    registered = SOURCES.get(source.name) is source
    plugin = Plugin.of("candidate source", source.function, source.name if registered else None)
    found = plugin.call(source.function, door.points, as_lifting(lifting, options))
    if not isinstance(found, CandidateResult):
        with plugin.checking(found, _ROWS):
            found = checked_candidates(door.points, found)
    elif not plugin.builtin:  # a plugin's result holds only valid quads, or is refused
        found = _checked_result(plugin, door.points, found)
    return to_caller(door, found)


#: What a candidate source returns.
_ROWS = "an (m, 4) integer array of point indices or a CandidateResult of valid quads"


def _checked_result(plugin: Plugin, ps: PointSet, found: CandidateResult) -> CandidateResult:
    """A plugin's CandidateResult: distinct valid quads in the library's row form
    (counter-clockwise, smallest index first, sorted), one first iteration each."""
    with plugin.checking(found, _ROWS):
        rows = index_rows(found.quads, 4, count=ps.n, what="candidate quad")
        first = np.asarray(found.first_iteration)
        if first.shape != (len(rows),) or (first.size and first.dtype.kind not in "iu"):
            raise InputError(f"first_iteration of shape {first.shape}, expected ({len(rows)},)")
        if not isinstance(found.stats, dict) or not isinstance(found.stats.get("totals"), dict):
            raise InputError("stats without a 'totals' dict")
        valid = checked_candidates(ps, rows).quads
        if len(valid) != len(rows) or not np.array_equal(valid, rows):
            raise InputError(
                f"{len(rows) - len(valid)} of its {len(rows)} rows are not distinct valid "
                "quads, counter-clockwise from the smallest index, in sorted order"
            )
    return found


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
    return to_caller(door, found)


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
    hi, lo = row_keys(union, ps.n)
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
    "tetra",
    own(tetra_candidates),
    lifts=True,
    description="projected tetrahedra of random liftings",
    tiled=True,
)
register_source(
    "pairing",
    own(_pairing_source),
    lifts=False,
    description="unions of two adjacent Delaunay triangles",
    tiled=True,
)
register_source(
    "both", own(_both_source), lifts=True, description="tetra and pairing together", tiled=True
)
register_source(
    "all", own(_all_source), lifts=False, description="every valid quad (small sets only)"
)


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
    hi, lo = row_keys(quads, n)
    return quads[np.lexsort((lo, hi))]
