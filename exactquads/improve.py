"""The improvement stage: windows over the plane re-solve the chosen quads, the others fixed.

Why: a whole-graph solver does not fit its budget beyond a few thousand points
(10^4 points give 3 * 10^5 candidate quads; local search spent its 10 s on
setup), and a tiled run solves each tile by the greedy. But an independent
set is improved where it is: a window (a closed rank rectangle ``W``)
*releases* the chosen quads lying in ``W``, keeps every chosen quad that only
meets ``W`` fixed, and re-solves the released ones among the candidates lying
in ``W`` (the kept candidates of the run, :class:`CandidateStore`). Every
quad outside ``W`` that could overlap a candidate meets ``W``, so the exact
intersection graph of the candidates and the fixed quads (built on their
vertices) decides every conflict for the whole set, and a candidate is valid
for the whole set because it was found exactly valid where it was made. A
window starts from the quads it released and returns at least as many:

- ``"local"``: iterated (1,2)-swap local search
  (:func:`~exactquads.mis.local.local_search`), :data:`LOCAL_ROUNDS`
  iterations per released quad;
- ``"exact"``: the same, then :func:`~exactquads.mis.lns.lns` on the window
  (its exact LP bound, then region MILPs) within :data:`WINDOW_SECONDS`
  (100 random points a window, 20 liftings: 753 released quads became 777).

The windows see the candidates of the first :data:`WINDOW_LIFTINGS` liftings
and the pairing's (the chosen quads always; tiles keep only those for them):
the later liftings add few quads worth choosing and make each window's
search slower.

Windows are the k-d leaves of :data:`WINDOW_SIZE` points, grown by
:data:`MARGIN` mean spacings; each pass cuts the plane at shifted split
positions (:func:`plane_windows`), so a quad cut by one pass lies inside a
window of the next. Windows run in colour classes (two windows whose
rectangles meet never in one class), each class on the executor, each seeing
what the earlier ones chose. Each window's seed is ``SeedSequence(seed,
spawn_key=(tag, pass, window))`` and answers are gathered in window order,
so serial runs, process pools and dask clusters give the same quads for a
seed and an iteration budget in the ``"local"`` mode (``time_limit=None``);
the ``"exact"`` mode's region search is bounded in seconds, so its quads may
differ between runs where a window's search is cut short or takes another
path. With a time limit no
class starts after the deadline, windows running then stop at it (keeping
what they have), and passes repeat (up to :data:`MAX_TIMED_PASSES`) while
time is left.

Examples
--------
>>> import numpy as np
>>> from exactquads import quadrangulate
>>> xy = np.random.default_rng(0).integers(0, 10**6, size=(400, 2))
>>> plain = quadrangulate(xy, iterations=10, seed=1)
>>> better = quadrangulate(xy, iterations=10, seed=1, mis="local", tile_size=100)
>>> better.stats.improve.mode, len(better.quads) >= len(plain.quads) - 5
('local', True)
"""

from __future__ import annotations

import inspect
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.points import PointSet, as_point_set
from exactquads.mis.graph import check_independent
from exactquads.mis.lns import lns
from exactquads.mis.local import local_search
from exactquads.quads.graph import diagonal_cliques, intersection_graph
from exactquads.records import ImproveStats, PassStats

__all__ = [
    "CERTIFY_SECONDS_PER_POINT",
    "LOCAL_ROUNDS",
    "MARGIN",
    "WINDOW_SECONDS",
    "PASSES",
    "WHOLE_GRAPH_MAX",
    "WINDOW_SIZE",
    "Budget",
    "CandidateStore",
    "improve",
    "report",
    "plane_windows",
    "same_rows",
]

