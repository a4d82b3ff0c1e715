"""Test point sets: the paper's families (Appendix, Figs. 10-12) and degenerate ones.

Every generator takes the number of points ``n`` (positional) and ``seed``
(keyword: None, an int, a numpy Generator or SeedSequence, as everywhere in the
package, :mod:`exactquads.seeds`; deterministic families ignore it)
and returns exact points that :func:`exactquads.geometry.points.as_point_set` accepts:
an ``(n, 2)`` int64 array, or a list of ``(x, y)`` pairs of Python ints or
Fractions when int64 cannot hold them.  Same ``(n, seed)``, same points.

The paper's point sets are not published; these are constructions in their
spirit (see each docstring).  :data:`PAPER_FAMILIES` holds the paper's Table 1
numbers beside each generator.

Examples
--------
>>> random_uniform(3, seed=1).tolist() == random_uniform(3, seed=1).tolist()
True
>>> FAMILIES["grid"].generate().shape
(100, 2)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.seeds import Seed, generator, stream

__all__ = [
    "FAMILIES",
    "PAPER_FAMILIES",
    "Family",
    "PaperRow",
    "blocks",
    "blocks_filled",
    "cocircular",
    "cross",
    "curves",
    "double_circle",
    "duplicated",
    "extreme",
    "few_lines",
    "graph",
    "grid",
    "huge",
    "random_uniform",
    "thirds",
    "tiny",
]

#: Side of the integer box most families live in.
SPAN = 10**6


def _check_n(n: int, minimum: int = 1) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < minimum:
        raise InputError(f"n must be an integer >= {minimum}, got {n!r}")
    return int(n)


def _distinct(candidates: Callable[[int], np.ndarray], n: int) -> np.ndarray:
    """The first n distinct rows drawn from `candidates(k)` (called until enough)."""
    chosen = np.zeros((0, 2), dtype=np.int64)
    while len(chosen) < n:
        more = np.concatenate([chosen, candidates(2 * (n - len(chosen)) + 8)])
        _, first = np.unique(more, axis=0, return_index=True)
        chosen = more[np.sort(first)][:n]
    return chosen


# ------------------------------------------------------------- the paper's families


def random_uniform(n: int = 700, *, seed: Seed = 0) -> np.ndarray:
    """n distinct points uniform on the integer square [0, 10**6)^2 (Fig. 10 left)."""
    n = _check_n(n)
    rng = generator(seed)
    return _distinct(lambda k: rng.integers(0, SPAN, size=(k, 2)), n)


def blocks(n: int = 255, *, seed: Seed = 0) -> np.ndarray:
    """Heavily clustered points (Fig. 11 left): dense rectangular blocks with empty gaps.

    Nine blocks of random size (1-4 % of the square's side) at random places; each
    block gets a random share of the points, uniform inside it.
    """
    n = _check_n(n)
    rng = generator(seed)
    count = 9
    low = rng.integers(0, int(0.95 * SPAN), size=(count, 2))
    size = rng.integers(SPAN // 100, SPAN // 25, size=(count, 2))
    share = rng.dirichlet(np.full(count, 2.0))

    def candidates(k: int) -> np.ndarray:
        block = rng.choice(count, size=k, p=share)
        return low[block] + (rng.random((k, 2)) * size[block]).astype(np.int64)

    return _distinct(candidates, n)


def blocks_filled(n: int = 280, *, seed: Seed = 0) -> np.ndarray:
    """The Blocks set diluted (Fig. 11 right): 255/280 of the points in the same
    blocks (same seed), the rest uniform over the whole square."""
    n = _check_n(n)
    clustered = blocks(max(1, round(n * 255 / 280)), seed=seed)
    rng = stream(seed, 1)
    background = lambda k: rng.integers(0, SPAN, size=(k, 2))  # noqa: E731
    chosen = clustered
    while len(chosen) < n:
        more = np.concatenate([chosen, background(n - len(chosen))])
        _, first = np.unique(more, axis=0, return_index=True)
        chosen = more[np.sort(first)][:n]
    return chosen[:n]


def _curve_points(k: int, rng: np.random.Generator) -> np.ndarray:
    """k points on the four curves of the Graph set, in the unit square."""
    curve = rng.integers(0, 4, size=k)
    t = rng.random(k)
    x = np.empty(k)
    y = np.empty(k)
    c = curve == 0  # sine wave across the square
    x[c], y[c] = t[c], 0.5 + 0.3 * np.sin(6 * np.pi * t[c])
    c = curve == 1  # parabola
    x[c], y[c] = 0.1 + 0.8 * t[c], 0.9 - 2.4 * (t[c] - 0.5) ** 2
    c = curve == 2  # circle arc
    a = np.pi * (0.2 + 1.4 * t[c])
    x[c], y[c] = 0.5 + 0.35 * np.cos(a), 0.45 + 0.35 * np.sin(a)
    c = curve == 3  # spiral
    a = 5 * np.pi * t[c]
    x[c], y[c] = 0.5 + 0.03 * a * np.cos(a), 0.5 + 0.03 * a * np.sin(a)
    return np.stack([x, y], axis=1)


#: Spread of the Graph set's points around its curves (standard deviation, share of the side).
GRAPH_SPREAD = 0.0065


def graph(n: int = 380, *, seed: Seed = 0) -> np.ndarray:
    """Points near curves (Fig. 10 right): a sine wave, a parabola, a circle arc and a
    spiral, each sampled at random parameters, moved off the curve by Gaussian noise
    of standard deviation :data:`GRAPH_SPREAD` of the side, rounded to the grid.

    The spread is calibrated on the paper's pairing column (92.60 %): optimal DT
    pairing averages 92.6 % over seeds 0-4 at this spread (82.7 % with the points
    exactly on the curves, 95.8 % at three times the spread).  The points exactly on
    the curves are the family :func:`curves`.
    """
    n = _check_n(n)
    rng = generator(seed)

    def candidates(k: int) -> np.ndarray:
        xy = _curve_points(k, rng) + GRAPH_SPREAD * rng.standard_normal((k, 2))
        return np.rint(np.clip(xy, 0.0, 1.0) * (SPAN - 1)).astype(np.int64)

    return _distinct(candidates, n)


def curves(n: int = 380, *, seed: Seed = 0) -> np.ndarray:
    """The curves of :func:`graph` with the points on them (rounded to the grid):
    long nearly collinear chains, much harder than the paper's Graph set (optimal
    DT pairing about 83 %)."""
    n = _check_n(n)
    rng = generator(seed)

    def candidates(k: int) -> np.ndarray:
        return np.rint(_curve_points(k, rng) * (SPAN - 1)).astype(np.int64)

    return _distinct(candidates, n)


#: One period of the Extreme set: (top, bottom, three inner points); see :func:`extreme`.
EXTREME_GROUP = ((6, 12), (2, 0), (10, 7), (7, 3), (9, 6))
#: Horizontal period of the Extreme set.
EXTREME_PERIOD = 12


def extreme(n: int = 100, *, seed: Seed = None) -> np.ndarray:
    """A strip repeating a 5-point group where Delaunay pairing gets 2 quads per group.

    Group k is :data:`EXTREME_GROUP` shifted right by ``12 k``: one point on the top
    line y = 12, one on the bottom line y = 0, three inside.  The Delaunay
    triangulation of m groups has 8 m - 4 triangles (8 per group: the group of 7
    triangles of the paper's Fig. 3 and one joining it to the next), hence about 4
    quads per group in a full quadrangulation; but only 2 m - 1 of the adjacent
    triangle pairs can be taken disjointly as strictly convex quads, i.e. 2 per group
    (rate about 50 %, as in Table 1), while 4 m - 3 disjoint valid quads exist.

    Found by a seeded random search over 5-point groups on a 12 x 12 grid, keeping
    those whose triangle count grows by 8 and maximum convex pairing by 2 per added
    group, with no 4 cocircular points and no 3 collinear points except on horizontal
    lines (so the Delaunay triangulation is unique); verified for m = 2..20 by an
    exact brute-force Delaunay triangulation, a maximum matching and an exact maximum
    independent set over all valid quads (tests/test_pointsets.py).  ``seed`` is
    ignored; n that is not a multiple of 5 truncates the last group.
    """
    n = _check_n(n)
    groups = -(-n // 5)
    group = np.array(EXTREME_GROUP, dtype=np.int64)
    shift = np.arange(groups, dtype=np.int64)[:, None, None] * np.array([EXTREME_PERIOD, 0])
    return (group[None] + shift).reshape(-1, 2)[:n]


def double_circle(n: int = 40, *, seed: Seed = None) -> np.ndarray:
    """Bose & Toussaint's double circle: n/2 points in convex position (a regular
    polygon on the integer grid) and, for each hull edge, a point just inside it
    near its midpoint (pushed in by 1/200 of the edge length).  h = n/2.

    ``seed`` is ignored; n must be even and at least 6.
    """
    n = _check_n(n, 6)
    if n % 2:
        raise InputError(f"double_circle needs an even n, got {n}")
    m = n // 2
    radius = SPAN // 2
    angle = 2 * np.pi * np.arange(m) / m
    outer = 2 * np.rint(radius * np.stack([np.cos(angle), np.sin(angle)], axis=1)).astype(np.int64)
    following = np.roll(outer, -1, axis=0)
    midpoint = (outer + following) // 2  # exact: coordinates are even
    edge = following - outer
    inward = np.stack([-edge[:, 1], edge[:, 0]], axis=1)  # left normal: inside for CCW
    inner = midpoint + np.rint(inward / 200).astype(np.int64)
    points = np.empty((n, 2), dtype=np.int64)
    points[0::2], points[1::2] = outer, inner
    return points + 2 * radius


#: Directions of the two lines of the Cross set.
CROSS_DIRECTIONS = ((1.0, 0.3), (0.3, -1.0))
#: Largest distance of a Cross point from its line (share of the side).
CROSS_OFFSET = 0.0005


def cross(n: int = 100, *, seed: Seed = 0) -> np.ndarray:
    """Points near two crossing lines (Fig. 12 right): n/2 evenly spaced along each
    line through the centre (parameters (k + 1/2)/(n/2) - 1/2), each moved off its
    line by a uniform offset of at most :data:`CROSS_OFFSET` of the side.

    Calibrated on the paper's pairing column (97.91 %, e = 20): optimal DT pairing
    averages 98.1 % over seeds 0-4 (median edge ratio e about 17); randomly spaced
    points with four times the offset gave 93 %.  An odd n puts the extra point on
    the first line.
    """
    n = _check_n(n)
    rng = generator(seed)
    directions = np.array(CROSS_DIRECTIONS)
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    counts = (n - n // 2, n // 2)
    parts = []
    for direction, count in zip(directions, counts, strict=True):
        t = (np.arange(count) + 0.5) / count - 0.5
        offset = rng.uniform(-CROSS_OFFSET, CROSS_OFFSET, size=count)
        normal = np.array([-direction[1], direction[0]])
        parts.append(0.5 + t[:, None] * direction + offset[:, None] * normal)
    points = np.rint(np.concatenate(parts) * (SPAN - 1)).astype(np.int64)
    if len(np.unique(points, axis=0)) < n:
        raise InputError(f"cross: {n} points are too many for distinct grid points")
    return points


# ------------------------------------------------------------- degenerate families


def grid(n: int = 100, *, seed: Seed = None) -> np.ndarray:
    """The k x k integer grid, k = isqrt(n) (n must be a perfect square >= 4)."""
    n = _check_n(n, 4)
    k = math.isqrt(n)
    if k * k != n:
        raise InputError(f"grid needs a perfect square n, got {n}")
    x, y = np.meshgrid(np.arange(k), np.arange(k))
    return np.stack([x.ravel(), y.ravel()], axis=1).astype(np.int64)


def few_lines(n: int = 60, *, seed: Seed = 0, lines: int = 3) -> np.ndarray:
    """n distinct points exactly on `lines` random integer lines y = a x + b."""
    n = _check_n(n, 3)
    rng = generator(seed)
    slope = rng.integers(-3, 4, size=lines)
    slope[0] = 0 if lines > 1 else 1
    if lines > 1 and len(set(slope.tolist())) < 2:
        slope[1] = slope[0] + 1
    intercept = rng.integers(0, 1000, size=lines)

    def candidates(k: int) -> np.ndarray:
        line = rng.integers(0, lines, size=k)
        x = rng.integers(0, 1000, size=k)
        return np.stack([x, slope[line] * x + intercept[line]], axis=1)

    return _distinct(candidates, n)


#: x^2 + y^2 = COCIRCULAR_RADIUS^2 has 4 * 3^4 = 324 integer solutions.
COCIRCULAR_RADIUS = 5 * 13 * 17 * 29


def cocircular(n: int = 60, *, seed: Seed = 0) -> np.ndarray:
    """n distinct integer points exactly on the circle x^2 + y^2 = 32045^2 (n <= 324)."""
    n = _check_n(n, 1)
    r = COCIRCULAR_RADIUS
    x = np.arange(-r, r + 1, dtype=np.int64)
    y2 = r * r - x * x
    y = np.rint(np.sqrt(y2)).astype(np.int64)
    on = y * y == y2
    upper = np.stack([x[on], y[on]], axis=1)
    lower = upper[upper[:, 1] > 0] * np.array([1, -1])
    everything = np.concatenate([upper, lower])
    if n > len(everything):
        raise InputError(f"cocircular has only {len(everything)} points, asked for {n}")
    rng = generator(seed)
    return everything[np.sort(rng.choice(len(everything), size=n, replace=False))]


def duplicated(n: int = 100, *, seed: Seed = 0) -> np.ndarray:
    """n points of which about 20 % repeat earlier ones (n - n // 5 distinct)."""
    n = _check_n(n, 2)
    rng = generator(seed)
    distinct = random_uniform(n - n // 5, seed=seed)
    repeats = distinct[rng.integers(0, len(distinct), size=n // 5)]
    points = np.concatenate([distinct, repeats])
    return points[rng.permutation(n)]


def huge(n: int = 100, *, seed: Seed = 0) -> list[tuple[int, int]]:
    """Python-int points near (10**30, 10**30) with 70-bit offsets: far beyond
    float64's exact range, so every decision needs exact arithmetic."""
    n = _check_n(n)
    rng = generator(seed)
    base = random_uniform(n, seed=seed)
    low_bits = rng.integers(0, 2**40, size=(n, 2))
    return [
        (10**30 + (int(x) << 50) + int(a), 10**30 + (int(y) << 50) + int(b))
        for (x, y), (a, b) in zip(base.tolist(), low_bits.tolist(), strict=True)
    ]


def tiny(n: int = 100, *, seed: Seed = 0) -> list[tuple[Fraction, Fraction]]:
    """Fractions of size about 1e-30: random_uniform points divided by 10**36."""
    n = _check_n(n)
    scale = 10**36
    return [
        (Fraction(x, scale), Fraction(y, scale)) for x, y in random_uniform(n, seed=seed).tolist()
    ]


def thirds(n: int = 100, *, seed: Seed = 0) -> list[tuple[Fraction, Fraction]]:
    """Rationals that no float holds: x = a/3, y = b/7 plus 1/9 offsets, a, b random."""
    n = _check_n(n)
    rng = generator(seed)
    base = random_uniform(n, seed=seed) % 3000
    shift = rng.integers(0, 2, size=(n, 2))
    points = {
        (Fraction(int(a), 3) + Fraction(int(s), 9), Fraction(int(b), 7) + Fraction(int(t), 9))
        for (a, b), (s, t) in zip(base.tolist(), shift.tolist(), strict=True)
    }
    ordered = sorted(points)
    while len(ordered) < n:  # collisions are rare; top up deterministically
        k = len(ordered)
        ordered.append((Fraction(3001 + k, 3), Fraction(k, 7)))
    order = rng.permutation(len(ordered))[:n]
    return [ordered[i] for i in order]


# ------------------------------------------------------------- registries


@dataclass(frozen=True)
class Family:
    """A named generator and its default size."""

    name: str
    generator: Callable[..., Any]
    n: int
    degenerate: bool = False

    def generate(self, n: int | None = None, *, seed: Seed = 0) -> Any:
        """The family's points at size `n` (default: the family's own)."""
        return self.generator(self.n if n is None else n, seed=seed)


@dataclass(frozen=True)
class PaperRow:
    """One line of the paper's Table 1: rate (%), f, α, β, e for QUADs and pairing."""

    n: int
    quads: tuple[float, float, float, float, float]
    pairing: tuple[float, float, float, float, float]

    def summary(self) -> str:
        """One line: n and both methods' rates as the paper printed them."""
        return f"n {self.n}: QUADs {self.quads[0]:g} %, pairing {self.pairing[0]:g} %"

    def to_json(self) -> dict[str, dict[str, float]]:
        """``{"quads": {...}, "pairing": {...}}`` keyed rate, f, alpha, beta, e."""
        keys = ("rate", "f", "alpha", "beta", "e")
        return {
            "quads": dict(zip(keys, self.quads, strict=True)),
            "pairing": dict(zip(keys, self.pairing, strict=True)),
        }


FAMILIES: dict[str, Family] = {
    family.name: family
    for family in (
        Family("Random", random_uniform, 700),
        Family("Blocks", blocks, 255),
        Family("BlocksFilled", blocks_filled, 280),
        Family("Graph", graph, 380),
        Family("Extreme", extreme, 100),
        Family("DoubleCircle", double_circle, 40),
        Family("Cross", cross, 100),
        Family("curves", curves, 380),
        Family("grid", grid, 100, degenerate=True),
        Family("few_lines", few_lines, 60, degenerate=True),
        Family("cocircular", cocircular, 60, degenerate=True),
        Family("duplicated", duplicated, 100, degenerate=True),
        Family("huge", huge, 100, degenerate=True),
        Family("tiny", tiny, 100, degenerate=True),
        Family("thirds", thirds, 100, degenerate=True),
    )
}

#: The paper's Table 1, copied exactly: name -> (family, row).
PAPER_TABLE1: dict[str, PaperRow] = {
    "Random": PaperRow(700, (97.08, 0.31, 142, 44, 3.4), (95.91, 0.32, 140, 44, 3.3)),
    "Blocks": PaperRow(255, (94.67, 0.28, 149, 37, 2.8), (93.03, 0.32, 142, 43, 2.6)),
    "BlocksFilled": PaperRow(280, (94.81, 0.31, 146, 39, 2.8), (94.07, 0.34, 142, 44, 2.5)),
    "Graph": PaperRow(380, (95.62, 0.21, 148, 39, 4.3), (92.60, 0.24, 140, 45, 4.3)),
    "Extreme": PaperRow(100, (75.00, 0.14, 166, 16, 3.8), (50.00, 0.54, 130, 43, 2.9)),
    "DoubleCircle": PaperRow(40, (51.72, 0.10, 162, 14, 5.6), (48.28, 0.06, 166, 11, 3.8)),
    "Cross": PaperRow(100, (96.88, 0.04, 156, 28, 20.0), (97.91, 0.05, 142, 40, 20.0)),
}

#: The 7 families of Table 1 with the paper's numbers.
PAPER_FAMILIES: dict[str, tuple[Family, PaperRow]] = {
    name: (FAMILIES[name], row) for name, row in PAPER_TABLE1.items()
}
