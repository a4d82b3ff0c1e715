"""Tiled QUADs: memory bounded by the tile size, tiles run as tasks on any executor.

The plane is split into tiles by point count (a k-d split on the exact dense
ranks of the coordinates, so clusters and empty regions balance). Each tile
gets the closed rank rectangle ``R`` of its own points grown by a halo, and
sees exactly the points of S in ``R``. A worker runs QUADs on those points
(candidates, exact validity, exact intersection graph, greedy independent
set) and may only choose quads that

- lie in ``R`` (their bounding box does): every point of S that could lie in
  such a quad is in ``R``, hence among the points the tile saw, so the
  tile's exact emptiness test is the test against all of S;
- have a vertex among the tile's own points (others belong to a neighbour;
  the greedy still runs over every quad in ``R``, and only the chosen quads
  with an own vertex are kept, so seams see true degrees);
- do not overlap a quad already chosen by a neighbour: tiles are solved in
  colour classes, two tiles whose rectangles meet never in the same class,
  and a tile receives the chosen quads of earlier classes whose bounding box
  meets its ``R``; a candidate is dropped when the exact intersection graph
  (built on the tile's points plus those quads' vertices) joins it to one.

Quads of two tiles of one class lie in disjoint rectangles, so they cannot
overlap; with the rule above no two chosen quads overlap at all, and the
union is certified by :func:`exactquads.certify` as in the untiled pipeline.
Each tile's seed is ``SeedSequence(seed).spawn(tiles)[tile]`` and results are
gathered in tile order, so serial runs, process pools and dask clusters give
the same quads.

Examples
--------
>>> import numpy as np
>>> from exactquads.tiling import tiled_quadrangulate
>>> xy = np.random.default_rng(0).integers(0, 10**6, size=(600, 2))
>>> result = tiled_quadrangulate(xy, tile_size=150, iterations=5, seed=1)
>>> result.stats["tiles"], result.certificate().valid
(4, True)
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np

from exactquads.convex import convex_fan
from exactquads.errors import InputError
from exactquads.geometry.hull import hull
from exactquads.geometry.points import PointSet, as_point_set
from exactquads.geometry.predicates import canonical_rotation
from exactquads.mis.greedy import greedy_vertices
from exactquads.quads.candidates import candidate_quads, candidate_source
from exactquads.quads.graph import intersection_graph
from exactquads.quads.metrics import quad_count_bound
from exactquads.result import Quadrangulation, certified
from exactquads.seeds import integer_seed

__all__ = [
    "AUTO_TILE_POINTS",
    "DEFAULT_TILE_SIZE",
    "HALO",
    "Tile",
    "auto_tile_size",
    "colour_classes",
    "make_tiles",
    "solve_tile",
    "tiled_quadrangulate",
]

#: Own points per tile by default (a tile of 10^4 points and its halo peak at
#: about 0.6 GiB with 100 liftings; see docs/scaling.md).
DEFAULT_TILE_SIZE = 10_000
#: quadrangulate() tiles by itself above this many distinct points.
AUTO_TILE_POINTS = 50_000
#: Halo width in mean point spacings of the tile (in rank space).
HALO = 4.0
#: Candidate sources a tile can compute on its own points.
TILED_SOURCES = ("tetra", "pairing", "both")


@dataclass(frozen=True)
class Tile:
    """One tile: its own points, the points it sees, and its closed rank rectangle.

    Attributes
    ----------
    own, seen
        Sorted distinct-point rows: the tile's points and every point of S in
        ``rect`` (``own`` is a subset of ``seen``).
    rect
        ``(x0, x1, y0, y1)`` inclusive bounds on the dense ranks of x and y.
    """

    own: np.ndarray
    seen: np.ndarray
    rect: tuple[int, int, int, int]


def auto_tile_size(
    n: int,
    tile_size: int | None,
    *,
    mis: Any = "greedy",
    candidates: Any = "tetra",
    heights: Any = "uniform",
) -> int | None:
    """The tile size quadrangulate() uses for n points: None means untiled.

    ``tile_size=None`` tiles with :data:`DEFAULT_TILE_SIZE` above
    :data:`AUTO_TILE_POINTS` points, but only for what tiles run (greedy, a
    named source, the default height law); 0 never tiles; any other value tiles.
    """
    if tile_size is None:
        plain = mis == "greedy" and isinstance(candidates, str) and heights == "uniform"
        return DEFAULT_TILE_SIZE if plain and n > AUTO_TILE_POINTS else None
    if not isinstance(tile_size, (int, np.integer)) or tile_size < 0:
        raise InputError(f"tile_size must be a non-negative integer or None, got {tile_size!r}")
    return int(tile_size) or None


def _dense_ranks(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    distinct, rank = np.unique(values, return_inverse=True)
    return distinct, rank.ravel().astype(np.int64)


def _kd_leaves(rx: np.ndarray, ry: np.ndarray, tile_size: int) -> list[np.ndarray]:
    """Rows split into leaves of at most `tile_size`, halving by rank along the wider side."""
    leaves, stack = [], [np.arange(len(rx), dtype=np.int64)]
    while stack:
        rows = stack.pop()
        if len(rows) <= tile_size:
            leaves.append(np.sort(rows))
            continue
        x, y = rx[rows], ry[rows]
        wide = (x.max() - x.min()) >= (y.max() - y.min())
        primary, secondary = (x, y) if wide else (y, x)
        order = rows[np.lexsort((rows, secondary, primary))]
        parts = -(-len(rows) // tile_size)  # leaves needed; split them evenly
        cut = len(rows) * (parts // 2) // parts
        stack.extend([order[cut:], order[:cut]])  # the lower half is popped first
    return leaves


def make_tiles(points: Any, tile_size: int, *, halo: float = HALO) -> list[Tile]:
    """The tiles of a point set: k-d leaves of at most `tile_size` points, with halos.

    The halo widens each leaf's rank rectangle by `halo` mean spacings
    ``sqrt(width * height / points)`` of the leaf (at least one rank, and
    enough for thin leaves on a line).
    """
    ps = as_point_set(points)
    if tile_size < 4:
        raise InputError(f"tile_size must be at least 4, got {tile_size}")
    rx, ry = _dense_ranks(ps.ints[:, 0])[1], _dense_ranks(ps.ints[:, 1])[1]
    leaves = _kd_leaves(rx, ry, tile_size)
    by_x = np.argsort(rx, kind="stable")
    sorted_rx = rx[by_x]
    top_x, top_y = int(rx.max()), int(ry.max())
    tiles = []
    for own in leaves:
        x0, x1, y0, y1 = (
            int(v) for v in (rx[own].min(), rx[own].max(), ry[own].min(), ry[own].max())
        )
        width, height, count = x1 - x0 + 1, y1 - y0 + 1, len(own)
        spacing = max(np.sqrt(width * height / count), (width + height) / count, 1.0)
        grow = int(np.ceil(halo * spacing))
        rect = (max(x0 - grow, 0), min(x1 + grow, top_x), max(y0 - grow, 0), min(y1 + grow, top_y))
        begin, end = np.searchsorted(sorted_rx, [rect[0], rect[1] + 1])
        slab = by_x[begin:end]
        seen = np.sort(slab[(ry[slab] >= rect[2]) & (ry[slab] <= rect[3])])
        tiles.append(Tile(own=own, seen=seen, rect=rect))
    return tiles


def _meet(rects: np.ndarray, a: int | slice, b: np.ndarray | slice) -> np.ndarray:
    """Whether closed rectangles (rows x0, x1, y0, y1) of `a` and `b` intersect."""
    p, q = rects[a], rects[b]
    return (
        (p[..., 0] <= q[..., 1])
        & (q[..., 0] <= p[..., 1])
        & (p[..., 2] <= q[..., 3])
        & (q[..., 2] <= p[..., 3])
    )


def colour_classes(tiles: list[Tile]) -> list[list[int]]:
    """Tiles in classes, none holding two tiles whose rectangles meet (greedy colouring
    in tile order, so deterministic); classes run one after the other."""
    rects = np.array([t.rect for t in tiles], dtype=np.int64).reshape(-1, 4)
    colour = np.full(len(tiles), -1, dtype=np.int64)
    for i in range(len(tiles)):
        neighbours = np.flatnonzero(_meet(rects, i, slice(0, i)))
        taken = set(colour[neighbours].tolist())
        colour[i] = next(c for c in range(len(tiles)) if c not in taken)
    return [np.flatnonzero(colour == c).tolist() for c in range(int(colour.max()) + 1)]


@dataclass(frozen=True)
class TileTask:
    """What a worker gets: the seen points' integer coordinates and nothing global."""

    ints: np.ndarray  # (k, 2) coordinates of the points the tile sees
    owned: np.ndarray  # (k,) bool: the tile's own points
    box: tuple  # (x0, x1, y0, y1) exact coordinate bounds of the tile's rectangle
    fixed: np.ndarray  # (f, 4, 2) coordinates of neighbours' chosen quads meeting the box
    seed: np.random.SeedSequence
    iterations: int
    candidates: str
    height_scale: float


