"""Adaptive height laws: heights chosen from what earlier liftings found.

The paper leaves open whether heights chosen from earlier iterations beat
random ones.  An :class:`AdaptiveLaw` is a height law that also reads the
candidates found so far: the lifting loop draws its liftings in *rounds* of
``law.round`` liftings; before round r it calls ``law.plan(found)``, where
``found`` (a :class:`Found`) holds the distinct valid quads of rounds
0 .. r-1, and the round's liftings draw from the plain height law it returns.  Lifting i still draws from its
own seed child, so the heights depend on the seed and the round size only,
never on the executor or the order in which liftings finish: a run with an
executor (the liftings of one round in parallel) equals the serial one, and
the first k liftings of a longer run are the run of k liftings.

Called as a plain :data:`~exactquads.quads.lifting.HeightLaw` (``law(xy, c,
rng)``), an adaptive law draws as in its first round, with nothing found.

The laws (docs/heights.md measures them against uniform heights):

- ``"scarce"``: points lying on fewer distinct valid candidates than a quarter
  of the points get heights near the ends of the interval, where a lifting
  puts a point on the most valid quads;
- ``"uncovered"``: the same, for the points at the holes that the greedy
  independent set of the candidates so far leaves (triangles no chosen quad
  covers).

Both draw the uniform heights of the paper first and only move the chosen
points' heights within (0, c), so every height stays strictly inside the
interval.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import NamedTuple

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.points import PointSet
from exactquads.mis.greedy import greedy
from exactquads.quads import lifting as lifting_module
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


def nothing_found(points: PointSet | None = None) -> Found:
    """What the first round sees: no liftings, no quads."""
    empty = np.zeros((0, 4), dtype=np.int64)
    return Found(points, empty, np.zeros(0, dtype=np.int64), 0)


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
    full = _angles_at(xy, lifting_module.delaunay_triangles_2d(xy), len(xy))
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


#: The adaptive laws by name; :func:`~exactquads.quads.lifting.register_height_law` adds them.
ADAPTIVE_LAWS: dict[str, AdaptiveLaw] = {
    "scarce": AdaptiveLaw("scarce", scarce_plan),
    "uncovered": AdaptiveLaw("uncovered", uncovered_plan),
}



#: Orders of magnitude (natural log) the heights of the "multiscale" law span.
SPREAD = 40.0


def multiscale_heights(
    xy: np.ndarray, c: float, rng: np.random.Generator, spread: float = SPREAD
) -> np.ndarray:
    """The ``"multiscale"`` law: log-uniform heights ``c * exp(-spread * u)``,
    u uniform in (0, 1) (the paper's draw), so (0, c) is covered on a log scale;
    where rounding leaves the open interval, ``c * u``."""
    u = lifting_module.random_heights(len(xy), 1.0, rng)
    h = c * np.exp(-spread * u)
    return np.where((h > 0.0) & (h < c), h, c * u)


def focus_law(fresh, background, xy, c, rng):
    h = lifting_module.random_heights(len(xy), c, rng)
    return np.where(fresh, h, background)


def focus_plan(found):
    if found.points is None or len(found.quads) == 0:
        return partial(ends_law, None)
    chosen = greedy(intersection_graph(found.points, found.quads)).vertices
    holes = hole_points(found.points, found.quads, chosen)
    tris = lifting_module.delaunay_triangles_2d(found.points.floats)
    ring = holes.copy()
    near = holes[tris].any(axis=1)
    ring[tris[near].ravel()] = True
    xy = found.points.floats
    from exactquads.quads.candidates import _closest_distance
    c = _closest_distance(found.points, xy)
    background = lifting_module.random_heights(len(xy), c, np.random.default_rng(found.liftings))
    return partial(focus_law, ring, background)


def ms_ends_law(chosen, xy, c, rng):
    h = multiscale_heights(xy, c, rng, 20.0)
    return h if chosen is None else extreme_heights(h, c, chosen)


def uncovered_ms_plan(found):
    if found.points is None or len(found.quads) == 0:
        return partial(ends_law, None)
    chosen = greedy(intersection_graph(found.points, found.quads)).vertices
    return partial(ms_ends_law, hole_points(found.points, found.quads, chosen))


def after_plan(found):
    if found.points is None or len(found.quads) == 0:
        return partial(ends_law, None)
    return partial(multiscale_heights, spread=20.0)


ADAPTIVE_LAWS["uncovered_ms"] = AdaptiveLaw("uncovered_ms", uncovered_ms_plan)
ADAPTIVE_LAWS["after"] = AdaptiveLaw("after", after_plan)
ADAPTIVE_LAWS["focus"] = AdaptiveLaw("focus", focus_plan)
