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
overlap; with the rule above no two chosen quads overlap at all.

A later tile fills around the quads its neighbours fixed, which costs a few
quads along the seams. So the seams are then re-solved (:func:`seam_windows`):
windows straddling each k-d split line release the chosen quads lying in them
and improve them by local search (:mod:`exactquads.improve`, the same exact
rules as a tile) over the candidates the tiles kept: each tile hands back
its kept candidates lying in a seam window meeting it (and, when the whole
plane is improved after, ``mis="local"`` or ``"exact"``, those of the first
:data:`exactquads.improve.WINDOW_LIFTINGS` liftings and the pairing's), so no window
lifts its points again; a candidate whose box lies in a tile's rectangle was
tested against every point that could lie in it. A window never returns
fewer quads than it released. The union is certified by tiles on the same
executor (:func:`exactquads.tiled_certificate.certify_tiled`, the report of
:func:`exactquads.certify`).

Each tile's seed is ``SeedSequence(seed).spawn(tiles)[tile]``, each window's
``SeedSequence(seed, spawn_key=(tag, pass, window))``, and results are
gathered in tile (window) order, so serial runs, process pools and dask
clusters give the same quads.

Examples
--------
>>> import numpy as np
>>> from exactquads.tiling import tiled_quadrangulate
>>> xy = np.random.default_rng(0).integers(0, 10**6, size=(600, 2))
>>> result = tiled_quadrangulate(xy, tile_size=150, iterations=5, seed=1)
>>> result.stats.tiles, result.certificate().valid
(4, True)
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np

from exactquads import _validate as check
from exactquads import improve as improvement
from exactquads.errors import InputError
from exactquads.geometry.points import PointSet, as_point_set
from exactquads.geometry.predicates import caller_rows
from exactquads.mis import solver_record
from exactquads.mis.greedy import greedy_vertices
from exactquads.plugins import as_executor
from exactquads.quads.budget import within_edge_budget
from exactquads.quads.candidates import SOURCES, candidate_quads, candidate_source
from exactquads.quads.graph import intersection_graph
from exactquads.quads.lifting import HeightLaw, height_law
from exactquads.quads.metrics import HullSummary, hull_summary
from exactquads.records import SeamStats, Stats, TileStats, WindowStats
from exactquads.result import Quadrangulation, certified
from exactquads.seeds import Seed, integer_seed

__all__ = [
    "AUTO_TILE_POINTS",
    "DEFAULT_TILE_SIZE",
    "HALO",
    "Tile",
    "auto_tile_size",
    "colour_classes",
    "make_tiles",
    "seam_windows",
    "tiled_quadrangulate",
]

#: Own points per tile by default (a tile of 10^4 points and its halo peak at
#: about 0.6 GiB with 100 liftings; see docs/scaling.md).
DEFAULT_TILE_SIZE = 10_000
#: quadrangulate() tiles by itself above this many distinct points.
AUTO_TILE_POINTS = 50_000
#: Halo width in mean point spacings of the tile (in rank space).
HALO = 4.0
#: Seam windows (:func:`seam_windows`): length along the seam and reach to each
#: side of it, in mean spacings; local-search iterations per released quad; passes.
SEAM_LENGTH = 20.0
SEAM_WIDTH = 6.0
SEAM_ITERATIONS = 5
SEAM_PASSES = 2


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
    named source, the default height law; a solver tiles when its record says
    so or names a window mode, :mod:`exactquads.improve`); 0 never tiles; any
    other value tiles.
    """
    if tile_size is None:
        record = solver_record(mis)
        plain = (
            (record.tiles or record.windows is not None)
            and isinstance(candidates, str)
            and candidates in SOURCES
            and SOURCES[candidates].tiled
            and heights == "uniform"
        )
        return DEFAULT_TILE_SIZE if plain and n > AUTO_TILE_POINTS else None
    if not isinstance(tile_size, (int, np.integer)) or tile_size < 0:
        raise InputError(f"tile_size must be a non-negative integer or None, got {tile_size!r}")
    return int(tile_size) or None


def _kd_split(
    rx: np.ndarray, ry: np.ndarray, tile_size: int
) -> tuple[list[np.ndarray], list[tuple[int, int, int, int, float]]]:
    """Rows split into leaves of at most `tile_size`, halving by rank along the wider side.

    Also returns the seams, one per split: ``(axis, position, low, high, spacing)``,
    the line ``rank[axis] = position`` from ``low`` to ``high`` along the other axis,
    and the mean spacing of the split node (in ranks).
    """
    leaves, seams, stack = [], [], [np.arange(len(rx), dtype=np.int64)]
    while stack:
        rows = stack.pop()
        if len(rows) <= tile_size:
            leaves.append(np.sort(rows))
            continue
        x, y = rx[rows], ry[rows]
        width, height = x.max() - x.min(), y.max() - y.min()
        wide = width >= height
        primary, secondary = (x, y) if wide else (y, x)
        order = np.lexsort((rows, secondary, primary))
        parts = -(-len(rows) // tile_size)  # leaves needed; split them evenly
        cut = len(rows) * (parts // 2) // parts
        spacing = max(np.sqrt((width + 1) * (height + 1) / len(rows)), 1.0)
        seam = (0 if wide else 1, int(primary[order[cut]]), int(secondary.min()))
        seams.append((*seam, int(secondary.max()), float(spacing)))
        stack.extend([rows[order[cut:]], rows[order[:cut]]])  # the lower half is popped first
    return leaves, seams


def make_tiles(points: Any, tile_size: int, *, halo: float = HALO) -> list[Tile]:
    """The tiles of a point set: k-d leaves of at most `tile_size` points, with halos.

    The halo widens each leaf's rank rectangle by `halo` mean spacings
    ``sqrt(width * height / points)`` of the leaf (at least one rank, and
    enough for thin leaves on a line).
    """
    ranks = _Ranks(as_point_set(points))
    return _tiles(ranks, ranks.split(tile_size)[0], halo)


def seam_windows(
    points: Any,
    tile_size: int,
    *,
    width: float = SEAM_WIDTH,
    length: float = SEAM_LENGTH,
    passes: int = SEAM_PASSES,
) -> list[Tile]:
    """Windows along the seams between the tiles of :func:`make_tiles`.

    Each seam (a k-d split line) is cut into windows of `length` mean spacings,
    reaching `width` spacings to each side of the line; a window owns every
    point it sees.  Each further pass cuts the seams again, shifted along them by
    a fraction of a window, so the cuts of one pass lie inside windows of the next.
    """
    ranks = _Ranks(as_point_set(points))
    return [
        w for one in _windows(ranks, ranks.split(tile_size)[1], width, length, passes) for w in one
    ]


def _tiles(ranks: _Ranks, leaves: list[np.ndarray], halo: float) -> list[Tile]:
    rx, ry = ranks.rx, ranks.ry
    tiles = []
    for own in leaves:
        x0, x1, y0, y1 = (
            int(v) for v in (rx[own].min(), rx[own].max(), ry[own].min(), ry[own].max())
        )
        width, height, count = x1 - x0 + 1, y1 - y0 + 1, len(own)
        spacing = max(np.sqrt(width * height / count), (width + height) / count, 1.0)
        grow = int(np.ceil(halo * spacing))
        rect = ranks.clip((x0 - grow, x1 + grow, y0 - grow, y1 + grow))
        tiles.append(Tile(own=own, seen=ranks.inside(rect), rect=rect))
    return tiles


def _windows(
    ranks: _Ranks, seams: list, width: float, length: float, passes: int
) -> list[list[Tile]]:
    """The seam windows of each pass."""
    windows = []
    for shift in range(passes):
        one = []
        for axis, position, low, high, spacing in seams:
            half, piece = int(np.ceil(width * spacing)), int(np.ceil(length * spacing))
            across = (position - half, position + half)
            for start in range(low + shift * piece // passes, high + 1, piece):
                along = (start, min(start + piece - 1, high))
                rect = ranks.clip((*across, *along) if axis == 0 else (*along, *across))
                seen = ranks.inside(rect)
                one.append(Tile(own=seen, seen=seen, rect=rect))
        windows.append(one)
    return windows


class _Ranks:
    """Dense ranks of a point set's coordinates (and the distinct values they rank),
    the points in a closed rank rectangle, and the k-d split on the ranks."""

    def __init__(self, ps: PointSet) -> None:
        (self.x_values, self.rx), (self.y_values, self.ry) = ps.dense_ranks
        self.by_x = np.argsort(self.rx, kind="stable")
        self.sorted_rx = self.rx[self.by_x]
        self.top = (int(self.rx.max()), int(self.ry.max()))

    def split(self, tile_size: int) -> tuple[list[np.ndarray], list]:
        """:func:`_kd_split` of the points: leaves and seams."""
        if tile_size < 4:
            raise InputError(f"tile_size must be at least 4, got {tile_size}")
        return _kd_split(self.rx, self.ry, tile_size)

    def clip(self, rect: tuple[int, int, int, int]) -> tuple[int, int, int, int]:
        x0, x1, y0, y1 = rect
        return (max(x0, 0), min(x1, self.top[0]), max(y0, 0), min(y1, self.top[1]))

    def inside(self, rect: tuple[int, int, int, int]) -> np.ndarray:
        """Sorted rows of the points whose ranks lie in `rect`."""
        begin, end = np.searchsorted(self.sorted_rx, [rect[0], rect[1] + 1])
        slab = self.by_x[begin:end]
        return np.sort(slab[(self.ry[slab] >= rect[2]) & (self.ry[slab] <= rect[3])])

    def box(self, rect) -> tuple:
        """Exact coordinate bounds (x0, x1, y0, y1) of a rank rectangle."""
        x0, x1, y0, y1 = rect
        return (self.x_values[x0], self.x_values[x1], self.y_values[y0], self.y_values[y1])

    def boxes(self, quads: np.ndarray) -> np.ndarray:
        """Rank bounding boxes (x0, x1, y0, y1) of quads given as distinct-point rows."""
        x, y = self.rx[quads], self.ry[quads]
        return np.stack([x.min(1), x.max(1), y.min(1), y.max(1)], axis=1)


def _meet(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Whether closed rectangles (rows x0, x1, y0, y1) `p` and `q` intersect
    (broadcast: one rectangle against many)."""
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
        neighbours = np.flatnonzero(_meet(rects[i], rects[:i]))
        taken = set(colour[neighbours].tolist())
        colour[i] = next(c for c in range(len(tiles)) if c not in taken)
    return [np.flatnonzero(colour == c).tolist() for c in range(int(colour.max()) + 1)]


