"""Test helpers for code that quadrangulates, meshes or intersects segments.

The exact checkers of exactquads as assertions, in the style of
:mod:`numpy.testing`: each passes silently on a right answer and raises
:class:`AssertionError` naming the first problems (their kind, the rows of
the answer and the points or segments involved, with exact coordinates).

- :func:`assert_valid_quadrangulation`: a partial convex quadrangulation
  (:func:`exactquads.certify`);
- :func:`assert_valid_mesh`: quads and triangles forming a conforming mesh of
  the convex hull (:func:`exactquads.certify` in mesh mode);
- :func:`assert_segment_intersections`: a list of intersecting segment pairs
  and their relations (the exact sweep :mod:`exactquads.geometry.sweep`).

:mod:`exactquads.testing.strategies` holds hypothesis strategies for the
inputs that break float64 code (it needs the extra ``exactquads[testing]``;
importing this module does not import hypothesis).  docs/testing.md shows
both at work on a float64 implementation.

Points are anything :func:`exactquads.as_point_set` reads; the answers are
rows of indices into them.  An answer that is not rows of integers fails the
assertion; points or segments that cannot be read raise
:class:`~exactquads.errors.InputError`, since then the test, not the answer,
is wrong.

Examples
--------
>>> square = [(0, 0), (4, 0), (4, 4), (0, 4), (1, 2)]
>>> assert_valid_quadrangulation(square, [[0, 1, 2, 4]])
>>> assert_valid_quadrangulation(square, [[0, 1, 2, 3]])
Traceback (most recent call last):
...
AssertionError: Not a valid partial convex quadrangulation of 5 points (1 quad)
1 problem: point_inside 1
 point_inside: point 4 is inside quad row 0
    quad row 0 = [0, 1, 2, 3]: (0, 0) (4, 0) (4, 4) (0, 4)
    point 4 = (1, 2)
>>> segments = [[0, 0, 2, 2], [0, 2, 2, 0]]
>>> assert_segment_intersections(segments, [(0, 1, "cross")])
>>> assert_segment_intersections(segments, [(0, 1, "touch")])
Traceback (most recent call last):
...
AssertionError: Wrong intersections of 2 segments (the exact sweep finds 1 pair, 1 claimed)
1 problem: wrong_relation 1
 wrong_relation: claim row 0 says segments 0 and 1 touch; they cross at (1, 1)
    segment 0 = (0, 0)-(2, 2)
    segment 1 = (0, 2)-(2, 0)
"""

from __future__ import annotations

from collections.abc import Iterable
from fractions import Fraction
from importlib import import_module
from typing import Any

import numpy as np

from exactquads.certificate import CertificateReport, Problem, certify
from exactquads.errors import InputError
from exactquads.geometry.points import PointSet, as_point_set, to_fraction
from exactquads.geometry.sweep import Relation, SegmentPair, intersections

__all__ = [
    "assert_segment_intersections",
    "assert_valid_mesh",
    "assert_valid_quadrangulation",
]

#: How many problems an assertion message describes (all are counted).
SHOWN = 3


def __getattr__(name: str) -> Any:
    if name == "strategies":  # hypothesis only when asked for
        return import_module("exactquads.testing.strategies")
    raise AttributeError(f"module 'exactquads.testing' has no attribute {name!r}")


