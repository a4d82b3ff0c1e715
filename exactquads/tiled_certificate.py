"""The certificate by tiles: :func:`exactquads.certify` of an answer of any size,
each tile a task on any executor, every process holding a tile's share.

The plane is cut into cells of about ``tile_size`` points (slabs of equal count
by the exact x rank, each cut into cells of equal count by the y rank). Every
quad that passes the row checks (shape, indices, strictly convex) belongs to
the cell of its smallest vertex (a function of its vertex set). A tile's task
is :func:`exactquads.certify` itself, run on

- the tile's quads: the quads it owns, and every other quad whose bounding box
  meets the rectangle ``R`` that holds the owned quads' bounding boxes;
- the tile's points: every point of S in ``R`` (in exact rank space) and the
  vertices of those other quads.

Why each decision is the one :func:`exactquads.certify` makes on all of S:

- *Emptiness* of an owned quad: a point of S in the closed quad lies in its
  bounding box, hence in ``R``, hence among the tile's points; the tile's
  points are points of S, so the tile finds exactly the points of S in the
  quad. Only owned quads' emptiness is kept.
- *Duplicates*: equal vertex sets have the same smallest vertex, so every copy
  of a quad is owned by one tile, which finds them all.
- *Overlaps*: certify decides a pair from the two quads' vertices alone (a
  proper crossing of edges, an edge equal to a diagonal). Two overlapping
  quads have meeting bounding boxes, so the owner of either has the other
  among its quads and decides the pair; pairs found twice are counted once.
- The row checks run in the caller's process on chunks of rows, with the
  caller's indices (certify's own check).
- *The hull* (h and q): a point on the hull boundary of S is on the hull
  boundary of its cell, so the hull of the cells' hull boundary points has
  the boundary of S.

So the report has the same ``valid``, ``counts``, ``n``, ``h``, ``q``,
``rate`` and ``quads`` as :func:`exactquads.certify`, and the same problems
when they all fit in ``max_problems`` (listed row checks first, then the
tiles' kinds in certify's order). Quads only: a mesh (``triangles``) is
certified by :func:`exactquads.certify`.

Examples
--------
>>> grid = [(x, y) for y in range(4) for x in range(4)]
>>> cells = [[a, a + 1, a + 5, a + 4] for a in (0, 1, 2, 4, 5, 6, 8, 9, 10)]
>>> report = certify_tiled(grid, cells, tile_size=4)
>>> report.valid, report.rate
(True, 100.0)
>>> certify_tiled(grid, [[0, 2, 10, 8]], tile_size=4).counts
{'point_inside': 1, 'point_on_boundary': 4}
"""

from __future__ import annotations

import re
import sys
from collections import deque
from concurrent.futures import Executor
from typing import Any

import numpy as np

from exactquads.certificate import (
    CertificateReport,
    Problem,
    _check_elements,
    _Problems,
    _report,
    certify,
    hull,
)
from exactquads.errors import InputError
from exactquads.geometry.points import PointSet, as_point_set
from exactquads.plugins import as_executor

__all__ = ["TILE_POINTS", "certify_tiled"]

#: Points per cell by default (a cell of 10^5 points certifies in about 0.3 GiB).
TILE_POINTS = 100_000
#: Quad rows checked per chunk in the caller's process.
ROW_CHUNK = 500_000
#: Tasks submitted to an executor at once (each holds its tile's points and quads).
IN_FLIGHT = 8
#: The kinds a tile decides, in the order certify lists them.
TILE_KINDS = ("duplicate_quad", "point_inside", "point_on_boundary", "overlap")


def certify_tiled(
    points: Any,
    quads: Any,
    *,
    tile_size: int = TILE_POINTS,
    executor: Any = None,
    max_problems: int = 20,
) -> CertificateReport:
    """:func:`exactquads.certify` of `quads`, cut into tiles of about `tile_size`
    points run on `executor` (a ``concurrent.futures.Executor`` or a dask
    ``Client``; None runs them here, one after another).

    Same report as certify (see the module docstring); raises
    :class:`~exactquads.errors.InputError` where certify does, and for a
    `tile_size` below 1.
    """
    if isinstance(tile_size, bool) or not isinstance(tile_size, int) or tile_size < 1:
        raise InputError(f"tile_size must be a positive integer, got {tile_size!r}")
    pool = as_executor(executor)
    ps = as_point_set(points)
    problems = _Problems(max_problems)
    rows, ids, m = _check_rows(ps, quads, problems)
    tasks = _tasks(ps, rows, ids, tile_size)
    answers = list(_bounded_map(pool, _certify_tile, tasks) if pool else map(_certify_tile, tasks))
    for kind in TILE_KINDS:
        found = sorted({p for answer in answers for p in answer[kind]})
        problems.add(kind, len(found), lambda k, f=found: f[k][-1])
    # a point on the hull boundary of S is on the hull boundary of its cell
    candidates = np.unique(np.concatenate([answer["hull"] for answer in answers]))
    vertices, boundary = hull(ps.ints[candidates])
    return _report(ps, vertices, boundary, m, problems)


