"""The sweep-line status: segments ordered along the current sweep position.

The sweep line passes through the current event point ``p`` and is tilted an
infinitesimal amount: below ``p`` it lies just right of ``p.x`` (already
swept), above ``p`` just left of it.  Every segment stored in the status when
``p`` is processed and not through ``p`` meets the line at a height different
from ``p.y``; every segment through ``p`` is taken out and put back at ``p``.
So a comparison only ever involves

- a segment through ``p`` against one not through ``p``: decided by the side
  of ``p`` with respect to the other segment's line (one exact orientation
  test on integers), or
- two segments through ``p``: ordered just after ``p``, by direction (the
  smaller slope is lower, vertical is highest), then collinear ones by row.

Keys are stamped with the event at which they were (re)inserted, so a key
knows whether it passes through the current point without any arithmetic.
"""

from __future__ import annotations

__all__ = ["SweepPosition", "StatusKey"]


class SweepPosition:
    """The current event point ``(xn / d, yn / d)`` and its serial number."""

    __slots__ = ("stamp", "xn", "yn", "d")

    def __init__(self) -> None:
        self.stamp = -1
        self.xn = self.yn = 0
        self.d = 1


class StatusKey:
    """One segment in the status, directed left to right (lexicographically).

    ``ax, ay`` is the left endpoint and ``dx, dy`` the direction on the integer
    grid (``dx > 0``, or ``dx == 0 < dy`` for a vertical segment).
    """

    __slots__ = ("index", "ax", "ay", "dx", "dy", "stamp", "position", "seen", "below")

    def __init__(
        self, index: int, ax: int, ay: int, dx: int, dy: int, position: SweepPosition
    ) -> None:
        self.index = index
        self.ax = ax
        self.ay = ay
        self.dx = dx
        self.dy = dy
        self.stamp = -1
        self.position = position
        self.seen = -1  # the event at which ``below`` was computed
        self.below = False  # whether this (older) segment passes below that point

    def __lt__(self, other: StatusKey) -> bool:
        position = self.position
        stamp = position.stamp
        if self.stamp != stamp:
            # self is not through p, other is (or is the probe at p): self is
            # lower iff it passes below p; cached, as a bisection and the
            # insertions after it meet the same keys
            if self.seen != stamp:
                self.seen = stamp
                d = position.d
                self.below = (
                    self.dx * (position.yn - self.ay * d) - self.dy * (position.xn - self.ax * d)
                    > 0
                )
            return self.below
        if other.stamp == stamp:
            # both through p: order just after p, by slope, then by row
            turn = self.dx * other.dy - self.dy * other.dx
            return turn > 0 if turn else self.index < other.index
        # self through p, other not: self is lower iff other passes above p
        if other.seen != stamp:
            other.seen = stamp
            d = position.d
            other.below = (
                other.dx * (position.yn - other.ay * d) - other.dy * (position.xn - other.ax * d)
                > 0
            )
        return not other.below

    def __repr__(self) -> str:
        return f"StatusKey({self.index})"
