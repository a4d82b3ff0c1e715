"""The exact event queue: points ordered lexicographically, by x then y.

An event is keyed by its exact point as a tuple ``(x, y)`` of Python ints
(segment endpoints, and crossings that land on the grid) or
:class:`~fractions.Fraction` (other crossings); the two kinds compare and hash
exactly with each other, so a crossing found again, or found at an endpoint,
falls on the same event.  A heap holds the keys; a dict maps each key to its
record ``[xn, yn, d, starts, points]`` — the point as ``(xn / d, yn / d)``
with ``d > 0`` and ``d == 1`` exactly when the point is on the grid, the rows
of segments starting there and the rows of zero-length segments there.
Records are never removed, so a crossing found after its event has been
processed is recognised and not queued twice.
"""

from __future__ import annotations

import heapq
from fractions import Fraction
from math import gcd

__all__ = ["initial_events", "crossing_event"]

Key = tuple  # (x, y) of int or Fraction


def initial_events(
    lefts: list[tuple[int, int]], rights: list[tuple[int, int]]
) -> tuple[dict[Key, list], list[Key]]:
    """Records and heap of all endpoint events.

    A segment whose endpoints coincide is filed under ``points``, not ``starts``.
    """
    records: dict[Key, list] = {}
    for index, (left, right) in enumerate(zip(lefts, rights, strict=True)):
        record = records.get(left)
        if record is None:
            record = records[left] = [left[0], left[1], 1, [], []]
        if left == right:
            record[4].append(index)
            continue
        record[3].append(index)
        if right not in records:
            records[right] = [right[0], right[1], 1, [], []]
    heap = list(records)
    heapq.heapify(heap)
    return records, heap


def crossing_event(records: dict[Key, list], heap: list[Key], xn: int, yn: int, d: int) -> None:
    """Queue the point ``(xn / d, yn / d)`` (``d > 0``) unless already known."""
    common = gcd(gcd(xn, yn), d)
    if common != 1:
        xn //= common
        yn //= common
        d //= common
    if d == 1:
        key = (xn, yn)
    else:
        key = (Fraction(xn, d), Fraction(yn, d))
    if key not in records:
        records[key] = [xn, yn, d, (), ()]
        heapq.heappush(heap, key)