def _bounded_map(pool: Executor, function, tasks, window: int = IN_FLIGHT):
    """``pool.map(function, tasks)`` in order, with at most `window` tasks
    submitted at once (``Executor.map`` would build every task first)."""
    pending: deque = deque()
    for task in tasks:
        pending.append(pool.submit(function, task))
        if len(pending) >= window:
            yield pending.popleft().result()
    while pending:
        yield pending.popleft().result()


def _check_rows(
    ps: PointSet, quads: Any, problems: _Problems
) -> tuple[np.ndarray, np.ndarray, int]:
    """Certify's row checks, chunk by chunk: (CCW distinct-point rows that passed,
    their caller rows, rows given); problems name the caller's rows."""
    if not isinstance(quads, np.ndarray):
        try:
            quads = list(quads)
        except TypeError:
            return _check_elements(ps, quads, 4, "quad", problems)  # raises InputError
    kept, kept_ids = [np.zeros((0, 4), dtype=np.int64)], [np.zeros(0, dtype=np.int64)]
    for begin in range(0, max(len(quads), 1), ROW_CHUNK):
        chunk = _Problems(problems.cap - len(problems.listed))
        rows, ids, _ = _check_elements(ps, quads[begin : begin + ROW_CHUNK], 4, "quad", chunk)
        kept.append(_index(rows))
        kept_ids.append(_index(ids + begin))
        problems.listed.extend(_shift_rows(p, begin) for p in chunk.listed)
        for kind, count in chunk.counts.items():
            problems.counts[kind] = problems.counts.get(kind, 0) + count
        problems.quads_invalid |= chunk.quads_invalid
    return np.concatenate(kept), np.concatenate(kept_ids), len(quads)


def _shift_rows(problem: Problem, offset: int) -> Problem:
    """`problem` of a chunk of rows starting at `offset`, naming the caller's rows."""
    if not offset:
        return problem
    return _relabel(problem, lambda r: r + offset, lambda p: p)


_ROW = re.compile(r"(?<=\brow )\d+|(?<=\brows )\d+|(?<=\d and )\d+")
_POINT = re.compile(r"(?<=\bpoint )\d+")


def _relabel(problem: Problem, row, point) -> Problem:
    """`problem` with its rows and points (in its fields and its message) mapped."""
    message = _ROW.sub(lambda match: str(row(int(match.group()))), problem.message)
    message = _POINT.sub(lambda match: str(point(int(match.group()))), message)
    return Problem(
        problem.kind,
        tuple(row(r) for r in problem.rows),
        message,
        problem.element,
        tuple(point(p) for p in problem.points),
    )


def _index(values: np.ndarray) -> np.ndarray:
    """Indices as int32 (half the memory of int64) when they fit."""
    return values.astype(np.int32) if values.size == 0 or values.max() < 2**31 else values


def _ranks(ps: PointSet) -> tuple[np.ndarray, np.ndarray]:
    """The exact dense ranks of x and y (order-preserving), int32."""
    return tuple(_index(np.unique(ps.ints[:, c], return_inverse=True)[1].ravel()) for c in (0, 1))