def assert_valid_quadrangulation(
    points: Any, quads: Any, *, strict_duplicates: bool = False
) -> None:
    """Assert that `quads` is a partial convex quadrangulation of `points`.

    Every row names 4 distinct points in strictly convex position (in any
    order), no other point lies in the closed quad, no two rows are the same
    quad, and interiors are pairwise disjoint; checked exactly by
    :func:`exactquads.certify`.

    Parameters
    ----------
    points
        The input: anything :func:`exactquads.as_point_set` reads.
    quads
        (m, 4) indices into `points`, as the code under test returned them.
    strict_duplicates
        Points given more than once (equal exact values at several indices)
        are one point, as everywhere in exactquads, and a row may name any of
        the copies.  With ``strict_duplicates=True`` the answer must also name
        each point by one index only: rows using two indices of equal points
        fail (kind ``duplicate_point``), since elements that share a vertex
        must share its index for the answer to be a connected mesh.

    Raises
    ------
    AssertionError
        Naming the first problems: kind, rows, points and their coordinates.
    InputError
        If `points` cannot be read.
    """
    ps = as_point_set(points)
    report = _certify(ps, quads)
    extra = _duplicate_points(ps, [("quad", quads)]) if strict_duplicates else []
    if report.valid and not extra:
        return
    header = (
        f"Not a valid partial convex quadrangulation of {_plural(ps.n_input, 'point')} "
        f"({_plural(report.quads, 'quad')})"
    )
    answer = {"quad": quads}
    raise AssertionError(
        _message(header, report.counts, extra, report.problems + extra, ps, answer)
    )


def assert_valid_mesh(
    points: Any, quads: Any, triangles: Any, *, strict_duplicates: bool = False
) -> None:
    """Assert that `quads` and `triangles` form a conforming mesh of the convex hull.

    Each element is valid (strictly convex, or a proper triangle, and empty
    in the closed sense, so no point lies inside an edge and the mesh has no
    T-junctions), interiors are pairwise disjoint, the union is the convex
    hull and every point of `points` is a vertex; checked exactly by
    :func:`exactquads.certify` in mesh mode.  `strict_duplicates` as in
    :func:`assert_valid_quadrangulation`.

    Examples
    --------
    >>> square = [(0, 0), (1, 0), (1, 1), (0, 1), (2, 0)]
    >>> assert_valid_mesh(square, [[0, 1, 2, 3]], [[1, 4, 2]])
    >>> assert_valid_mesh(square, [[0, 1, 2, 3]], [])
    Traceback (most recent call last):
    ...
    AssertionError: Not a valid conforming mesh of 5 points (1 quad, 0 triangles)
    2 problems: unused_point 1, area_mismatch 1
     unused_point: point 4 is not a vertex of any element
        point 4 = (2, 0)
     area_mismatch: elements cover doubled area 2, the convex hull 3: ...
    """
    ps = as_point_set(points)
    if triangles is None:
        raise InputError("assert_valid_mesh needs triangles (use [] for none)")
    report = _certify(ps, quads, triangles)
    elements = [("quad", quads), ("triangle", triangles)]
    extra = _duplicate_points(ps, elements) if strict_duplicates else []
    if report.mesh_valid and not extra:
        return
    header = (
        f"Not a valid conforming mesh of {_plural(ps.n_input, 'point')} "
        f"({_plural(report.quads, 'quad')}, {_plural(report.triangles or 0, 'triangle')})"
    )
    answer = {"quad": quads, "triangle": triangles}
    raise AssertionError(
        _message(header, report.counts, extra, report.problems + extra, ps, answer)
    )


