"""The kit's assertions: the exact checker's verdict as an AssertionError that
names the problems in the caller's units and ends with a snippet re-running it.

Who is at fault decides the exception: a wrong *answer* (rows that are not
index rows, a ragged row, an index out of range, an invalid element) fails the
assertion with :class:`AssertionError`, the row named; a wrong *call* (points
or segments that cannot be read, a bad option) raises
:class:`~exactquads.errors.InputError`.

Flat and tiny sets.  Fewer than 4 distinct points, or collinear ones, have no
convex quad: the only valid quadrangulation is ``[]``.  A flat set (all points
on one line, one or two distinct points included) has a hull of area 0: the
only valid mesh or triangulation has no elements (and then every point counts
as used).  Equal points are one point everywhere.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from fractions import Fraction
from typing import Any

import numpy as np

from exactquads.certificate import CertificateReport, Problem, certify, hull
from exactquads.errors import InputError
from exactquads.geometry.sweep import Relation, SegmentPair, intersections
from exactquads.testing.caller import CallerPoints, exact_text, listed, value_text
from exactquads.testing.coverage import coverage_gaps
from exactquads.testing.reproduce import snippet

__all__ = [
    "SHOWN",
    "assert_segment_intersections",
    "assert_valid_mesh",
    "assert_valid_quadrangulation",
    "assert_valid_triangulation",
    "convex_hull",
]

#: How many problems an assertion message describes (all are counted).
SHOWN = 3

_FLAT = "the points are collinear: their hull has area 0, so the only valid {} has no elements"


def assert_valid_quadrangulation(
    points: Any, quads: Any, *, strict_duplicates: bool = False
) -> None:
    """Assert that `quads` is a partial convex quadrangulation of `points`.

    Every row names 4 distinct points in strictly convex position (in any
    order), no other point lies in the closed quad, no two rows are the same
    quad, and interiors are pairwise disjoint; checked exactly by
    :func:`exactquads.certify`.  Fewer than 4 distinct points or a collinear
    set: the only valid answer is ``[]``.

    Parameters
    ----------
    points
        The input: anything :func:`exactquads.as_point_set` reads.
    quads
        (m, 4) indices into `points`, as the code under test returned them.
    strict_duplicates
        Points given more than once (equal exact values at several indices)
        are one point, and a row may name any of the copies.  With
        ``strict_duplicates=True`` the answer must name each point by one
        index only (kind ``duplicate_point``), as a mesh needs when elements
        sharing a vertex must share its index.

    Raises
    ------
    AssertionError
        Naming the first problems (kind, rows, points as given) and ending
        with a snippet that rebuilds the input and re-runs the check.
    InputError
        If `points` cannot be read or `strict_duplicates` is not a bool.
    """
    caller, quads = CallerPoints(points), _answer(quads)
    _check_flag(strict_duplicates)
    call = ("assert_valid_quadrangulation", [("quads", quads)], strict_duplicates)
    report = _certify(caller, quads, None, call)
    _verdict(caller, {"quad": quads}, report, report.valid, "partial convex quadrangulation", call)


def assert_valid_mesh(
    points: Any, quads: Any, triangles: Any, *, strict_duplicates: bool = False
) -> None:
    """Assert that `quads` and `triangles` form a conforming mesh of the convex hull.

    Each element is valid (strictly convex, or a proper triangle, and empty
    in the closed sense, so no point lies inside an edge and the mesh has no
    T-junctions), interiors are pairwise disjoint, the union is the convex
    hull and every point of `points` is a vertex; checked exactly by
    :func:`exactquads.certify` in mesh mode.  A collinear set (its hull has
    area 0): the only valid mesh is ``quads=[]``, ``triangles=[]``.  A hull
    not covered exactly once is reported with its areas in the caller's
    units and the edges next to which a region is uncovered or covered twice.
    `strict_duplicates` as in :func:`assert_valid_quadrangulation`.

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
     area_mismatch: the elements cover area 1, the convex hull 3/2: 1/2 less
        uncovered: (3/2, 1/4), just inside hull edge 1-4 (from (1, 0) to (2, 0)), is in no element
        uncovered: (5/4, 1/4), just inside hull edge 4-2 (from (2, 0) to (1, 1)), is in no element
        uncovered: (5/4, 1/2), just outside edge 1-2 (from (1, 0) to (1, 1)) of quad row 0, ...
    Reproduce with:
    from exactquads.testing import assert_valid_mesh
    points = [(0, 0), (1, 0), (1, 1), (0, 1), (2, 0)]
    quads = [[0, 1, 2, 3]]
    triangles = []
    assert_valid_mesh(points, quads, triangles)
    """
    caller, quads = CallerPoints(points), _answer(quads)
    if triangles is None:
        raise InputError("assert_valid_mesh needs triangles (use [] for none)")
    triangles = _answer(triangles)
    _check_flag(strict_duplicates)
    answer = {"quad": quads, "triangle": triangles}
    call = ("assert_valid_mesh", [("quads", quads), ("triangles", triangles)], strict_duplicates)
    report = _certify(caller, quads, triangles, call)
    _verdict(caller, answer, report, _mesh_valid(caller, report), "conforming mesh", call)


def assert_valid_triangulation(points: Any, triangles: Any) -> None:
    """Assert that `triangles` is a triangulation of `points`.

    Every triangle is proper (three points not on a line) and empty in the
    closed sense (no point inside it or inside one of its edges), interiors
    are pairwise disjoint, the union is the convex hull and every point is a
    vertex: :func:`assert_valid_mesh` without quads.  A collinear set: the
    only valid triangulation is ``[]``.

    Examples
    --------
    >>> square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    >>> assert_valid_triangulation(square, [[0, 1, 2], [0, 2, 3]])
    >>> assert_valid_triangulation([(0, 0), (1, 1), (2, 2)], [])
    """
    caller, triangles = CallerPoints(points), _answer(triangles)
    call = ("assert_valid_triangulation", [("triangles", triangles)], False)
    report = _certify(caller, [], triangles, call)
    valid = _mesh_valid(caller, report)
    _verdict(caller, {"triangle": triangles}, report, valid, "triangulation", call)


def convex_hull(points: Any, *, boundary: bool = False) -> list[int]:
    """The exact convex hull of `points`: indices into `points`, counter-clockwise.

    The strict hull vertices starting at the lexicographically smallest
    point; with ``boundary=True`` also the points inside hull edges, in the
    same cyclic order.  Equal points appear once (their first index).  A
    collinear set: its two ends, the lexicographically smaller first
    (``boundary=True``: every point, in that order along the line); one
    distinct point: ``[its index]``.

    Examples
    --------
    >>> convex_hull([(1, 1), (0, 0), (2, 0), (2, 2), (0, 2), (1, 0)])
    [1, 2, 3, 4]
    >>> convex_hull([(1, 1), (0, 0), (2, 0), (2, 2), (0, 2), (1, 0)], boundary=True)
    [1, 5, 2, 3, 4]
    """
    caller = CallerPoints(points)
    vertices, on_boundary = hull(caller.ps)
    chosen = (on_boundary if boundary else vertices).tolist()
    if len(vertices) < 3:  # flat: along the line, from the smallest point
        chosen.sort(key=caller.ps.to_exact)
    return [caller.caller(k) for k in chosen]


def assert_segment_intersections(segments: Any, pairs: Iterable[Any]) -> None:
    """Assert that `pairs` are exactly the intersecting pairs of `segments`.

    Parameters
    ----------
    segments
        (s, 4) rows ``x1 y1 x2 y2`` of exact numbers (what
        :func:`exactquads.geometry.sweep.intersections` reads).  A segment of
        length 0 is a point: it touches every segment through it.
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
        ``wrong_relation``, ``missing_pair``; each with the segments as given
        and the exact common points, and a snippet re-running the check.
    InputError
        If `segments` cannot be read.
    """
    if not isinstance(segments, np.ndarray):
        segments = list(segments) if isinstance(segments, Iterable) else segments
    truth = intersections(segments)
    claims = _answer(pairs)
    rows = segments.tolist() if isinstance(segments, np.ndarray) else [list(r) for r in segments]
    floats = any(isinstance(v, (float, np.floating)) for row in rows for v in row)
    problems = _claim_problems(truth, claims, floats)
    if not problems:
        return
    counts: dict[str, int] = {}
    for kind, _, _ in problems:
        counts[kind] = counts.get(kind, 0) + 1
    lines = [
        f"Wrong intersections of {_plural(truth.stats['segments'], 'segment')} (the exact sweep "
        f"finds {_plural(len(truth.pairs), 'pair')}, {len(claims)} claimed)",
        _counted(counts),
    ]
    for kind, text, involved in problems[:SHOWN]:
        lines.append(f" {kind}: {text}")
        for k in involved:
            x1, y1, x2, y2 = (value_text(v) for v in rows[k])
            lines.append(f"    segment {k} = ({x1}, {y1})-({x2}, {y2})")
    if len(problems) > SHOWN:
        lines.append(f" ... and {len(problems) - SHOWN} more")
    code = snippet("assert_segment_intersections", [("segments", segments), ("pairs", claims)])
    raise AssertionError("\n".join([*lines, _REPRODUCE, code]))


# ------------------------------------------------------------------ helpers

_REPRODUCE = "Reproduce with:"


def _answer(rows: Any) -> Any:
    """The answer as given, a one-pass iterable read into a list (so that it
    can be both checked and quoted)."""
    if isinstance(rows, (np.ndarray, list, tuple, str, bytes)) or not isinstance(rows, Iterable):
        return rows
    return list(rows)


def _check_flag(strict_duplicates: Any) -> None:
    if not isinstance(strict_duplicates, (bool, np.bool_)):
        raise InputError(f"strict_duplicates must be True or False, not {strict_duplicates!r}")


def _reproduce(caller: CallerPoints, call: tuple[str, list[tuple[str, Any]], bool]) -> str:
    function, answer, strict = call
    options = {"strict_duplicates": True} if strict else {}
    return snippet(function, [("points", caller.source()), *answer], **options)


def _certify(caller: CallerPoints, quads: Any, triangles: Any, call: Any) -> CertificateReport:
    """certify, with an answer that is not rows of indices failing the assertion
    (the points are read already, so an InputError here is the answer's)."""
    try:
        return certify(caller.ps, quads, triangles=triangles, max_problems=SHOWN + 1)
    except InputError as error:
        message = f"The answer is not rows of point indices: {error}"
        raise AssertionError("\n".join([message, _REPRODUCE, _reproduce(caller, call)])) from None


def _flat(caller: CallerPoints) -> bool:
    return len(hull(caller.ps)[0]) < 3


def _mesh_valid(caller: CallerPoints, report: CertificateReport) -> bool:
    """Mesh mode's verdict with the flat rule: on a collinear set the points
    need not be vertices (the only valid mesh is empty)."""
    if report.mesh_valid or not _flat(caller):
        return bool(report.mesh_valid)
    return not any(kind != "unused_point" for kind in report.counts)


def _verdict(
    caller: CallerPoints,
    answer: dict[str, Any],
    report: CertificateReport,
    valid: bool,
    what: str,
    call: tuple[str, list[tuple[str, Any]], bool],
) -> None:
    """Return if the answer is valid, else raise the AssertionError describing it."""
    strict = call[2]
    extra = _duplicate_points(caller, answer) if strict else []
    if valid and not extra:
        return
    problems, counts = list(report.problems), dict(report.counts)
    mesh = "triangle" in answer
    if mesh and _flat(caller):  # the flat rule: no point need be used
        problems = [p for p in problems if p.kind != "unused_point"]
        counts.pop("unused_point", None)
    sizes = [_plural(_count(answer[e]), e) for e in ("quad", "triangle") if e in answer]
    lines = [f"Not a valid {what} of {_plural(caller.ps.n_input, 'point')} ({', '.join(sizes)})"]
    if mesh and _flat(caller):
        lines.append(_FLAT.format("triangulation" if what == "triangulation" else "mesh"))
    for problem in extra:
        counts[problem.kind] = counts.get(problem.kind, 0) + 1
    lines.append(_counted(counts))
    for problem in (problems + extra)[:SHOWN]:
        lines.extend(_problem_lines(caller, answer, problem))
    if sum(counts.values()) > SHOWN:
        lines.append(f" ... and {sum(counts.values()) - SHOWN} more")
    raise AssertionError("\n".join([*lines, _REPRODUCE, _reproduce(caller, call)]))


def _problem_lines(caller: CallerPoints, answer: dict[str, Any], problem: Problem) -> list[str]:
    if problem.kind == "area_mismatch":
        return _area_lines(caller, answer, problem)
    lines = [f" {problem.kind}: {problem.message}"]
    elements = ("quad", "triangle") if problem.element == "mixed" else (problem.element,)
    shown: set[Any] = set()
    for k, r in enumerate(problem.rows):
        element = elements[min(k, len(elements) - 1)]
        if element in answer:
            row = listed(answer[element])[r]
            indices = [int(v) if isinstance(v, (int, np.integer)) else v for v in listed(row)]
            corners = " ".join(caller.point(v) for v in indices)
            lines.append(f"    {element} row {r} = {indices}: {corners}")
            shown.update(v for v in indices if isinstance(v, int))
    for p in problem.points:
        if p not in shown:
            lines.append(f"    point {p} = {caller.point(p)}")
    return lines


_AREAS = re.compile(r"doubled area (-?\d+), the convex hull (-?\d+)")


def _area_lines(caller: CallerPoints, answer: dict[str, Any], problem: Problem) -> list[str]:
    """The area mismatch in the caller's units, and where the hull is not
    covered exactly once."""
    found = _AREAS.search(problem.message)
    if found is None:
        return [f" {problem.kind}: {problem.message}"]
    covered, whole = (caller.area(int(v)) for v in found.groups())
    difference = abs(covered - whole)
    side = "less" if covered < whole else "more"
    text = (
        f" area_mismatch: the elements cover area {caller.number(covered)}, the convex hull "
        f"{caller.number(whole)}: {caller.number(difference)} {side}"
    )
    where = coverage_gaps(caller, answer, SHOWN)
    if not where:
        where = ["no edge shows where (the elements overlap or are not conforming: see above)"]
    return [text, *(f"    {line}" for line in where)]


def _duplicate_points(caller: CallerPoints, answer: dict[str, Any]) -> list[Problem]:
    """`duplicate_point` problems: equal points used through different indices."""
    ps = caller.ps
    used: dict[int, list[tuple[str, int]]] = {}
    for element, rows in answer.items():
        for r, row in enumerate(listed(rows)):
            for v in listed(row):
                if isinstance(v, (int, np.integer)) and 0 <= v < ps.n_input:
                    used.setdefault(int(v), []).append((element, r))
    problems = []
    for group in ps.merged:
        named = [i for i in group if i in used]
        if len(named) > 1:
            rows = sorted({where for i in named for where in used[i]})
            text = ", ".join(f"{element} row {r}" for element, r in rows)
            message = (
                f"points {', '.join(map(str, named))} are equal and used through more than "
                f"one index, by {text} (strict_duplicates)"
            )
            problems.append(Problem("duplicate_point", (), message, "mesh", tuple(named)))
    return problems


def _count(rows: Any) -> int:
    return len(listed(rows))


def _claim_problems(
    truth: Any, claims: Any, floats: bool
) -> list[tuple[str, str, tuple[int, ...]]]:
    """What is wrong with the claimed pairs: (kind, text, segments involved)."""
    count = truth.stats["segments"]
    known = {(pair.first, pair.second): pair for pair in truth.pairs}
    claimed: dict[tuple[int, int], int] = {}
    problems: list[tuple[str, str, tuple[int, ...]]] = []
    for row, claim in enumerate(listed(claims)):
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
            text = f"claim row {row}: segments {i} and {j} do not meet"
            problems.append(("not_intersecting", text, key))
        elif relation is not None and relation != pair.relation:
            they = _where(pair, floats)
            text = f"claim row {row} says segments {i} and {j} {relation}; they {they}"
            problems.append(("wrong_relation", text, key))
    for key, pair in known.items():
        if key not in claimed:
            text = f"segments {key[0]} and {key[1]} {_where(pair, floats)}: not claimed"
            problems.append(("missing_pair", text, key))
    return problems


def _where(pair: SegmentPair, floats: bool) -> str:
    def point(xy: tuple[Fraction, Fraction]) -> str:
        return f"({exact_text(xy[0], floats=floats)}, {exact_text(xy[1], floats=floats)})"

    if pair.relation == Relation.OVERLAP:
        return f"overlap from {point(pair.start)} to {point(pair.end)}"
    return f"{pair.relation} at {point(pair.start)}"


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