#: Points per window (k-d leaf) and its growth, in mean spacings of the leaf.
WINDOW_SIZE = 100
MARGIN = 2.0
#: Passes with no time limit (an iteration budget), and at most with one.
PASSES = 2
MAX_TIMED_PASSES = 12
#: Local-search iterations per released quad; seconds of a window's region search
#: ("exact": 100-point windows end proven optimal in 1-9 s on one shared core, but
#: 2 s a window gained as much as 5 s per second spent: 99.27 % against 99.22 %).
LOCAL_ROUNDS = 2
WINDOW_SECONDS = 2.0
#: The windows choose among the candidates of the first this many
#: liftings and the pairing's (and the chosen quads; None: all). 2,000 random
#: points, 100 liftings, "exact", one shared core: all 60,559 candidates 98.77 %
#: after 293 s, the first 20 liftings' 28,469 99.27 % after 68 s
WINDOW_LIFTINGS: int | None = 20
#: An untiled run whose graph has more vertices than this improves by windows.
WHOLE_GRAPH_MAX = 60_000
#: Seconds per point kept back from a whole-call time limit, before the stage's
#: deadline, for the final certificate (10^4 points certify in 0.4 s on one shared core).
CERTIFY_SECONDS_PER_POINT = 5e-5
MODES = ("local", "exact")


@dataclass(frozen=True)
class Budget:
    """What a window may spend: the mode, local-search iterations per released
    quad, seconds of the exact mode's region search (None: :data:`WINDOW_SECONDS`),
    and a ``time.time()`` deadline for the stage (None: none)."""

    mode: str
    rounds: int = LOCAL_ROUNDS
    seconds: float | None = None
    deadline: float | None = None


class CandidateStore:
    """Kept candidate quads (distinct-point rows), found by their rank bounding boxes.

    Built from the candidates of the tiles (or of the whole run), deduplicated;
    :meth:`inside` returns those whose box lies in a rank rectangle.
    """

    def __init__(self, ps: PointSet, parts: list[np.ndarray]) -> None:
        (_, self.rx), (_, self.ry) = ps.dense_ranks
        rows = np.concatenate([np.asarray(p).reshape(-1, 4) for p in parts] or [_EMPTY])
        dtype = np.int32 if ps.n < 2**31 else np.int64
        rows = rows.astype(dtype, copy=False)
        if len(parts) > 1:  # the same quad from two tiles, as one canonical row
            key = np.sort(rows, axis=1)
            order = np.argsort(key.view([("", dtype)] * 4).ravel())
            rows, key = rows[order], key[order]
            keep = np.ones(len(rows), dtype=bool)
            keep[1:] = (key[1:] != key[:-1]).any(1)
            rows = rows[keep]
        x0 = self.rx[rows].min(1)
        order = np.argsort(x0, kind="stable")
        self.rows, self.x0 = rows[order], x0[order]

    def __len__(self) -> int:
        return len(self.rows)

    def inside(self, rect: np.ndarray) -> np.ndarray:
        """The stored quads (rows) whose rank bounding box lies in `rect`."""
        begin, end = np.searchsorted(self.x0, [rect[0], rect[1] + 1])
        rows = self.rows[begin:end].astype(np.int64)
        x, y = self.rx[rows], self.ry[rows]
        keep = (x.max(1) <= rect[1]) & (y.min(1) >= rect[2]) & (y.max(1) <= rect[3])
        return rows[keep]


_EMPTY = np.zeros((0, 4), dtype=np.int64)