def assert_segment_intersections(segments: Any, pairs: Iterable[Any]) -> None:
    """Assert that `pairs` are exactly the intersecting pairs of `segments`.

    Parameters
    ----------
    segments
        (s, 4) rows ``x1 y1 x2 y2`` of exact numbers (what
        :func:`exactquads.geometry.sweep.intersections` reads).
    pairs
        The claim: rows ``(i, j, relation)``, or ``(i, j)`` to leave the
        relation unchecked, one per intersecting pair in any order (``i`` and
        ``j`` either way round).  A relation is ``"cross"`` (one common point
        inside both), ``"touch"`` (one common point, an endpoint of at least
        one) or ``"overlap"`` (collinear, sharing a piece of positive length),
        as a string or a :class:`~exactquads.geometry.sweep.Relation`.

    Raises
    ------
    AssertionError
        Naming the first problems: ``bad_claim`` (not a row of two indices
        and a relation), ``repeated_pair``, ``not_intersecting``,
        ``wrong_relation``, ``missing_pair``; each with the segments and the
        exact common points.
    InputError
        If `segments` cannot be read.
    """
    truth = intersections(segments)
    count = truth.stats["segments"]
    known = {(pair.first, pair.second): pair for pair in truth.pairs}
    claimed: dict[tuple[int, int], int] = {}
    problems: list[tuple[str, str, tuple[int, ...]]] = []
    rows = 0
    for row, claim in enumerate(pairs):
        rows += 1
        parsed = _claim(claim, count)
        if isinstance(parsed, str):
            problems.append(("bad_claim", f"claim row {row} = {claim!r}: {parsed}", ()))
            continue
        key, relation = parsed
        i, j = key
        if key in claimed:
            text = f"claim rows {claimed[key]} and {row} both name segments {i} and {j}"
            problems.append(("repeated_pair", text, key))
            continue
        claimed[key] = row
        pair = known.get(key)
        if pair is None:
            problems.append(
                ("not_intersecting", f"claim row {row}: segments {i} and {j} do not meet", key)
            )
        elif relation is not None and relation != pair.relation:
            problems.append(
                (
                    "wrong_relation",
                    f"claim row {row} says segments {i} and {j} {relation}; they {_where(pair)}",
                    key,
                )
            )
    for key, pair in known.items():
        if key not in claimed:
            text = f"segments {key[0]} and {key[1]} {_where(pair)}: not claimed"
            problems.append(("missing_pair", text, key))
    if not problems:
        return
    counts: dict[str, int] = {}
    for kind, _, _ in problems:
        counts[kind] = counts.get(kind, 0) + 1
    array = segments if isinstance(segments, np.ndarray) else np.asarray(segments, dtype=object)
    array = array.reshape(-1, 4)
    lines = [
        f"Wrong intersections of {_plural(count, 'segment')} (the exact sweep finds "
        f"{_plural(len(known), 'pair')}, {rows} claimed)",
        _counted(counts),
    ]
    for kind, text, involved in problems[:SHOWN]:
        lines.append(f" {kind}: {text}")
        for k in involved:
            x1, y1, x2, y2 = (_show(to_fraction(v)) for v in array[k].tolist())
            lines.append(f"    segment {k} = ({x1}, {y1})-({x2}, {y2})")
    if len(problems) > SHOWN:
        lines.append(f" ... and {len(problems) - SHOWN} more")
    raise AssertionError("\n".join(lines))


# ------------------------------------------------------------------ helpers


def _certify(ps: PointSet, quads: Any, triangles: Any = None) -> CertificateReport:
    """certify, with an answer that is not rows of indices failing the assertion
    (the points are read already, so an InputError here is the answer's)."""
    try:
        return certify(ps, quads, triangles=triangles, max_problems=SHOWN + 1)
    except InputError as error:
        raise AssertionError(f"The answer is not rows of point indices: {error}") from None


def _duplicate_points(ps: PointSet, elements: list[tuple[str, Any]]) -> list[Problem]:
    """`duplicate_point` problems: equal points used through different indices."""
    used: dict[int, list[tuple[str, int]]] = {}
    for element, rows in elements:
        for r, row in enumerate(_table(rows, element).tolist()):
            for v in row:
                if isinstance(v, (int, np.integer)) and 0 <= v < ps.n_input:
                    used.setdefault(int(v), []).append((element, r))
    problems = []
    for group in ps.merged:
        named = [i for i in group if i in used]
        if len(named) > 1:
            rows = sorted({where for i in named for where in used[i]})
            text = ", ".join(f"{element} row {r}" for element, r in rows)
            problems.append(
                Problem(
                    "duplicate_point",
                    (),
                    f"points {', '.join(map(str, named))} are equal and used through more "
                    f"than one index, by {text} (strict_duplicates)",
                    "mesh",
                    tuple(named),
                )
            )
    return problems


