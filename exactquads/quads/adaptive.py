"""Adaptive height laws: heights chosen from what earlier liftings found.

The paper leaves open whether heights chosen from earlier iterations beat
random ones.  An :class:`AdaptiveLaw` is a height law that reads the
candidates found so far.  The lifting loop (:mod:`exactquads.quads.tetra`)
draws its liftings in *rounds* of ``law.round`` liftings (:func:`rounds`):
before round r it calls ``law.plan(found)`` once, ``found`` (a
:class:`Found`) holding the distinct valid quads of rounds 0 .. r-1, and the
round's liftings draw their heights from the plain height law the plan
returns, each from its own seed child as usual.  So the heights depend on the
seed and the round size only, never on the executor or the order in which
liftings finish: with an executor the liftings of a round run in parallel
and the output equals the serial one; the first k liftings of a longer run
are the run of k liftings.  Called as a plain
:data:`~exactquads.quads.lifting.HeightLaw` (``law(xy, c, rng)``), an
adaptive law draws as in its first round, with nothing found.

The laws, registered by name (docs/heights.md measures them):

- ``"scarce"``: the points on fewer distinct valid candidates than the point
  at a quarter of the ranking (:func:`scarce_points`) get heights near the
  ends of (0, c), where a lifting puts a point on the most valid quads;
- ``"uncovered"``: the same for the points at the holes (uncovered
  triangles) of the min-degree greedy independent set of the candidates so
  far (:func:`hole_points`).

Both draw the paper's uniform heights and only move the chosen points'
heights within (0, c) (:func:`extreme_heights`), so every height stays
strictly inside the interval; the first round is the uniform law's.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import partial
from typing import NamedTuple

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.points import PointSet
from exactquads.mis.greedy import greedy
from exactquads.plugins import Plugin, own, read_only
from exactquads.quads import lifting as lifting_module
from exactquads.quads.cgal import delaunay_triangles_2d
from exactquads.quads.graph import intersection_graph
from exactquads.quads.lifting import HeightLaw

__all__ = [
    "ADAPTIVE_LAWS",
    "AdaptiveLaw",
    "Found",
    "ends_law",
    "extreme_heights",
    "hole_points",
    "scarce_plan",
    "scarce_points",
    "uncovered_plan",
]

#: Liftings per round of the built-in adaptive laws.
ROUND = 10
#: Share of the points a law treats as scarce.
SCARCE_SHARE = 0.25
#: Width of each end of the interval that moved heights land in, as a share of c.
END_SHARE = 0.2


class Found(NamedTuple):
    """The candidates of earlier rounds, as an adaptive law reads them.

    Attributes
    ----------
    points
        The PointSet the lifting loop works on; quads index its rows (the
        rows of ``xy``).
    quads
        ``(m, 4)`` distinct valid quads found by the liftings so far.
    first_iteration
        ``(m,)`` the lifting (0-based) that found each quad first.
    liftings
        How many liftings were made before this round.
    """

    points: PointSet | None
    quads: np.ndarray
    first_iteration: np.ndarray
    liftings: int


#: What an adaptive law's plan is: ``plan(found)`` reads the candidates of the
#: earlier rounds and returns the plain height law of the next round's liftings.
Plan = Callable[["Found"], HeightLaw]


def nothing_found() -> Found:
    """What the first round sees: no points, no liftings, no quads."""
    empty = np.zeros((0, 4), dtype=np.int64)
    return Found(None, empty, np.zeros(0, dtype=np.int64), 0)


@dataclass(frozen=True)
class AdaptiveLaw:
    """A height law that reads the candidates of earlier rounds of liftings.

    Attributes
    ----------
    name
        Its name (stats["heights"]).
    plan
        ``plan(found)`` (:data:`Plan`): called once a round, in the process
        running the lifting loop, with the :class:`Found` candidates of the
        earlier rounds; returns the :data:`~exactquads.quads.lifting.HeightLaw`
        of the round's liftings (each drawing from its own seed child).  A
        module-level function, for process pools (tiles ship their law).
    round
        Liftings per round: the liftings of one round see the same candidates
        and may run in parallel.
    """

    name: str
    plan: Plan
    round: int = ROUND

    def __post_init__(self) -> None:
        if isinstance(self.round, bool) or not isinstance(self.round, int) or self.round < 1:
            raise InputError(
                f"adaptive law {self.name!r}: round must be a positive integer, got {self.round!r}"
            )
        if not callable(self.plan):
            raise InputError(f"adaptive law {self.name!r}: plan must be callable")

    @property
    def __name__(self) -> str:  # height_law() names a callable by __name__
        return self.name

    def __call__(self, xy: np.ndarray, c: float, rng: np.random.Generator) -> np.ndarray:
        """The heights of a first round (nothing found yet)."""
        return self.plan(nothing_found())(xy, c, rng)


def rounds(
    law: tuple[Plugin, HeightLaw] | None, count: int, found: Callable[[int], Found]
) -> Iterator[tuple[range, tuple[Plugin, HeightLaw] | None]]:
    """The lifting loop's rounds: the liftings of each and the ``(plugin, law)``
    they draw from.  A plain law (or explicit heights, ``law`` None) is one round
    of all ``count`` liftings; an :class:`AdaptiveLaw` gives rounds of
    ``law.round`` liftings, each planned from ``found(liftings made so far)``.
    A plan that is not the library's own is called as the plugin it is (what it
    raises is an InputError naming it), on read-only arrays."""
    adaptive = None if law is None else law[1]
    if not isinstance(adaptive, AdaptiveLaw):
        yield range(count), law
        return
    plugin = law[0]
    for start in range(0, count, adaptive.round):
        seen = found(start)
        if not plugin.builtin:
            seen = Found(*(read_only(value) for value in seen))
        yield (
            range(start, min(count, start + adaptive.round)),
            (plugin, plugin.call(adaptive.plan, seen)),
        )


def extreme_heights(h: np.ndarray, c: float, chosen: np.ndarray) -> np.ndarray:
    """``h`` (heights in (0, c)) with the ``chosen`` rows moved near the ends.

    A height below c/2 is scaled into (0, END_SHARE c), one above into
    ((1 - END_SHARE) c, c): the same order, the same randomness.  Where the
    rounded result would leave the open interval (heights near the smallest
    double), the height is kept.
    """
    out = np.array(h, dtype=np.float64)
    low = chosen & (out < 0.5 * c)
    high = chosen & ~low
    moved = out.copy()
    moved[low] = out[low] * (2.0 * END_SHARE)
    moved[high] = c - (c - out[high]) * (2.0 * END_SHARE)
    inside = (moved > 0.0) & (moved < c)
    return np.where(inside, moved, out)


def scarce_points(n: int, quads: np.ndarray, share: float = SCARCE_SHARE) -> np.ndarray:
    """Which of n points lie on the fewest quads: a boolean mask.

    The points whose count of quads is below the count of the point at rank
    ``floor(share * n)`` (counts sorted ascending); none when nothing was found.
    """
    if len(quads) == 0 or n == 0:
        return np.zeros(n, dtype=bool)
    counts = np.bincount(np.asarray(quads, dtype=np.int64).ravel(), minlength=n)
    threshold = np.sort(counts)[min(int(share * n), n - 1)]
    return counts < threshold


def ends_law(
    chosen: np.ndarray | None, xy: np.ndarray, c: float, rng: np.random.Generator
) -> np.ndarray:
    """Uniform heights in (0, c), those of the ``chosen`` rows moved near the ends
    (all uniform for None); bound to a mask with functools.partial by a plan."""
    h = lifting_module.random_heights(len(xy), c, rng)
    return h if chosen is None else extreme_heights(h, c, chosen)


def scarce_plan(found: Found) -> HeightLaw:
    """The ``"scarce"`` law's round: the scarce points' heights at the ends."""
    if found.points is None or len(found.quads) == 0:
        return partial(ends_law, None)
    return partial(ends_law, scarce_points(found.points.n, found.quads))


def hole_points(points: PointSet, quads: np.ndarray, chosen: np.ndarray) -> np.ndarray:
    """Points at a hole of the partial quadrangulation ``quads[chosen]``: a mask.

    A point's angle covered by the chosen quads (their interior angles at it)
    is compared with its angle in the Delaunay triangulation (2 pi inside,
    the hull's angle on it); a point missing more than a millionth of a turn
    is at an uncovered triangle.  Floats suffice: this only steers heights.
    """
    xy = points.floats
    full = _angles_at(xy, delaunay_triangles_2d(xy), len(xy))
    covered = _angles_at(xy, np.asarray(quads)[chosen], len(xy))
    return full - covered > 2e-6 * math.pi


def _angles_at(xy: np.ndarray, polygons: np.ndarray, n: int) -> np.ndarray:
    """Sum over the convex counter-clockwise polygons of their interior angle at each point."""
    total = np.zeros(n, dtype=np.float64)
    if len(polygons) == 0:
        return total
    polygons = np.asarray(polygons, dtype=np.int64)
    here = xy[polygons]
    before = xy[np.roll(polygons, 1, axis=1)] - here
    after = xy[np.roll(polygons, -1, axis=1)] - here
    cross = after[..., 0] * before[..., 1] - after[..., 1] * before[..., 0]
    dot = (after * before).sum(axis=-1)
    np.add.at(total, polygons.ravel(), np.arctan2(cross, dot).ravel())
    return total


def uncovered_plan(found: Found) -> HeightLaw:
    """The ``"uncovered"`` law's round: the heights at the holes of the min-degree
    greedy independent set of the candidates so far at the ends."""
    if found.points is None or len(found.quads) == 0:
        return partial(ends_law, None)
    chosen = greedy(intersection_graph(found.points, found.quads)).vertices
    return partial(ends_law, hole_points(found.points, found.quads, chosen))


#: The adaptive laws by name, registered as height laws (``heights="scarce"``).
ADAPTIVE_LAWS: dict[str, AdaptiveLaw] = {
    "scarce": AdaptiveLaw("scarce", scarce_plan),
    "uncovered": AdaptiveLaw("uncovered", uncovered_plan),
}
for _law in ADAPTIVE_LAWS.values():
    lifting_module.register_height_law(_law.name, own(_law))