@dataclass(frozen=True)
class _Lifts:
    """How every tile makes its candidates (liftings, source, height law) and which
    it keeps for the improvement stage: those of the first `stage` liftings and
    the pairing's (None: no stage, only those lying in seam windows)."""

    iterations: int
    candidates: str
    height_scale: float
    heights: str | HeightLaw
    stage: int | None = None


@dataclass(frozen=True)
class TileTask:
    """What a worker gets: the seen points' integer coordinates and nothing global."""

    ints: np.ndarray  # (k, 2) coordinates of the points the tile sees
    owned: np.ndarray  # (k,) bool: the tile's own points
    box: tuple  # (x0, x1, y0, y1) exact coordinate bounds of the tile's rectangle
    fixed: np.ndarray  # (f, 4, 2) coordinates of neighbours' chosen quads meeting the box
    seed: np.random.SeedSequence
    lifts: _Lifts
    keep: np.ndarray  # (b, 4) coordinate boxes: hand back the candidates lying in one


def solve_tile(task: TileTask) -> dict[str, Any]:
    """QUADs on one tile: chosen quads as (c, 4) rows of ``task.ints``, the kept
    candidates lying in a box of ``task.keep`` (for the windows that follow) and stats."""
    clock = time.perf_counter()
    ints = task.ints
    stats = {"seen": len(ints), "own": int(task.owned.sum()), "fixed": len(task.fixed)}
    empty = np.zeros((0, 4), dtype=np.int64)
    if len(ints) < 4:
        stats |= {"valid": 0, "kept": 0, "chosen": 0}
        return {"quads": empty, "candidates": empty, "stats": stats}
    local = as_point_set(ints)
    found = candidate_quads(
        local,
        candidates=task.lifts.candidates,
        iterations=task.lifts.iterations,
        seed=task.seed,
        height_scale=task.lifts.height_scale,
        heights=task.lifts.heights,
    )
    quads = found.quads  # rows of ints (the caller's rows of `local`), counter-clockwise
    inside = _in_box(ints, quads, task.box)
    quads, first = quads[inside], found.first_iteration[inside]
    rows, capped = within_edge_budget(local, quads, first, task.seed)
    if rows is not None:  # a dense tile keeps its first candidates
        quads, first = quads[rows], first[rows]
        stats["edge_budget"] = capped
    stats |= {"valid": len(found.quads), "kept": len(quads)}
    wanted = np.zeros(len(quads), dtype=bool)
    for box in task.keep:  # the seam windows see what they see in the default run
        wanted |= _in_box(ints, quads, box)
    if task.lifts.stage is not None:
        wanted |= first < task.lifts.stage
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
    blocked |= improvement.same_rows(ours, theirs)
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
    kept = quads[wanted].astype(np.int64)
    return {"quads": chosen.astype(np.int64), "candidates": kept, "stats": stats}


