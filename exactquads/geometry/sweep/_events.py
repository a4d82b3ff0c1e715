"""The exact event queue: points ordered lexicographically, by x then y.

An event is the point ``(xn / d, yn / d)`` with Python ints, ``d > 0`` and
``gcd(xn, yn, d) == 1``, so the triple ``(xn, yn, d)`` is a unique key: a
crossing found again, or found at a segment endpoint (``d == 1``), falls on
the same event.  A dict maps each key to its :class:`Event`; a heap orders
the events.  Records are never removed, so a crossing found after its event
has been processed is recognised and not queued twice.
"""

from __future__ import annotations

import heapq
from math import gcd, inf

__all__ = ["Event", "initial_events", "crossing_event"]

Key = tuple[int, int, int]


def _approximate(numerator: int, denominator: int) -> float:
    """The correctly rounded quotient (monotone in the exact value), or ±inf."""
    try:
        return numerator / denominator
    except OverflowError:
        return inf if numerator > 0 else -inf


class Event:
    """An event point, its segments starting there and its zero-length segments.

    Ordering is exact: the correctly rounded ``fx, fy`` decide whenever they
    differ (rounding is monotone, so ``fx < other.fx`` implies ``x < other.x``);
    equal floats fall back to integer cross-multiplication.
    """

    __slots__ = ("fx", "fy", "xn", "yn", "d", "starts", "zeros")

    def __init__(self, xn: int, yn: int, d: int) -> None:
        self.xn, self.yn, self.d = xn, yn, d
        self.fx = _approximate(xn, d)
        self.fy = _approximate(yn, d)
        self.starts: list[int] = []
        self.zeros: list[int] = []

    def __lt__(self, other: Event) -> bool:
        if self.fx != other.fx:
            return self.fx < other.fx
        d, other_d = self.d, other.d
        if d == other_d:
            if self.xn != other.xn:
                return self.xn < other.xn
            if self.fy != other.fy:
                return self.fy < other.fy
            return self.yn < other.yn
        left, right = self.xn * other_d, other.xn * d
        if left != right:
            return left < right
        if self.fy != other.fy:
            return self.fy < other.fy
        return self.yn * other_d < other.yn * d


def initial_events(lefts: list[Key], rights: list[Key]) -> tuple[dict[Key, Event], list[Event]]:
    """Events at all endpoints, keyed ``(x, y, 1)``, and the heap of them.

    A segment whose endpoints coincide is filed under ``zeros``, not ``starts``.
    """
    records: dict[Key, Event] = {}
    for index, (left, right) in enumerate(zip(lefts, rights, strict=True)):
        event = records.get(left)
        if event is None:
            event = records[left] = Event(*left)
        if left == right:
            event.zeros.append(index)
            continue
        event.starts.append(index)
        if right not in records:
            records[right] = Event(*right)
    heap = list(records.values())
    heapq.heapify(heap)
    return records, heap


def crossing_event(records: dict[Key, Event], heap: list[Event], xn: int, yn: int, d: int) -> None:
    """Queue the point ``(xn / d, yn / d)`` (``d > 0``) unless already known."""
    common = gcd(xn, yn, d)
    if common != 1:
        xn //= common
        yn //= common
        d //= common
    key = (xn, yn, d)
    if key not in records:
        event = records[key] = Event(xn, yn, d)
        heapq.heappush(heap, event)
