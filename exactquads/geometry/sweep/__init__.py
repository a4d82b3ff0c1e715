"""Exact Bentley–Ottmann sweep: every intersection of a set of segments.

Coordinates are read exactly (ints, floats, :class:`~fractions.Fraction`,
:class:`~decimal.Decimal`), scaled onto one integer grid, and every decision
is an exact integer computation; crossing points are exact rationals.

Examples
--------
>>> from exactquads.geometry.sweep import intersections, format_pairs
>>> result = intersections([[0, 0, 2, 2], [0, 2, 2, 0], [2, 2, 3, 2], [1, 1, 3, 3]])
>>> print(format_pairs(result), end="")
0 1 cross
0 2 touch
0 3 overlap
1 3 touch
2 3 touch
>>> overlap = result.pairs[2]
>>> overlap.relation, overlap.start, overlap.end
(<Relation.OVERLAP: 3>, (Fraction(1, 1), Fraction(1, 1)), (Fraction(2, 1), Fraction(2, 1)))
"""

from __future__ import annotations

import gc
from collections import Counter
from dataclasses import dataclass, field
from fractions import Fraction
from typing import NamedTuple

import numpy as np

from exactquads.geometry.predicates import Relation
from exactquads.geometry.sweep._engine import sweep as _sweep
from exactquads.geometry.sweep._grid import to_integer_grid

__all__ = [
    "Relation",
    "IntersectionPoint",
    "SegmentPair",
    "SweepResult",
    "intersections",
    "pairs_array",
    "format_pairs",
]


Point = tuple[Fraction, Fraction]


class IntersectionPoint(NamedTuple):
    """A point lying on two or more segments, with the sorted rows through it."""

    x: Fraction
    y: Fraction
    segments: tuple[int, ...]


class SegmentPair(NamedTuple):
    """Two intersecting segments ``first < second`` and their common part.

    ``start == end`` is the common point for ``cross`` and ``touch``; for
    ``overlap`` they are the ends of the shared segment, ``start`` the
    lexicographically smaller.
    """

    first: int
    second: int
    relation: Relation
    start: Point
    end: Point


@dataclass(frozen=True)
class SweepResult:
    """All intersections of a set of segments.

    Attributes
    ----------
    points : tuple of IntersectionPoint
        Every segment endpoint or isolated intersection point lying on two or
        more segments, in lexicographic order, with the rows through it.
    pairs : tuple of SegmentPair
        Every intersecting pair, sorted by ``(first, second)``.
    stats : dict
        ``segments``, ``events``, ``crossings`` (crossing events queued),
        ``points``, ``pairs`` and the count of each relation.
    """

    points: tuple[IntersectionPoint, ...]
    pairs: tuple[SegmentPair, ...]
    stats: dict[str, int] = field(default_factory=dict)

    def summary(self) -> str:
        """One line: the pairs by relation and the points on two or more segments."""
        counts = ", ".join(f"{self.stats.get(str(r), 0)} {r}" for r in Relation if r)
        return f"{len(self.pairs)} intersecting pairs ({counts}) at {len(self.points)} points"

    def to_json(self) -> dict:
        """A JSON-ready dict; coordinates are exact strings such as ``"1/3"``."""
        return {
            "pairs": [
                {
                    "first": pair.first,
                    "second": pair.second,
                    "relation": str(pair.relation),
                    "start": [str(pair.start[0]), str(pair.start[1])],
                    "end": [str(pair.end[0]), str(pair.end[1])],
                }
                for pair in self.pairs
            ],
            "points": [
                {"x": str(point.x), "y": str(point.y), "segments": list(point.segments)}
                for point in self.points
            ],
            "stats": dict(self.stats),
        }


def intersections(segments: object, /) -> SweepResult:
    """Every intersection of a set of segments, exactly.

    Parameters
    ----------
    segments : array-like, shape (s, 4)
        Rows ``x1 y1 x2 y2``: Python or numpy ints or floats, Fraction or
        Decimal (each read exactly). Zero-length segments are points.

    Returns
    -------
    SweepResult
        The intersection points with the rows through them, and per
        intersecting pair its :class:`Relation` and common part.

    Raises
    ------
    InputError
        On a wrong shape, a non-finite or non-numeric coordinate (naming its
        row and column).

    Notes
    -----
    A Bentley–Ottmann sweep in ``O((s + i) log s + k)`` time for ``i`` event
    points and ``k`` reported pairs and incidences: an exact event queue and
    a ``sortedcontainers`` status ordered by exact integer orientation tests.

    Examples
    --------
    >>> from fractions import Fraction
    >>> result = intersections([[0, 0, 1, 1], [0, 1, 1, 0]])
    >>> result.points[0]
    IntersectionPoint(x=Fraction(1, 2), y=Fraction(1, 2), segments=(0, 1))
    >>> result.pairs[0].relation
    <Relation.CROSS: 1>
    """
    rows, scale = to_integer_grid(segments)
    collecting = gc.isenabled()
    gc.disable()  # the sweep makes many small acyclic objects: collections only cost time
    try:
        return _to_result(rows, scale, *_sweep(rows))
    finally:
        if collecting:
            gc.enable()


def _to_result(
    rows: list, scale: int, raw_points: list, raw_pairs: list, stats: dict
) -> SweepResult:
    # every pair's start and end is an event point on both segments, so the
    # points convert every key once
    exact: dict[tuple[int, int, int], Point] = {}
    points = []
    for key, through in raw_points:
        xn, yn, d = key
        d *= scale
        point = exact[key] = (Fraction(xn, d), Fraction(yn, d))
        points.append(IntersectionPoint(*point, tuple(through)))
    pairs = tuple(
        SegmentPair(first, second, relation, exact[start], exact[end])
        for first, second, relation, start, end in raw_pairs
    )
    counts = Counter(pair[2] for pair in raw_pairs)
    stats = {
        "segments": len(rows),
        **stats,
        "points": len(points),
        "pairs": len(pairs),
        "cross": counts[Relation.CROSS],
        "touch": counts[Relation.TOUCH],
        "overlap": counts[Relation.OVERLAP],
    }
    return SweepResult(tuple(points), pairs, stats)


def pairs_array(result: SweepResult, /) -> tuple[np.ndarray, np.ndarray]:
    """The intersecting pairs as arrays.

    Returns
    -------
    pairs : ndarray of int64, shape (k, 2)
        Rows ``(first, second)``, sorted.
    relations : ndarray of str, shape (k,)
        ``"cross"``, ``"touch"`` or ``"overlap"``, parallel to ``pairs``.
    """
    pairs = np.array([(pair.first, pair.second) for pair in result.pairs], dtype=np.int64)
    relations = np.array([str(pair.relation) for pair in result.pairs], dtype="<U7")
    return pairs.reshape(-1, 2), relations


def format_pairs(result: SweepResult, /) -> str:
    """One line ``i j relation`` per intersecting pair, each ending in a newline."""
    return "".join(f"{pair.first} {pair.second} {pair.relation}\n" for pair in result.pairs)
