"""Where a mesh fails to cover its convex hull exactly once, by edge counting.

The elements of a conforming mesh of the hull, each walked counter-clockwise,
use every hull edge (between consecutive hull boundary points) once in the
hull's direction and every inner edge once in each direction.  So a hull
edge no element walks has an uncovered region just inside it; an element
edge walked twice in one direction has a region covered twice just to its
left; an inner edge walked one way only has an uncovered region just to its
right.  For each such edge the kit names a witness: a point off the edge's
midpoint, moved towards the region by 2**-k times the edge's length for the
first k at which exact tests confirm it (strictly inside the hull and
in no closed element; or strictly inside both elements).  Rows that are not
proper elements (wrong length, bad indices, collinear or non-convex corners)
are left out: they are reported on their own.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import numpy as np

from exactquads.certificate import hull
from exactquads.geometry.predicates import orient2d
from exactquads.testing.caller import CallerPoints, listed

__all__ = ["coverage_gaps"]

#: Smallest step 2**-STEPS (times the edge length) tried for a witness point.
STEPS = 4096


def coverage_gaps(points: CallerPoints, answer: dict[str, Any], limit: int) -> list[str]:
    """Up to `limit` sentences placing the uncovered and doubly covered regions."""
    ps = points.ps
    elements = {}
    walked: dict[tuple[int, int], list[tuple[str, int, int]]] = {}
    for element, rows in answer.items():
        cycles, row_ids = _ccw_cycles(points, rows, 4 if element == "quad" else 3)
        elements[element] = cycles
        width = cycles.shape[1]
        for position, (cycle, r) in enumerate(zip(cycles.tolist(), row_ids, strict=True)):
            for k in range(width):
                key = (cycle[k], cycle[(k + 1) % width])
                walked.setdefault(key, []).append((element, r, position))
    boundary = hull(ps)[1].tolist()
    rim = list(zip(boundary, boundary[1:] + boundary[:1], strict=True))
    gaps: list[tuple[str, int, int, list[tuple[str, int, int]]]] = []
    if len(boundary) > 2:
        gaps += [("hull", i, j, []) for i, j in rim if (i, j) not in walked]
    twice: set[tuple[Any, ...]] = set()  # one sentence per pair of elements
    for (i, j), who in walked.items():
        if len(who) > 1 and (who[0], who[1]) not in twice:
            twice.add((who[0], who[1]))
            gaps.append(("twice", i, j, who[:2]))
        elif len(who) == 1 and (j, i) not in walked and {(i, j), (j, i)}.isdisjoint(rim):
            gaps.append(("outside", i, j, who))
    space = _Space(points, elements, boundary)
    return [space.sentence(*gap) for gap in gaps[:limit]]


class _Space:
    """The exact tests behind a witness point, on the integer grid of the points."""

    def __init__(self, points: CallerPoints, elements: dict[str, np.ndarray], boundary: list[int]):
        self.points = points
        self.grid = points.ps.ints.astype(object)
        self.elements = {name: self.grid[cycles] for name, cycles in elements.items()}
        self.hull = self.grid[np.array(boundary, dtype=np.int64)][None, :, :]

    def sentence(self, kind: str, i: int, j: int, owners: list[tuple[str, int, int]]) -> str:
        names = [f"{element} row {r}" for element, r, _ in owners]
        points = self.points
        ci, cj = points.caller(i), points.caller(j)
        edge = f"{ci}-{cj} (from {points.point(ci)} to {points.point(cj)})"
        if kind == "twice":
            place = f"just left of edge {edge}"
            witness = self._witness(i, j, lambda p, s: self._inside_both(p, s, owners))
            what = f"inside both {names[0]} and {names[1]}"
        else:
            place = (
                f"just inside hull edge {edge}" if kind == "hull" else f"just outside edge {edge}"
            )
            if kind == "outside":
                place += f" of {names[0]}"
                i, j = j, i  # the region lies right of i -> j: left of j -> i
            witness = self._witness(i, j, self._uncovered)
            what = "in no element"
        if witness is None:
            return f"{'covered twice' if kind == 'twice' else 'uncovered'}: {place}"
        label = "covered twice" if kind == "twice" else "uncovered"
        return f"{label}: {points.exact_point(witness)}, {place}, is {what}"

    def _witness(self, i: int, j: int, test: Any) -> tuple[Fraction, Fraction] | None:
        """A point left of i -> j near its midpoint passing `test`, in caller units:
        the midpoint moved by 2**-k times the edge's length, k = 1..8, then
        doubling to 2**-STEPS (thin slivers), rounded to floats first for float
        input; then simplified to small denominators where they still pass."""
        ps = self.points.ps
        a, b = ps.to_exact(i), ps.to_exact(j)
        middle = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
        normal = (a[1] - b[1], b[0] - a[0])  # left of i -> j, as long as the edge
        k = 1
        while k <= STEPS:
            exact = (middle[0] + normal[0] / 2**k, middle[1] + normal[1] / 2**k)
            tries = [exact]
            if self.points.floats and all(abs(v) < 2**1000 for v in exact):
                tries.insert(0, tuple(Fraction(float(v)) for v in exact))
            for candidate in tries:
                if self._passes(candidate, test):
                    return self._simpler(candidate, test)
            k = k + 1 if k < 8 else 2 * k
        return None

    def _simpler(self, xy: tuple[Fraction, Fraction], test: Any) -> tuple[Fraction, Fraction]:
        """A point passing `test` with small denominators, near `xy` (which passes)."""
        bits = max(v.denominator.bit_length() for v in xy)
        for b in range(1, bits, 4):
            candidate = tuple(v.limit_denominator(2**b) for v in xy)
            if self._passes(candidate, test):
                return candidate
        return xy

    def _passes(self, xy: tuple[Fraction, Fraction], test: Any) -> bool:
        """`test` on the point `xy` (caller units) written as integers over a scale."""
        ps = self.points.ps
        gx, gy = ((v - o) / ps.unit for v, o in zip(xy, ps.offset, strict=True))
        scale = math.lcm(gx.denominator, gy.denominator)
        return test(
            (gx.numerator * (scale // gx.denominator), gy.numerator * (scale // gy.denominator)),
            scale,
        )

    def _uncovered(self, p: tuple[int, int], scale: int) -> bool:
        if not _turns(self.hull, p, scale)[0].min() > 0:
            return False
        return not any(
            (_turns(corners, p, scale) >= 0).all(axis=1).any()
            for corners in self.elements.values()
            if len(corners)
        )

    def _inside_both(self, p: tuple[int, int], scale: int, owners: list[Any]) -> bool:
        return all(
            _turns(self.elements[element][position : position + 1], p, scale).min() > 0
            for element, _, position in owners
        )


def _turns(corners: np.ndarray, p: tuple[int, int], scale: int) -> np.ndarray:
    """(m, w) signs of p / scale against each edge of m counter-clockwise polygons."""
    u, v = corners, np.roll(corners, -1, axis=1)
    cross = (v[..., 0] - u[..., 0]) * (p[1] - scale * u[..., 1]) - (v[..., 1] - u[..., 1]) * (
        p[0] - scale * u[..., 0]
    )
    cross = np.asarray(cross, dtype=object)
    return (cross > 0).astype(np.int64) - (cross < 0).astype(np.int64)


def _ccw_cycles(points: CallerPoints, rows: Any, width: int) -> tuple[np.ndarray, list[int]]:
    """The proper elements among `rows`: distinct-point corners counter-clockwise,
    and their row numbers."""
    ps = points.ps
    table, row_ids = [], []
    for r, row in enumerate(listed(rows)):
        values = listed(row)
        if len(values) == width and all(
            isinstance(v, (int, np.integer)) and not isinstance(v, bool) and 0 <= v < ps.n_input
            for v in values
        ):
            corners = [int(ps.inverse[int(v)]) for v in values]
            if len(set(corners)) == width:
                table.append(corners)
                row_ids.append(r)
    cycles = np.array(table, dtype=np.int64).reshape(-1, width)
    if width == 4 and len(cycles):
        cycles = _convex_order(ps, cycles)
    turns = np.stack(
        [
            orient2d(ps, cycles[:, k], cycles[:, (k + 1) % width], cycles[:, (k + 2) % width])
            for k in range(width)
        ]
    ).reshape(width, -1)
    left, right = (turns > 0).all(axis=0), (turns < 0).all(axis=0)
    cycles[right] = cycles[right][:, ::-1]
    keep = left | right
    return cycles[keep], [r for r, k in zip(row_ids, keep.tolist(), strict=True) if k]


def _convex_order(ps: Any, quads: np.ndarray) -> np.ndarray:
    """Each quad's corners reordered so that its diagonals are (0, 2) and (1, 3)
    when it is convex: 0-2 is a diagonal iff 1 and 3 lie on opposite sides of it."""
    c0, c1, c2, c3 = quads.T

    def opposite(p: np.ndarray, q: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return orient2d(ps, p, q, u).astype(np.int16) * orient2d(ps, p, q, v) < 0

    return np.where(
        opposite(c0, c2, c1, c3)[:, None],
        quads,
        np.where(opposite(c0, c1, c2, c3)[:, None], quads[:, [0, 2, 1, 3]], quads[:, [0, 1, 3, 2]]),
    )