class _Chosen:
    """The chosen quads of one colour class, indexed by the left side of their boxes."""

    def __init__(self, ps: PointSet, quads: np.ndarray) -> None:
        (_, rx), (_, ry) = ps.dense_ranks
        x, y = rx[quads], ry[quads]
        boxes = np.stack([x.min(1), x.max(1), y.min(1), y.max(1)], axis=1).reshape(-1, 4)
        order = np.argsort(boxes[:, 0], kind="stable")
        self.order, self.boxes = order, boxes[order]
        self.widest = int((boxes[:, 1] - boxes[:, 0]).max()) if len(boxes) else 0

    def split(self, rect: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions of the quads lying in `rect`, and of those meeting it otherwise."""
        begin, end = np.searchsorted(self.boxes[:, 0], [rect[0] - self.widest, rect[1] + 1])
        b = self.boxes[begin:end]
        meets = (b[:, 1] >= rect[0]) & (b[:, 2] <= rect[3]) & (b[:, 3] >= rect[2])
        inside = meets & (b[:, 0] >= rect[0]) & (b[:, 1] <= rect[1])
        inside &= (b[:, 2] >= rect[2]) & (b[:, 3] <= rect[3])
        found = self.order[begin:end]
        return found[inside], found[meets & ~inside]


def plane_windows(ps: PointSet, size: int = WINDOW_SIZE, *, phase: float = 0.5) -> np.ndarray:
    """Window rectangles ``(x0, x1, y0, y1)`` over the plane, in dense ranks.

    The k-d leaves of at most `size` points (halving along the wider side, the
    cut after ``(parts // 2 + phase - 0.5) / parts`` of the points, so another
    `phase` moves every cut), each leaf's bounds grown by :data:`MARGIN` mean
    spacings.
    """
    if size < 4:
        raise InputError(f"window size must be at least 4, got {size}")
    (_, rx), (_, ry) = ps.dense_ranks
    top = (int(rx.max()), int(ry.max()))
    rects, stack = [], [np.arange(ps.n, dtype=np.int64)]
    while stack:
        rows = stack.pop()
        x, y = rx[rows], ry[rows]
        x0, x1, y0, y1 = int(x.min()), int(x.max()), int(y.min()), int(y.max())
        if len(rows) <= size:
            width, height = x1 - x0 + 1, y1 - y0 + 1
            spacing = max(math.sqrt(width * height / len(rows)), 1.0)
            grow = int(math.ceil(MARGIN * spacing))
            rects.append(
                (
                    max(x0 - grow, 0),
                    min(x1 + grow, top[0]),
                    max(y0 - grow, 0),
                    min(y1 + grow, top[1]),
                )
            )
            continue
        primary, secondary = (x, y) if x1 - x0 >= y1 - y0 else (y, x)
        order = np.lexsort((rows, secondary, primary))
        parts = -(-len(rows) // size)
        cut = int(len(rows) * (parts // 2 + phase - 0.5) / parts)
        cut = min(max(cut, 1), len(rows) - 1)
        stack.extend([rows[order[cut:]], rows[order[:cut]]])
    return np.array(rects, dtype=np.int64).reshape(-1, 4)


def _classes(rects: np.ndarray) -> list[np.ndarray]:
    """Windows in colour classes, no two whose rectangles meet in one (greedy, in order)."""
    colour = np.full(len(rects), -1, dtype=np.int64)
    order = np.argsort(rects[:, 0], kind="stable")
    for i in order:  # only windows starting left of i's right side can meet it
        r = rects[i]
        near = order[: np.searchsorted(rects[order, 0], r[1], side="right")]
        near = near[colour[near] >= 0]
        b = rects[near]
        meet = (b[:, 1] >= r[0]) & (b[:, 2] <= r[3]) & (b[:, 3] >= r[2])
        taken = np.unique(colour[near[meet]])
        free = np.setdiff1d(np.arange(taken.size + 1), taken)
        colour[i] = free[0]
    return [np.flatnonzero(colour == c) for c in range(int(colour.max()) + 1)]


@dataclass(frozen=True)
class WindowTask:
    """What a worker gets: the coordinates of the quads' vertices and nothing global."""

    ints: np.ndarray  # (k, 2) coordinates of the vertices of the candidates and fixed quads
    quads: np.ndarray  # (c, 4) rows of ints: candidates, the released ones first
    released: int  # how many rows of `quads` were chosen before
    fixed: np.ndarray  # (f, 4) rows of ints: chosen quads meeting the window, not in it
    seed: np.random.SeedSequence
    budget: Budget


def improve_window(task: WindowTask) -> dict[str, Any]:
    """Re-solve one window: positions of `task.quads` chosen (never fewer than released)."""
    clock = time.perf_counter()
    k, s = len(task.quads), task.released
    start = np.arange(s, dtype=np.int64)
    stats = {"candidates": k, "released": s, "fixed": len(task.fixed), "milp": 0}
    if k == 0 or _past(task.budget.deadline):
        return {"chosen": start, "stats": stats | {"chosen": s, "seconds": 0.0}}
    points = as_point_set(task.ints)
    rows = points.inverse[np.concatenate([task.quads, task.fixed]).reshape(-1, 4)]
    graph = intersection_graph(points.distinct_view, rows)
    blocked = np.zeros(k, dtype=bool)
    touched = graph.indices[graph.indptr[k] :]
    blocked[touched[touched < k]] = True
    free = np.flatnonzero(~blocked)  # the released quads are its first rows
    sub = graph.subgraph(free)
    stats["edges"] = int(sub.m)
    remaining = _remaining(task.budget.deadline)
    found = local_search(
        sub,
        start=start,
        time_limit=remaining,
        max_iterations=task.budget.rounds * max(s, 1),
        seed=task.seed,
    ).vertices
    if task.budget.mode == "exact" and not _past(task.budget.deadline):
        seed = int(task.seed.generate_state(1)[0])
        found, stats["milp"] = _exact(points, rows[free], sub, found, task.budget, seed)
    check_independent(sub, found)
    chosen = free[found] if found.size >= s else start
    stats |= {"chosen": int(chosen.size), "seconds": time.perf_counter() - clock}
    return {"chosen": chosen, "stats": stats}


def _exact(points, quads, graph, current, budget: Budget, seed) -> tuple[np.ndarray, int]:
    """The window's set by :func:`~exactquads.mis.lns.lns` (LP bound, region MILPs)
    from `current`, within the window's seconds: (set, quads it gained)."""
    seconds = WINDOW_SECONDS if budget.seconds is None else budget.seconds
    remaining = _remaining(budget.deadline)
    if remaining is not None:
        seconds = min(seconds, remaining)
    cliques = diagonal_cliques(points.distinct_view, quads, graph)
    found = lns(graph, cliques=cliques, start=current, time_limit=seconds, seed=seed, workers=1)
    better = found.vertices if found.size > current.size else current
    return better, int(better.size - current.size)


def _past(deadline: float | None) -> bool:
    return deadline is not None and time.time() >= deadline


def _remaining(deadline: float | None) -> float | None:
    return None if deadline is None else max(deadline - time.time(), 0.0)


def _task(ps: PointSet, store: CandidateStore, chosen, held: _Chosen, rect, seed, budget):
    """The WindowTask of one window, and the positions of the chosen quads it releases."""
    released, fixed = held.split(rect)
    start = chosen[released]
    found = store.inside(rect)
    if len(start):  # the released quads first, once each (not only from the store)
        found = np.concatenate([start, found[~same_rows(found, start)]])
    fixed_rows = chosen[fixed]
    vertices, inverse = np.unique(np.concatenate([found, fixed_rows]), return_inverse=True)
    inverse = inverse.reshape(-1, 4)
    task = WindowTask(
        ints=ps.ints[vertices],
        quads=inverse[: len(found)],
        released=len(start),
        fixed=inverse[len(found) :],
        seed=seed,
        budget=budget,
    )
    return task, released, found


def same_rows(ours: np.ndarray, theirs: np.ndarray) -> np.ndarray:
    """Which rows of `ours` are, as vertex sets, rows of `theirs`."""
    if not len(ours) or not len(theirs):
        return np.zeros(len(ours), dtype=bool)
    a, b = np.sort(ours, axis=1), np.sort(theirs, axis=1)
    _, inverse = np.unique(np.concatenate([a, b]), axis=0, return_inverse=True)
    inverse = inverse.ravel()
    return np.isin(inverse[: len(a)], inverse[len(a) :])


def improve(
    ps: PointSet,
    quads: np.ndarray,
    store: CandidateStore,
    *,
    budget: Budget,
    seed: int,
    passes: list[np.ndarray] | None = None,
    mapper: Callable = map,
    progress: Callable[..., None] | None = None,
    tag: int = 0,
) -> tuple[np.ndarray, ImproveStats, list[dict[str, Any]]]:
    """The chosen quads (distinct-point rows) after the windows' passes, with stats.

    `passes` are the windows of each pass (rank rectangles); default
    :func:`plane_windows` at shifted phases, :data:`PASSES` of them without a
    deadline, else until the deadline. `progress(done, total, gained=g)` is
    called after each class of windows (a callback without a ``gained``
    keyword is called as ``progress(done, total)``). Also returns each window's
    figures (for the seams' records).
    """
    if budget.mode not in MODES:
        raise InputError(f"improvement mode must be one of {', '.join(MODES)}, got {budget.mode!r}")
    clock = time.perf_counter()
    timed = budget.deadline is not None
    count = len(passes) if passes is not None else (MAX_TIMED_PASSES if timed else PASSES)
    quads = np.asarray(quads, dtype=np.int64).reshape(-1, 4)
    begun = len(quads)
    records, per_window, stopped, trace = [], [], "passes", []
    done = total = 0
    for number in range(count):
        if _past(budget.deadline):
            stopped = "time_limit"
            break
        rects = passes[number] if passes is not None else _phase_windows(ps, WINDOW_SIZE, number)
        total += len(rects)
        reported = (progress, done, total, sum(r.gained for r in records), trace, clock)
        quads, record, windows = _one_pass(
            ps, quads, store, rects, budget, seed, (tag, number), mapper, reported
        )
        done += len(rects)
        records.append(record)
        per_window.extend(windows)
        if timed and passes is None and record.gained == 0 and number % 2 == 1:
            stopped = "converged"
            break
    stats = ImproveStats(
        mode=budget.mode,
        windows=sum(r.windows for r in records),
        solved=sum(r.solved for r in records),
        released=sum(r.released for r in records),
        gained=sum(r.gained for r in records),
        start=begun,
        candidates=len(store),
        passes=tuple(records),
        trace=tuple(trace),
        stopped=stopped,
        seconds=time.perf_counter() - clock,
    )
    return quads, stats, per_window


def _phase_windows(ps: PointSet, size: int, number: int) -> np.ndarray:
    """The windows of pass `number`: phases 0.5, 0.25, 0.75, 0.375, ... (cuts move)."""
    phases = (0.5, 0.25, 0.75, 0.375, 0.625, 0.125, 0.875)
    return plane_windows(ps, size, phase=phases[number % len(phases)])


def _one_pass(ps, quads, store, rects, budget, seed, key, mapper, reported):
    """One pass of windows in colour classes: (quads, PassStats, per-window figures);
    `reported` is (progress, windows done and total so far, quads gained before,
    the stage's trace to extend and its start on the perf_counter clock)."""
    progress, done, total, before, trace, begun = reported
    clock = time.perf_counter()
    solved = released_count = gained = milp = 0
    windows = []
    for members in _classes(rects) if len(rects) else []:
        if _past(budget.deadline):
            break
        held = _Chosen(ps, quads)
        tasks, freed, founds, owners = [], [], [], []
        for i in members:
            seed_i = np.random.SeedSequence(seed, spawn_key=(*key, int(i)))
            task, released, found = _task(ps, store, quads, held, rects[i], seed_i, budget)
            if not task.released and len(found) < 2:
                continue  # nothing to gain: no quad to move, too few to add
            tasks.append(task)
            freed.append(released)
            founds.append(found)
            owners.append(int(i))
        answers = list(mapper(improve_window, tasks))
        if answers:
            drop = np.zeros(len(quads), dtype=bool)
            drop[np.concatenate(freed)] = True
            better = [f[a["chosen"]] for f, a in zip(founds, answers, strict=True)]
            quads = np.concatenate([quads[~drop], *better])
        for i, answer in zip(owners, answers, strict=True):
            figures = answer["stats"]
            solved += 1
            released_count += figures["released"]
            gained += figures["chosen"] - figures["released"]
            milp += figures["milp"]
            windows.append(figures | {"window": i})
        done += len(members)
        trace.append((time.perf_counter() - begun, len(quads)))
        report(progress, done, total, before + gained)
    record = PassStats(
        windows=len(rects),
        solved=solved,
        released=released_count,
        gained=gained,
        milp=milp,
        quads=len(quads),
        seconds=time.perf_counter() - clock,
    )
    return quads, record, windows


def report(progress: Callable[..., None] | None, done: int, total: int, gained: int) -> None:
    """``progress(done, total, gained=gained)`` when it takes that keyword, else
    ``progress(done, total)`` (None: nothing)."""
    if progress is None:
        return
    try:
        takes = "gained" in inspect.signature(progress).parameters
    except (TypeError, ValueError):
        takes = False
    if takes:
        progress(done, total, gained=gained)
    else:
        progress(done, total)