def _in_box(ints: np.ndarray, quads: np.ndarray, box) -> np.ndarray:
    """Which quads (rows of `ints`) have their bounding box in the closed `box`."""
    x0, x1, y0, y1 = box
    xs, ys = ints[:, 0][quads], ints[:, 1][quads]
    return (xs.min(1) >= x0) & (xs.max(1) <= x1) & (ys.min(1) >= y0) & (ys.max(1) <= y1)


def tiled_quadrangulate(
    points: Any,
    *,
    tile_size: int = DEFAULT_TILE_SIZE,
    iterations: int = 100,
    seed: Seed = None,
    candidates: str = "tetra",
    mis: str = "greedy",
    executor: Any = None,
    height_scale: float = 1.0,
    heights: str | HeightLaw = "uniform",
    time_limit: float | None = None,
    duplicates: str = "merge",
    halo: float = HALO,
    seams: bool = True,
    progress: Callable[..., None] | None = None,
) -> Quadrangulation:
    """QUADs with the greedy independent set, tile by tile (see the module notes).

    Parameters are those of :func:`exactquads.quadrangulate`, plus `tile_size`
    (own points per tile), `halo` (see :func:`make_tiles`), `seams` (re-solve
    the seam windows, :func:`seam_windows`; ``stats["seams"]`` counts what they
    released and gained) and `executor`: any
    :class:`concurrent.futures.Executor` or a dask ``distributed.Client``; each
    task ships one tile's points and returns its quads. `progress` is called as
    ``progress(done, tiles + windows)`` after each tile and each class of
    windows. Per-tile figures are in ``stats["per_tile"]``, per window in
    ``stats.per_window``. `heights` is a height law (a name or a function
    ``law(xy, c, rng)``, called on each tile's points; per-lifting height
    arrays do not tile). Tiles are solved by the greedy; a solver whose record
    names a window mode (``mis="local"`` or ``"exact"``) then improves the
    answer over the whole plane (:mod:`exactquads.improve`, ``stats.improve``)
    from the candidates the tiles kept
    (after the seam windows, so it never returns fewer than the default run).
    `time_limit` bounds the whole call: windows not started by then are
    skipped (the tiles always run: they are the answer).
    """
    clock = time.perf_counter()
    seed = integer_seed(seed)
    time_limit = check.seconds(time_limit)
    deadline = None if time_limit is None else time.time() + time_limit
    pool = as_executor(executor)
    timings: dict[str, float] = {}
    ps = as_point_set(points, duplicates=duplicates).require(4)
    summary = hull_summary(ps)
    timings["input"] = time.perf_counter() - clock
    solver = _check_tiled(mis, candidates, heights, iterations)
    stage = None
    if solver.windows is not None:
        layer = improvement.WINDOW_LIFTINGS
        stage = iterations if layer is None else layer
    lifts = _Lifts(iterations, candidates, height_scale, heights, stage)
    clock = time.perf_counter()
    ranks = _Ranks(ps)
    leaves, lines = ranks.split(tile_size)
    tiles = _tiles(ranks, leaves, halo)
    classes = colour_classes(tiles)
    windows = _windows(ranks, lines, SEAM_WIDTH, SEAM_LENGTH, SEAM_PASSES) if seams else []
    seeds = np.random.SeedSequence(seed).spawn(len(tiles))
    timings["tiling"] = time.perf_counter() - clock

    clock = time.perf_counter()
    mapper = map if pool is None else pool.map
    tasks_total = len(tiles) + sum(len(w) for w in windows)
    tick = None if progress is None else (lambda k: progress(k, tasks_total))
    keep = _keep_boxes(ranks, tiles, windows)
    chosen, per_tile, kept = _solve_tiles(
        ps, tiles, classes, ranks, seeds, mapper, lifts, keep, tick
    )
    timings["tiles"] = time.perf_counter() - clock
    quads = np.concatenate(chosen)
    clock = time.perf_counter()
    store = improvement.CandidateStore(ps, kept)
    del kept
    shifted = _shifted(progress, len(tiles), tasks_total)
    per_window = improved = None
    if windows:  # the seams first: the improvement then never returns fewer than the default
        quads, per_window = _seams(ps, quads, store, windows, deadline, seed, mapper, shifted)
        timings["seams"] = time.perf_counter() - clock
    if solver.windows is not None:
        clock = time.perf_counter()
        shifted = _shifted(progress, tasks_total, tasks_total)
        budget = improvement.Budget(solver.windows, deadline=_stage_deadline(deadline, ps.n))
        quads, improved, _ = improvement.improve(
            ps, quads, store, budget=budget, seed=seed, mapper=mapper, progress=shifted
        )
        timings["improve"] = time.perf_counter() - clock
    del store
    stats = Stats(
        mis=solver.name,
        candidates=candidates,
        iterations=iterations,
        seed=seed,
        valid_quads=sum(t.valid for t in per_tile),
        graph_edges=sum(t.edges or 0 for t in per_tile),
        tile_size=tile_size,
        halo=halo,
        tiles=len(tiles),
        classes=len(classes),
        per_tile=per_tile,
        seams=SeamStats(
            windows=sum(len(w) for w in windows),
            solved=len(per_window or ()),
            released=sum(w.released for w in per_window or ()),
            gained=sum(w.chosen - w.released for w in per_window or ()),
        ),
        per_window=per_window or (),
        improve=improved,
        per_iteration=(),
        timings=timings,
    )
    return _finish(ps, quads, summary, stats, pool)