def solve_tile(task: TileTask) -> dict[str, Any]:
    """QUADs on one tile: chosen quads as (c, 4) rows of ``task.ints``, and stats."""
    clock = time.perf_counter()
    ints = task.ints
    stats = {"seen": len(ints), "own": int(task.owned.sum()), "fixed": len(task.fixed)}
    empty = np.zeros((0, 4), dtype=np.int64)
    if len(ints) < 4:
        return {"quads": empty, "stats": stats | {"valid": 0, "kept": 0, "chosen": 0}}
    local = as_point_set(ints)
    found = candidate_quads(
        local,
        candidates=task.candidates,
        iterations=task.iterations,
        seed=task.seed,
        height_scale=task.height_scale,
    )
    quads = found.quads  # rows of ints (the caller's rows of `local`), counter-clockwise
    x0, x1, y0, y1 = task.box
    xs, ys = ints[:, 0][quads], ints[:, 1][quads]
    inside = (xs.min(1) >= x0) & (xs.max(1) <= x1) & (ys.min(1) >= y0) & (ys.max(1) <= y1)
    quads = quads[inside]
    stats |= {"valid": len(found.quads), "kept": len(quads)}
    # The exact graph over the kept quads and the neighbours' quads, on one point set.
    combined = as_point_set(np.concatenate([ints, task.fixed.reshape(-1, 2)]).astype(ints.dtype))
    rows = combined.inverse
    ours = rows[quads]
    theirs = rows[len(ints) :].reshape(-1, 4)
    # a canonical mis.Graph, on the distinct rows of the combined points
    csr = intersection_graph(combined.distinct_view, np.concatenate([ours, theirs]))
    k = len(ours)
    # The neighbours' quads are the last rows: their neighbour lists are one slice.
    touched = csr.indices[csr.indptr[k] :]
    blocked = np.zeros(k, dtype=bool)
    blocked[touched[touched < k]] = True
    blocked |= _same_rows(ours, theirs)
    stats["edges"] = int(csr.indices.size // 2)
    # The greedy runs over every quad in the rectangle, so the degrees of quads
    # near the own points are those of the whole set; only quads with an own
    # vertex are handed back (rates: 95.3 % keeping only those before the
    # greedy, 96.4 % = untiled after it; 2e4 uniform points, 10 tiles).  The
    # neighbours' quads and the blocked ones are excluded in place: a subgraph
    # copy would double the tile's peak memory.
    excluded = np.concatenate([blocked, np.ones(len(theirs), dtype=bool)])
    chosen = quads[greedy_vertices(csr, excluded=excluded)]
    chosen = chosen[task.owned[chosen].any(1)]
    stats |= {"chosen": len(chosen), "seconds": time.perf_counter() - clock}
    return {"quads": chosen.astype(np.int64), "stats": stats}


def _same_rows(ours: np.ndarray, theirs: np.ndarray) -> np.ndarray:
    """Which rows of `ours` are, as vertex sets, rows of `theirs`."""
    if not len(ours) or not len(theirs):
        return np.zeros(len(ours), dtype=bool)
    a, b = np.sort(ours, axis=1), np.sort(theirs, axis=1)
    joined = np.concatenate([a, b])
    _, inverse = np.unique(joined, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    return np.isin(inverse[: len(a)], inverse[len(a) :])


def _as_executor(executor: Any) -> Executor | None:
    """A dask ``distributed.Client`` becomes its executor; Executors pass as they are."""
    if executor is None or isinstance(executor, Executor):
        return executor
    if hasattr(executor, "get_executor"):
        return executor.get_executor()
    raise InputError(
        f"executor must be a concurrent.futures.Executor or a dask Client, got {executor!r}"
    )


def tiled_quadrangulate(
    points: Any,
    *,
    tile_size: int = DEFAULT_TILE_SIZE,
    iterations: int = 100,
    seed: int | None = None,
    candidates: str = "tetra",
    mis: str = "greedy",
    executor: Any = None,
    height_scale: float = 1.0,
    duplicates: str = "merge",
    halo: float = HALO,
    progress: Callable[[int, int], None] | None = None,
) -> Quadrangulation:
    """QUADs with the greedy independent set, tile by tile (see the module notes).

    Parameters are those of :func:`exactquads.quadrangulate`, plus `tile_size`
    (own points per tile), `halo` (see :func:`make_tiles`) and `executor`: any
    :class:`concurrent.futures.Executor` or a dask ``distributed.Client``; each
    task ships one tile's points and returns its quads. `progress` is called as
    ``progress(tiles_done, tiles)``. Per-tile figures are in ``stats["per_tile"]``.
    Tiles use the greedy independent set; another `mis` is accepted only for
    points in convex position, whose optimum needs no solver (:mod:`exactquads.convex`).
    """
    seed = integer_seed(seed)
    pool = _as_executor(executor)
    timings: dict[str, float] = {}
    clock = time.perf_counter()
    ps = as_point_set(points, duplicates=duplicates).require(4)
    vertices, boundary = hull(ps)
    h, collinear = len(boundary), len(vertices) < 3
    timings["input"] = time.perf_counter() - clock
    stats: dict[str, Any] = {
        "mis": "greedy",
        "candidates": candidates,
        "iterations": iterations,
        "seed": seed,
        "tile_size": tile_size,
        "halo": halo,
        "timings": timings,
    }
    fan = convex_fan(ps, vertices)
    if fan is not None:
        stats |= {"mis": mis, "tiles": 0, "mis_status": "optimal", "shortcut": "convex position"}
        return _finish(ps, fan, h, collinear, stats)
    if mis != "greedy":
        raise InputError(f'tiled QUADs solve each tile with mis="greedy", not {mis!r}')
    if not isinstance(candidates, str) or not candidate_source(candidates).lifts:
        raise InputError(
            f"tiled QUADs need candidates from a named source that lifts, got {candidates!r}"
        )
    if candidates not in TILED_SOURCES:
        raise InputError(
            f"tiled candidates must be one of {', '.join(TILED_SOURCES)}; got {candidates!r}"
        )
    if iterations < 1 and candidates != "pairing":
        raise InputError(f"iterations must be at least 1, got {iterations}")

    clock = time.perf_counter()
    tiles = make_tiles(ps, tile_size, halo=halo)
    classes = colour_classes(tiles)
    seeds = np.random.SeedSequence(seed).spawn(len(tiles))
    timings["tiling"] = time.perf_counter() - clock

    clock = time.perf_counter()
    chosen: list[np.ndarray] = [np.zeros((0, 4), dtype=np.int64)] * len(tiles)
    boxes: list[np.ndarray] = [np.zeros((0, 4), dtype=np.int64)] * len(tiles)
    rx, ry = _dense_ranks(ps.ints[:, 0]), _dense_ranks(ps.ints[:, 1])
    rects = np.array([t.rect for t in tiles], dtype=np.int64)
    per_tile: list[dict[str, Any]] = [{}] * len(tiles)
    done = 0
    for number, members in enumerate(classes):
        tasks = [
            _task(
                ps,
                tiles,
                i,
                rects,
                chosen,
                boxes,
                rx,
                ry,
                seeds[i],
                iterations,
                candidates,
                height_scale,
            )
            for i in members
        ]
        mapper = map if pool is None else pool.map
        for i, answer in zip(members, mapper(solve_tile, tasks), strict=True):
            quads = tiles[i].seen[answer["quads"]]
            chosen[i] = quads
            boxes[i] = _rank_boxes(rx[1], ry[1], quads)
            per_tile[i] = answer["stats"] | {"tile": i, "class": number}
            done += 1
            if progress is not None:
                progress(done, len(tiles))
    timings["tiles"] = time.perf_counter() - clock
    stats |= {
        "tiles": len(tiles),
        "classes": len(classes),
        "mis_status": "feasible",
        "valid_quads": sum(t["valid"] for t in per_tile),
        "graph_edges": sum(t.get("edges", 0) for t in per_tile),
        "per_tile": per_tile,
    }
    return _finish(ps, np.concatenate(chosen), h, collinear, stats)


def _rank_boxes(rx: np.ndarray, ry: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """Rank bounding boxes (x0, x1, y0, y1) of quads given as distinct-point rows."""
    x, y = rx[quads], ry[quads]
    return np.stack([x.min(1), x.max(1), y.min(1), y.max(1)], axis=1)


def _task(ps, tiles, i, rects, chosen, boxes, rx, ry, seed, iterations, candidates, scale):
    """The TileTask of tile i: its seen points and the solved neighbours' quads meeting it."""
    tile = tiles[i]
    near = np.flatnonzero(_meet(rects, i, slice(None)))
    fixed = [
        chosen[j][_meet(np.concatenate([rects[i : i + 1], boxes[j]]), 0, slice(1, None))]
        for j in near
        if j != i and len(chosen[j])
    ]
    fixed_rows = np.concatenate(fixed) if fixed else np.zeros((0, 4), dtype=np.int64)
    x_values, y_values = rx[0], ry[0]
    x0, x1, y0, y1 = tile.rect
    box = (x_values[x0], x_values[x1], y_values[y0], y_values[y1])
    return TileTask(
        ints=ps.ints[tile.seen],
        owned=np.isin(tile.seen, tile.own, assume_unique=True),
        box=box,
        fixed=ps.ints[fixed_rows].reshape(-1, 4, 2),
        seed=seed,
        iterations=iterations,
        candidates=candidates,
        height_scale=scale,
    )


def _finish(
    ps: PointSet, rows: np.ndarray, h: int, collinear: bool, stats: dict
) -> Quadrangulation:
    """The certified Quadrangulation of distinct-point rows (sorted, caller's indices)."""
    quads = canonical_rotation(ps.original[rows.astype(np.int64)].reshape(-1, 4))
    quads = quads[np.lexsort(quads.T[::-1])] if len(quads) else quads
    bound = quad_count_bound(ps.n, h, collinear=collinear)
    stats["mis_bound"] = bound
    for key, value in (("valid_quads", 0), ("graph_edges", 0), ("per_iteration", [])):
        stats.setdefault(key, value)  # the untiled pipeline's keys
    status = "optimal" if len(quads) == bound else "feasible"
    stats["mis_status"] = status
    result = Quadrangulation(
        points=ps,
        quads=quads,
        method="quads",
        h=h,
        collinear=collinear,
        status=status,
        bound=bound,
        bound_scope="points",
        seed=stats["seed"],
        stats=stats,
    )
    return certified(result)
