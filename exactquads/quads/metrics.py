"""Rate and shape quality of a partial quadrangulation (paper, section 4).

For each quad: its maximum and minimum interior angle (degrees), the ratio of
its longest to its shortest edge, the radius ``r`` of the largest circle inside
it, the radius ``R`` of the smallest circle enclosing it, and
``f = sqrt(2) * r / R`` (1 exactly for squares).  Aggregated as in Table 1:
α = mean maximum angle, β = mean minimum angle, e = median edge ratio,
f = mean of the per-quad f.

Metrics are measurements, so they are computed in float64, but every edge
vector is first formed *exactly* from the integer coordinates and each quad is
scaled by its own longest edge: huge, tiny or far-from-origin inputs lose no
precision to cancellation.

Largest inscribed circle (Chebyshev centre).  For a convex polygon with edge
lines ``n_i . c <= b_i`` (unit outward normals ``n_i``) the largest inscribed
circle solves the linear programme: maximise ``r`` subject to
``n_i . c + r <= b_i``.  Its feasible set in ``(c, r)`` (with ``r >= 0``) is a
nonempty bounded polytope, so the optimum is attained at a vertex, where three
linearly independent constraints are tight; at the optimum ``r > 0``, so those
are three edge constraints.  For a quad there are four triples of edges.  Each
triple's system ``n_i . c + r = b_i`` is nonsingular: its matrix rows
``(n_i, 1)`` are dependent only if two of the unit normals coincide (three
distinct points on the unit circle are never collinear), and two edges of a
strictly convex quad never share an outward normal.  So we solve the four 3x3
systems (Cramer's rule, vectorised) and, for each solution ``(c_t, r_t)``, take
``min(r_t, distance from c_t to the fourth line)`` (clipped at 0): a circle of
that radius about ``c_t`` always lies inside the quad, and for the optimal
triple it is the optimum.  The largest of the four is ``r``, with no tolerance
needed.

Smallest enclosing circle of 4 points: it passes through 2 points as a diameter
or through 3 points, so it is the smallest among the 6 diametral circles and 4
circumcircles that contain all 4 points.

Examples
--------
>>> m = quad_metrics([(0, 0), (2, 0), (2, 2), (0, 2)], [[0, 1, 2, 3]])
>>> round(float(m.f[0]), 12), float(m.max_angle[0]), float(m.edge_ratio[0])
(1.0, 90.0, 1.0)
>>> m.to_json()["alpha"]
90.0
>>> m.summary()
'1 quads: alpha 90, beta 90, e 1, f 1'
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.hull import hull
from exactquads.geometry.points import PointSet
from exactquads.quads.validity import CallerRows

__all__ = [
    "HullSummary",
    "QuadMetrics",
    "enclosing_radius",
    "full_quad_count",
    "hull_summary",
    "inscribed_radius",
    "quad_count_bound",
    "quad_metrics",
    "rate",
]

_SQRT2 = math.sqrt(2.0)


def full_quad_count(n: int, h: int, *, collinear: bool = False) -> float | None:
    """q(n, h) = n - h/2 - 1, the number of quads of any full quadrangulation.

    A half-integer when `h` is odd (no full quadrangulation exists; q is still
    the denominator of the rate).  None for collinear sets, where it is undefined.

    Examples
    --------
    >>> full_quad_count(700, 20), full_quad_count(9, 7), full_quad_count(5, 5, collinear=True)
    (689.0, 4.5, None)
    """
    if collinear or n < 3:
        return None
    return n - h / 2 - 1


def quad_count_bound(n: int, h: int, *, collinear: bool = False) -> int:
    """floor(q(n, h)): no partial convex quadrangulation of S has more quads.

    Why: the edges and one diagonal of each quad are non-crossing segments between
    points of S, so they extend to a triangulation of S; every triangulation of n
    points with h on the hull boundary (collinear ones included) has 2n - h - 2
    triangles, and each quad (empty, so split by its diagonal alone) takes two of
    them.  0 when all points are collinear or n < 3.

    Examples
    --------
    >>> quad_count_bound(700, 20), quad_count_bound(9, 7), quad_count_bound(5, 5, collinear=True)
    (689, 4, 0)
    """
    if collinear or n < 3:
        return 0
    return (2 * n - h - 2) // 2


@dataclass(frozen=True)
class HullSummary:
    """What every method needs of the hull: its vertices and boundary points,
    h, whether the set is collinear, and the counting bound floor(q(n, h)).

    Attributes
    ----------
    vertices, boundary
        Strict hull vertices and every hull-boundary point, counter-clockwise
        (distinct-point indices; :func:`exactquads.geometry.hull.hull`).
    n, h, collinear
        Distinct points, points on the hull boundary, all on one line.
    ceiling
        floor(q(n, h)) (:func:`quad_count_bound`).
    """

    vertices: np.ndarray
    boundary: np.ndarray
    n: int
    h: int
    collinear: bool
    ceiling: int

    @property
    def convex(self) -> bool:
        """True when all n >= 4 points are strict hull vertices (the fan is optimal)."""
        return self.n >= 4 and len(self.vertices) == self.n


def hull_summary(points: PointSet) -> HullSummary:
    """The :class:`HullSummary` of a point set (its hull is computed once per set)."""
    vertices, boundary = hull(points)
    h, collinear = len(boundary), len(vertices) < 3
    ceiling = quad_count_bound(points.n, h, collinear=collinear)
    return HullSummary(vertices, boundary, points.n, h, collinear, ceiling)


def rate(count: int, n: int, h: int, *, collinear: bool = False) -> float | None:
    """Quads found as a percentage of q(n, h); None when q is undefined or not positive.

    Examples
    --------
    >>> rate(3, 9, 8)
    75.0
    """
    q = full_quad_count(n, h, collinear=collinear)
    if q is None or q <= 0:
        return None
    return 100.0 * count / q


@dataclass(frozen=True)
class QuadMetrics:
    """Per-quad shape measurements (float64 arrays of length m).

    Attributes
    ----------
    max_angle, min_angle
        Largest and smallest interior angle, in degrees.
    edge_ratio
        Longest edge over shortest edge (its median is Table 1's e).
    distance_ratio
        Longest over shortest of all 6 vertex distances, diagonals included: the
        paper's "vertex distance ratio" may mean this one (its medians match Table
        1's e far better on the Random family: 3.27 vs 3.3, against 2.69).
    inradius, circumradius
        Radius of the largest inscribed and the smallest enclosing circle, in the
        caller's units (exact integer grid times ``PointSet.unit``).
    f
        ``sqrt(2) * inradius / circumradius``, in (0, 1], 1 iff the quad is a square.
    """

    max_angle: np.ndarray
    min_angle: np.ndarray
    edge_ratio: np.ndarray
    distance_ratio: np.ndarray
    inradius: np.ndarray
    circumradius: np.ndarray
    f: np.ndarray

    @property
    def count(self) -> int:
        """Number of quads measured."""
        return len(self.f)

    def summary(self) -> str:
        """One line: the count and Table 1's aggregates (see :meth:`to_json`)."""
        if self.count == 0:
            return "0 quads measured"
        values = self.to_json()
        return f"{self.count} quads: " + ", ".join(
            f"{key} {values[key]:.4g}" for key in ("alpha", "beta", "e", "f")
        )

    def to_json(self) -> dict[str, Any]:
        """Table 1's aggregates: ``alpha``, ``beta``, ``e``, ``f`` (None when empty),
        and ``e_distances``, the median of `distance_ratio`."""
        if self.count == 0:
            return dict.fromkeys(("alpha", "beta", "e", "f", "e_distances"), None) | {"count": 0}
        return {
            "count": self.count,
            "alpha": float(np.mean(self.max_angle)),
            "beta": float(np.mean(self.min_angle)),
            "e": float(np.median(self.edge_ratio)),
            "f": float(np.mean(self.f)),
            "e_distances": float(np.median(self.distance_ratio)),
        }


def _edge_vectors(ps: PointSet, quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact edge vectors, as floats scaled per quad by the longest edge.

    Returns ``(vertices, scale)``: (m, 4, 2) vertex coordinates relative to the
    quad's first vertex divided by `scale`, and the (m,) scale in grid units.
    """
    P = ps.ints
    relative = P[quads] - P[quads[:, :1]]  # exact: int64 (|coords| < 2**62) or Python ints
    if relative.dtype == object:
        # Convert exactly-formed differences; huge ones go through Python floats.
        relative = np.array(
            [[[float(v) for v in pt] for pt in row] for row in relative.tolist()],
            dtype=np.float64,
        ).reshape(len(quads), 4, 2)
    else:
        relative = relative.astype(np.float64)
    edges = np.roll(relative, -1, axis=1) - relative
    scale = np.sqrt((edges**2).sum(axis=2)).max(axis=1)
    if (scale == 0).any():
        raise InputError("a quad has four equal points")
    return relative / scale[:, None, None], scale


def _inscribed(V: np.ndarray) -> np.ndarray:
    """Largest inscribed circle radius of CCW convex quads V (m, 4, 2)."""
    edge = np.roll(V, -1, axis=1) - V
    length = np.sqrt((edge**2).sum(axis=2))
    normal = np.stack([edge[..., 1], -edge[..., 0]], axis=2) / length[..., None]  # outward
    offset = (normal * V).sum(axis=2)  # n_i . c <= b_i inside
    best = np.zeros(len(V))
    for omitted in range(4):
        rows = [i for i in range(4) if i != omitted]
        A = np.concatenate([normal[:, rows], np.ones((len(V), 3, 1))], axis=2)  # (m, 3, 3)
        det = np.linalg.det(A)
        # Nonsingular for strictly convex quads (see the module notes); rows that
        # are not (bad input) get radius 0 from this triple instead of an error.
        regular = np.abs(det) > 1e-12
        A[~regular] = np.eye(3)
        solution = np.linalg.solve(A, offset[:, rows, None])[..., 0]  # (m, 3): cx, cy, r
        centre, radius = solution[:, :2], np.where(regular, solution[:, 2], 0.0)
        slack = offset[:, omitted] - (normal[:, omitted] * centre).sum(axis=1)
        best = np.maximum(best, np.clip(np.minimum(radius, slack), 0.0, None))
    return best


_PAIRS = [(i, j) for i in range(4) for j in range(i + 1, 4)]
_TRIPLES = [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)]


def _enclosing(V: np.ndarray) -> np.ndarray:
    """Smallest enclosing circle radius of 4-point sets V (m, 4, 2)."""
    candidates_centre = []
    candidates_radius = []
    for i, j in _PAIRS:
        centre = (V[:, i] + V[:, j]) / 2
        candidates_centre.append(centre)
        candidates_radius.append(np.sqrt(((V[:, i] - centre) ** 2).sum(axis=1)))
    for i, j, k in _TRIPLES:
        a, b, c = V[:, i], V[:, j], V[:, k]
        ba, ca = b - a, c - a
        d = 2 * (ba[:, 0] * ca[:, 1] - ba[:, 1] * ca[:, 0])
        with np.errstate(divide="ignore", invalid="ignore"):
            bb, cc = (ba**2).sum(axis=1), (ca**2).sum(axis=1)
            ux = (ca[:, 1] * bb - ba[:, 1] * cc) / d
            uy = (ba[:, 0] * cc - ca[:, 0] * bb) / d
        centre = a + np.stack([ux, uy], axis=1)
        radius = np.sqrt(ux**2 + uy**2)
        radius[~np.isfinite(radius)] = np.inf  # collinear triple: no circumcircle
        candidates_centre.append(centre)
        candidates_radius.append(radius)
    centres = np.stack(candidates_centre, axis=1)  # (m, 10, 2)
    radii = np.stack(candidates_radius, axis=1)  # (m, 10)
    distance = np.sqrt(((V[:, None, :, :] - centres[:, :, None, :]) ** 2).sum(axis=3))
    # Coordinates are scaled to a longest edge of 1: an absolute tolerance suffices.
    contains = (distance <= radii[:, :, None] * (1 + 1e-9) + 1e-12).all(axis=2)
    radii = np.where(contains, radii, np.inf)
    # The true smallest enclosing circle is one of the 10 candidates, so the
    # minimum is finite.
    return radii.min(axis=1)


def _distinct_quads(points: Any, quads: Any) -> tuple[PointSet, np.ndarray]:
    """The distinct points and the quads on them: indices are the caller's rows
    (:class:`~exactquads.quads.validity.CallerRows`); a row naming one point twice
    is not a quad."""
    door = CallerRows(points)
    rows = door.distinct(door.rows(quads, 4))
    ordered = np.sort(rows, axis=1)
    repeated = np.flatnonzero((ordered[:, 1:] == ordered[:, :-1]).any(axis=1))
    if repeated.size:
        raise InputError(f"quad row {int(repeated[0])} names one point twice: not a quad")
    return door.points, rows


def inscribed_radius(points: Any, quads: Any) -> np.ndarray:
    """Radius of the largest circle inside each strictly convex CCW quad (caller's units)."""
    ps, quads = _distinct_quads(points, quads)
    V, scale = _edge_vectors(ps, quads)
    return _inscribed(V) * scale * float(ps.unit)


def enclosing_radius(points: Any, quads: Any) -> np.ndarray:
    """Radius of the smallest circle enclosing each quad's 4 points (caller's units)."""
    ps, quads = _distinct_quads(points, quads)
    V, scale = _edge_vectors(ps, quads)
    return _enclosing(V) * scale * float(ps.unit)


def quad_metrics(points: Any, quads: Any) -> QuadMetrics:
    """Shape measurements of each quad of a partial quadrangulation.

    Parameters
    ----------
    points
        A PointSet or anything :func:`exactquads.geometry.points.as_point_set` accepts.
    quads
        (m, 4) point indices (the caller's rows; see :mod:`exactquads.quads.validity`),
        counter-clockwise, strictly convex.

    Returns
    -------
    QuadMetrics
        Per-quad arrays; ``.to_json()`` gives α, β, e, f of Table 1.
    """
    ps, quads = _distinct_quads(points, quads)
    V, scale = _edge_vectors(ps, quads)
    edge = np.roll(V, -1, axis=1) - V  # edge i runs from vertex i to i + 1
    length = np.sqrt((edge**2).sum(axis=2))
    incoming = np.roll(edge, 1, axis=1)  # edge ending at vertex i
    # interior angle at vertex i: between -incoming and edge
    cross = incoming[..., 0] * edge[..., 1] - incoming[..., 1] * edge[..., 0]
    dot = -(incoming * edge).sum(axis=2)
    angle = np.degrees(np.arctan2(np.abs(cross), dot))
    diagonals = np.sqrt(((V[:, [0, 1]] - V[:, [2, 3]]) ** 2).sum(axis=2))
    distances = np.concatenate([length, diagonals], axis=1)
    inradius = _inscribed(V)
    circumradius = _enclosing(V)
    unit = float(ps.unit)
    return QuadMetrics(
        max_angle=angle.max(axis=1),
        min_angle=angle.min(axis=1),
        edge_ratio=length.max(axis=1) / length.min(axis=1),
        distance_ratio=distances.max(axis=1) / distances.min(axis=1),
        inradius=inradius * scale * unit,
        circumradius=circumradius * scale * unit,
        f=_SQRT2 * inradius / circumradius,
    )