def _stage_deadline(deadline: float | None, n: int) -> float | None:
    """The improvement stage's ``time.time()`` deadline: the call's, less the certificate's time."""
    return None if deadline is None else deadline - improvement.CERTIFY_SECONDS_PER_POINT * n


def _shifted(progress, offset: int, total: int):
    """The improvement stage's progress as the run's: after the tiles, ``done`` of ``total``."""
    if progress is None:
        return None

    def step(done: int, windows: int, gained: int = 0) -> None:
        improvement.report(progress, offset + done, max(total, offset + windows), gained)

    return step


def _seams(ps, quads, store, windows, deadline, seed, mapper, progress):
    """The chosen quads after the seam windows (local search, the tiles' candidates),
    and each window's :class:`WindowStats`."""
    budget = improvement.Budget("local", rounds=SEAM_ITERATIONS, deadline=deadline)
    passes = [np.array([w.rect for w in one], dtype=np.int64).reshape(-1, 4) for one in windows]
    quads, _, figures = improvement.improve(
        ps,
        quads,
        store,
        budget=budget,
        seed=seed,
        passes=passes,
        mapper=mapper,
        progress=progress,
        tag=1,
    )
    return quads, [_window_stats(f) for f in figures]


def _window_stats(figures: dict[str, Any]) -> WindowStats:
    """A seam window's record from the improvement stage's figures."""
    return WindowStats(
        window=figures["window"],
        fixed=figures["fixed"],
        kept=figures["candidates"],
        chosen=figures["chosen"],
        released=figures["released"],
        edges=figures.get("edges"),
        seconds=figures["seconds"],
    )


