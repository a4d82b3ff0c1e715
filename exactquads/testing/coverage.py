"""Where a mesh fails to cover its convex hull exactly once, by edge counting.

The elements of a conforming mesh of the hull, each walked counter-clockwise,
use every hull edge (between consecutive hull boundary points) once in the
hull's direction and every inner edge once in each direction.  So a hull
edge no element walks has an uncovered region just inside it; an element
edge walked twice in one direction has a region covered twice just to its
left; an inner edge walked one way only has an uncovered region just to its
right.  The kit quotes the edge, its ends and its midpoint (a point on the
boundary of the region, in the caller's units) with the element it belongs
to.  Rows that are not proper elements (wrong length, bad indices, collinear
or non-convex corners) are left out: they are reported on their own.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from exactquads.certificate import hull
from exactquads.geometry.predicates import orient2d
from exactquads.testing.caller import CallerPoints

__all__ = ["coverage_gaps"]


def coverage_gaps(points: CallerPoints, answer: dict[str, Any], limit: int) -> list[str]:
    """Up to `limit` sentences placing the uncovered and doubly covered regions."""
    ps = points.ps
    starts, ends, owners = [], [], []
    for element, rows in answer.items():
        cycles, row_ids = _ccw_cycles(points, rows, 4 if element == "quad" else 3)
        width = cycles.shape[1]
        for k in range(width):
            starts.append(cycles[:, k])
            ends.append(cycles[:, (k + 1) % width])
            owners.extend(f"{element} row {r}" for r in row_ids)
    a = np.concatenate(starts) if starts else np.zeros(0, dtype=np.int64)
    b = np.concatenate(ends) if ends else np.zeros(0, dtype=np.int64)
    walked: dict[tuple[int, int], list[str]] = {}
    for key, owner in zip(zip(a.tolist(), b.tolist(), strict=True), owners, strict=True):
        walked.setdefault(key, []).append(owner)
    boundary = hull(ps)[1].tolist()
    rim = set(zip(boundary, boundary[1:] + boundary[:1], strict=True))
    found = []
    for i, j in zip(boundary, boundary[1:] + boundary[:1], strict=True):
        if len(boundary) > 2 and (i, j) not in walked:
            edge = _edge(points, i, j)
            found.append(f"uncovered: just inside hull edge {edge}, no element's edge")
    twice: set[tuple[str, str]] = set()  # one sentence per pair of elements
    for (i, j), who in walked.items():
        if len(who) > 1 and (who[0], who[1]) not in twice:
            twice.add((who[0], who[1]))
            found.append(
                f"covered twice: just left of edge {_edge(points, i, j)}, "
                f"inside both {who[0]} and {who[1]}"
            )
        elif len(who) == 1 and (j, i) not in walked and (i, j) not in rim and (j, i) not in rim:
            found.append(
                f"uncovered: just outside edge {_edge(points, i, j)} of {who[0]}, "
                "where no element meets it"
            )
    return found[:limit]


def _edge(points: CallerPoints, i: int, j: int) -> str:
    """``i-j (from a to b, midpoint m)`` in caller indices and units."""
    ps = points.ps
    (x1, y1), (x2, y2) = ps.to_exact(i), ps.to_exact(j)
    middle = points.exact_point(((x1 + x2) / 2, (y1 + y2) / 2))
    ci, cj = points.caller(i), points.caller(j)
    return f"{ci}-{cj} (from {points.point(ci)} to {points.point(cj)}, midpoint {middle})"


def _ccw_cycles(points: CallerPoints, rows: Any, width: int) -> tuple[np.ndarray, list[int]]:
    """The proper elements among `rows`: distinct-point corners counter-clockwise,
    and their row numbers."""
    ps = points.ps
    table, row_ids = [], []
    for r, row in enumerate(_as_list(rows)):
        values = _as_list(row)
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

    order = np.where(
        opposite(c0, c2, c1, c3)[:, None],
        quads,
        np.where(opposite(c0, c1, c2, c3)[:, None], quads[:, [0, 2, 1, 3]], quads[:, [0, 1, 3, 2]]),
    )
    return order


def _as_list(value: Any) -> list[Any]:
    if isinstance(value, np.ndarray):
        return value.tolist()
    try:
        return list(value)
    except TypeError:
        return []