def _cells(rx: np.ndarray, ry: np.ndarray, tile_size: int) -> tuple[np.ndarray, np.ndarray]:
    """Points in cells of about `tile_size`: slabs of equal count by x rank, each
    cut into cells of equal count by y rank (exact ranks, ties by row).  Returns
    (the points sorted by cell, where each cell starts in that order)."""
    n = len(rx)
    count = max(1, -(-n // tile_size))
    slabs = max(1, int(np.ceil(np.sqrt(count))))
    per_slab = -(-count // slabs)
    slab = np.empty(n, dtype=np.int32)
    slab[np.argsort(rx, kind="stable")] = _index(np.arange(n, dtype=np.int64) * slabs // n)
    order = _index(np.argsort(slab.astype(np.int64) * (int(ry.max()) + 1) + ry, kind="stable"))
    first = np.searchsorted(slab[order], np.arange(slabs + 1))  # slab s: first[s]..first[s+1]
    size = np.diff(first)
    k = np.arange(per_slab)
    starts = first[:-1, None] + (k * size[:, None] + per_slab - 1) // per_slab
    return order, np.append(starts.ravel(), n)


def _boxes(rx: np.ndarray, ry: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Rank bounding boxes ``(x0, x1, y0, y1)`` of distinct-point rows, int32."""
    boxes = np.empty((len(rows), 4), dtype=np.int32)
    for axis, rank in ((0, rx), (2, ry)):
        boxes[:, axis] = boxes[:, axis + 1] = rank[rows[:, 0]]
        for c in (1, 2, 3):
            r = rank[rows[:, c]]
            np.minimum(boxes[:, axis], r, out=boxes[:, axis])
            np.maximum(boxes[:, axis + 1], r, out=boxes[:, axis + 1])
    return boxes


def _tasks(ps: PointSet, rows: np.ndarray, ids: np.ndarray, tile_size: int):
    """One task per cell: its points (for the hull) and, when it owns quads, what
    :func:`_certify_tile` needs."""
    rx, ry = _ranks(ps)
    by_cell, cell_start = _cells(rx, ry, tile_size)
    cells = len(cell_start) - 1
    cell_of = np.empty(ps.n, dtype=np.int32)
    cell_of[by_cell] = np.repeat(np.arange(cells, dtype=np.int32), np.diff(cell_start))
    owner = cell_of[rows.min(axis=1)] if len(rows) else np.zeros(0, dtype=np.int32)
    del cell_of
    boxes = _boxes(rx, ry, rows)
    by_x0 = _index(np.argsort(boxes[:, 0], kind="stable"))
    sorted_x0 = boxes[by_x0, 0]
    widest = int((boxes[:, 1] - boxes[:, 0]).max(initial=0))
    points_by_x = _index(np.argsort(rx, kind="stable"))
    sorted_rx = rx[points_by_x]
    by_owner = _index(np.argsort(owner, kind="stable"))
    starts = np.searchsorted(owner[by_owner], np.arange(cells + 1))
    for t in range(cells):
        own_points = np.sort(by_cell[cell_start[t] : cell_start[t + 1]])
        owned = by_owner[starts[t] : starts[t + 1]]
        if not len(owned):
            if len(own_points):
                yield {"hull": ps.ints[own_points], "hull_ids": own_points}
            continue
        x0, x1 = boxes[owned, 0].min(), boxes[owned, 1].max()
        y0, y1 = boxes[owned, 2].min(), boxes[owned, 3].max()
        lo, hi = np.searchsorted(sorted_x0, [x0 - widest, x1 + 1])
        near = by_x0[lo:hi]
        b = boxes[near]
        near = near[(b[:, 1] >= x0) & (b[:, 2] <= y1) & (b[:, 3] >= y0) & (owner[near] != t)]
        lo, hi = np.searchsorted(sorted_rx, [x0, x1 + 1])
        slab = points_by_x[lo:hi]
        inside = slab[(ry[slab] >= y0) & (ry[slab] <= y1)]
        members = np.concatenate([owned, near])
        order = np.argsort(members, kind="stable")  # caller order: certify's listing order
        members = members[order]
        local = np.union1d(inside, rows[near].ravel())
        yield {
            "hull": ps.ints[own_points],
            "hull_ids": own_points,
            "ints": ps.ints[local],
            "rows": np.searchsorted(local, rows[members]),
            "owned": order < len(owned),
            "caller_rows": ids[members],
            "caller_points": ps.original[local],
            "distinct": local,
        }


def _certify_tile(task: dict[str, Any]) -> dict[str, Any]:
    """Certify one tile: the hull boundary of its cell's points (``"hull"``, as
    distinct points) and per kind its decisions, each a tuple ending in the
    :class:`~exactquads.certificate.Problem` (caller's rows and points) and
    starting with the key certify lists it by."""
    out: dict[str, Any] = {kind: [] for kind in TILE_KINDS}
    out["hull"] = task["hull_ids"][hull(task["hull"])[1]]
    if "rows" not in task:
        return out
    report = certify(task["ints"], task["rows"], max_problems=sys.maxsize)
    owned, caller_rows = task["owned"], task["caller_rows"]
    caller_points, distinct, rows = task["caller_points"], task["distinct"], task["rows"]
    for problem in report.problems:
        if problem.kind not in out or (problem.kind != "overlap" and not owned[problem.rows[0]]):
            continue
        named = _relabel(problem, lambda r: int(caller_rows[r]), lambda p: int(caller_points[p]))
        if problem.kind == "duplicate_quad":
            key = (tuple(np.sort(distinct[rows[problem.rows[0]]]).tolist()), named.rows)
        elif problem.kind == "overlap":
            key = (tuple(sorted(named.rows)),)
        else:
            key = (named.rows, int(distinct[problem.points[0]]))
        out[problem.kind].append((*key, named))
    return out