def _message(
    header: str,
    counts: dict[str, int],
    extra: list[Any],
    problems: list[Any],
    ps: PointSet,
    answer: dict[str, Any],
) -> str:
    counts = dict(counts)
    for problem in extra:
        counts[problem.kind] = counts.get(problem.kind, 0) + 1
    lines = [header, _counted(counts)]
    for problem in problems[:SHOWN]:
        lines.append(f" {problem.kind}: {problem.message}")
        elements = ("quad", "triangle") if problem.element == "mixed" else (problem.element,)
        shown: set[Any] = set()
        for k, r in enumerate(problem.rows):
            element = elements[min(k, len(elements) - 1)]
            if element in answer:
                text, indices = _row_text(ps, element, answer[element], r)
                lines.append(f"    {text}")
                shown.update(indices)
        for p in problem.points:
            if p not in shown:
                lines.append(f"    point {p} = {_point_text(ps, p)}")
    total = sum(counts.values())
    if total > SHOWN:
        lines.append(f" ... and {total - SHOWN} more")
    return "\n".join(lines)


def _row_text(ps: PointSet, element: str, rows: Any, r: int) -> tuple[str, list[Any]]:
    row = _table(rows, element)[r].tolist()
    indices = [int(v) if isinstance(v, (int, np.integer)) else v for v in row]
    corners = " ".join(_point_text(ps, v) for v in indices)
    return f"{element} row {r} = {indices}: {corners}", indices


def _table(rows: Any, element: str) -> np.ndarray:
    """The answer's rows of one element type as an object array (certify checked it)."""
    return np.asarray(rows, dtype=object).reshape(-1, 4 if element == "quad" else 3)


def _point_text(ps: PointSet, index: Any) -> str:
    if not isinstance(index, (int, np.integer)) or not 0 <= index < ps.n_input:
        return "(no such point)"
    x, y = ps.to_exact(int(ps.inverse[index]))
    return f"({_show(x)}, {_show(y)})"


def _show(value: Fraction) -> str:
    """An exact short text: the float's repr when a float holds the value, else p/q."""
    if value.denominator == 1:
        return str(value.numerator)
    if abs(value) < 2.0**1000 and Fraction(float(value)) == value:
        return repr(float(value))
    return str(value)


def _where(pair: SegmentPair) -> str:
    start = f"({_show(pair.start[0])}, {_show(pair.start[1])})"
    if pair.relation == Relation.OVERLAP:
        end = f"({_show(pair.end[0])}, {_show(pair.end[1])})"
        return f"overlap from {start} to {end}"
    return f"{pair.relation} at {start}"


def _claim(claim: Any, count: int) -> tuple[tuple[int, int], Relation | None] | str:
    """A claim row read as ((i, j) with i < j, relation or None), or what is wrong."""
    if isinstance(claim, (str, bytes)):
        return "not a row (i, j) or (i, j, relation)"
    try:
        values = list(claim)
    except TypeError:
        return "not a row (i, j) or (i, j, relation)"
    if len(values) not in (2, 3):
        return "not a row (i, j) or (i, j, relation)"
    i, j = values[:2]
    if not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in (i, j)):
        return "segment indices must be integers"
    if not (0 <= i < count and 0 <= j < count) or i == j:
        return f"needs two different segment indices in 0..{count - 1}"
    relation = None
    if len(values) == 3:
        name = getattr(values[2], "name", values[2])
        try:
            relation = Relation(str(name).lower())
        except ValueError:
            return "the relation must be 'cross', 'touch' or 'overlap'"
    return (min(int(i), int(j)), max(int(i), int(j))), relation


def _counted(counts: dict[str, int]) -> str:
    total = sum(counts.values())
    return f"{_plural(total, 'problem')}: {', '.join(f'{k} {v}' for k, v in counts.items())}"


def _plural(count: int, word: str) -> str:
    return f"{count} {word}{'' if count == 1 else 's'}"