def _keep_boxes(ranks: _Ranks, tiles: list[Tile], windows: list[list[Tile]]):
    """Per tile, the coordinate boxes whose candidates it hands back: the seam
    windows meeting it."""
    rects = np.array([w.rect for one in windows for w in one], dtype=np.int64).reshape(-1, 4)
    boxes = []
    for tile in tiles:
        chosen = rects[_meet(np.array(tile.rect), rects)]
        boxes.append(np.array([ranks.box(r) for r in chosen]).reshape(-1, 4))
    return boxes


def _check_tiled(mis: Any, candidates: Any, heights: Any, iterations: int):
    """The solver's record, once the options are known to run in tiles (else InputError)."""
    solver = solver_record(mis)
    if not solver.tiles and solver.windows is None:
        raise InputError(
            f"mis={mis!r}: tiled QUADs solve each tile with the greedy, then improve it "
            "by windows for a solver that names a window mode (local, exact)"
        )
    if not (isinstance(heights, str) or callable(heights)):
        raise InputError("heights: tiles need a height law (a name or a function), not heights")
    height_law(heights)
    if not isinstance(candidates, str) or not candidate_source(candidates).lifts:
        raise InputError(
            f"tiled QUADs need candidates from a named source that lifts, got {candidates!r}"
        )
    if not candidate_source(candidates).tiled:
        tiled = ", ".join(name for name, source in SOURCES.items() if source.tiled)
        raise InputError(f"tiled candidates must be one of {tiled}; got {candidates!r}")
    if iterations < 1 and candidates != "pairing":
        raise InputError(f"iterations must be at least 1, got {iterations}")
    return solver


def _solve_tiles(ps, tiles, classes, ranks, seeds, mapper, lifts, keep, tick):
    """Each tile's chosen quads (distinct-point rows), TileStats and kept candidates,
    class by class: a tile sees the quads its solved neighbours chose (``tick(done)``
    after each)."""
    chosen: list[np.ndarray] = [np.zeros((0, 4), dtype=np.int64)] * len(tiles)
    kept: list[np.ndarray] = [np.zeros((0, 4), dtype=np.int64)] * len(tiles)
    boxes: list[np.ndarray] = [np.zeros((0, 4), dtype=np.int64)] * len(tiles)
    rects = np.array([t.rect for t in tiles], dtype=np.int64)
    per_tile: list[TileStats] = [TileStats()] * len(tiles)
    done = 0
    for number, members in enumerate(classes):
        tasks = [
            _task(ps, tiles, i, rects, chosen, boxes, ranks, seeds[i], lifts, keep[i])
            for i in members
        ]
        for i, answer in zip(members, mapper(solve_tile, tasks), strict=True):
            quads = tiles[i].seen[answer["quads"]]
            chosen[i] = quads
            kept[i] = (
                tiles[i].seen[answer["candidates"]].astype(np.int32 if ps.n < 2**31 else np.int64)
            )
            boxes[i] = ranks.boxes(quads)
            per_tile[i] = TileStats(**answer["stats"], tile=i, class_=number)
            done += 1
            if tick is not None:
                tick(done)
    return chosen, per_tile, kept


def _task(ps, tiles, i, rects, chosen, boxes, ranks, seed, lifts: _Lifts, keep):
    """The TileTask of tile i: its seen points and the solved neighbours' quads meeting it."""
    tile = tiles[i]
    near = np.flatnonzero(_meet(rects[i], rects))
    fixed = [chosen[j][_meet(rects[i], boxes[j])] for j in near if j != i and len(chosen[j])]
    fixed_rows = np.concatenate(fixed) if fixed else np.zeros((0, 4), dtype=np.int64)
    return TileTask(
        ints=ps.ints[tile.seen],
        owned=np.isin(tile.seen, tile.own, assume_unique=True),
        box=ranks.box(tile.rect),
        fixed=ps.ints[fixed_rows].reshape(-1, 4, 2),
        seed=seed,
        lifts=lifts,
        keep=keep,
    )


def _finish(
    ps: PointSet, rows: np.ndarray, summary: HullSummary, stats: Stats, pool: Executor | None
) -> Quadrangulation:
    """The certified Quadrangulation of distinct-point rows (sorted, caller's indices),
    certified by tiles on the tiles' executor."""
    quads = caller_rows(ps, rows.reshape(-1, 4))
    bound = summary.ceiling
    status = "optimal" if len(quads) == bound else "feasible"
    result = Quadrangulation(
        points=ps,
        quads=quads,
        method="quads",
        h=summary.h,
        collinear=summary.collinear,
        status=status,
        bound=bound,
        bound_scope="points",
        seed=stats.seed,
        stats=stats.replace(mis_status=status, mis_bound=bound),
    )
    return certified(result, tiled=True, executor=pool)
