"""The largest partial convex quadrangulation of a point set, with a proof.

:func:`maximum_quadrangulation` is optimal over *all* valid quads, not over a
candidate sample: its status "optimal" means no partial convex
quadrangulation of S has more quads, and ``stats["bound"]`` is an upper bound
proven over every valid quad.

Formulation (over faces, no pairwise conflicts)
-----------------------------------------------
A partial convex quadrangulation with m quads extends to a subdivision of
conv(S) into its quads plus t closed-empty triangles using every point of S
(triangulate around the quads; each empty quad takes exactly two triangles),
and every such subdivision has 2m + t = 2q triangles after splitting its
quads, q = n - h/2 - 1 (h points on the hull boundary).  So the largest m is
a subdivision of conv(S) into valid quads and empty triangles with the most
quads.  Variables: one binary x_F per closed-empty triangle and per valid
quad F.  Rows: one per segment e that is a side of some face (every side is
*empty*: no point of S in its relative interior),

- e a hull edge (consecutive hull-boundary points): the faces having e as a
  side sum to 1;
- otherwise: the faces having e as a side on its left sum to those on its right.

Why this proves (the degree argument): for a solution x let c(p) = sum of x_F
over the faces containing a generic point p.  Crossing a side e at a generic
point changes c by (left sum - right sum) of e, since only faces with e
itself as a side can have a boundary there (two distinct empty segments never
overlap collinearly: an endpoint of one would lie inside the other).  So c is
0 outside, jumps by 1 across the hull edges, and is constant inside: c = 1 on
all of conv(S).  For binary x the chosen faces therefore tile conv(S), with no
overlap constraints; conversely every tiling satisfies the rows.  The
argument is linear, so it holds for the LP relaxation too (the angles of the
faces at each point then sum to its angle, hence 2m + t = 2q also in the LP).

A further row, 2m + t = 2q (the count; redundant for the LP), lets a bound
trade quads against triangles: with dual 1/2 on it and 0 elsewhere the bound
below is exactly q.

How it is solved (HiGHS through ``highspy``): the faces are enumerated in
time proportional to their number (:mod:`exactquads.quads.allquads`); the LP
relaxation over every face is solved by interior point (up to 150,000
faces) or by PDLP, HiGHS's first-order method (above; see :func:`_lp_bound`
for why not column generation).  Its duals y give, for *any* y, the bound
B = y.b + sum_F max(0, c_F - y.A_F) (the count row's dual chosen best for
the others), evaluated exactly in integers (y rounded to multiples of
2**-k), so a time-limited LP still proves a bound, never worse than floor(q);
U = min(floor(B), floor(q)).  The search then tries the targets T = U, U - 1,
... down to the start + 1: a solution with T quads uses only faces whose
reduced cost loss fits in B - T (and keeps every face whose positive reduced
cost exceeds it), so a small restricted MILP either finds one (optimal: no
larger target was feasible) or proves none exists; when those faces are too
many, region searches (:func:`_regions`) look for better answers instead.  The
answer is never smaller than the start (the default pipeline's answer or a
better heuristic one, completed to a mesh whose leftover triangles are
paired), and every answer is certified with :func:`exactquads.certify` and,
as a whole subdivision, in mesh mode.  Sets in convex position (every point a
strict hull vertex) have the closed form floor((n - 2) / 2): a fan of quads
reaches floor(q).  Time: the start's richer runs get 20 % of the limit (in a
child process stopped then), the LP 60 % of what is left, the search the
rest; :mod:`exactquads.bound_certificate` writes the duals as a certificate
anyone can check without a solver.

What is exact and what rests on HiGHS
-------------------------------------
``stats["proven_by"]`` (and ``stats["proof"]["bound_by"]`` for the bound of
a "feasible" answer) names what the claim rests on:

- ``"counting-bound"``: the answer has floor(q) quads (Euler's count, exact);
- ``"exact-dual-bound"``: the answer has floor(B) quads, B the weak-duality
  bound above, evaluated in integers from rounded duals: any duals give a
  valid B, so HiGHS's floating point cannot make it wrong;
- ``"milp"``: a larger target was declared infeasible, or the bound is the
  dual bound of a branch and bound, by HiGHS in floating point (with its
  tolerances), so the claim is only as good as that solver's verdict.

The answer itself never rests on floats: every tiling HiGHS returns is
checked in integers (rows met exactly) and the quads are certified.

Measured (benchmarks/bench_proofs.py, one core of its own): on every set of
up to 40 points tried the optimum equals the floor of the LP bound, so the
first restricted MILP (one node) closes the proof.  40 uniform points (4
seeds; 2,300 triangles, 3,000 quads, 780 rows): 33, 34, 35, 33 quads proven
in 0.3-0.6 s (the default pipeline: 32, 33, 35, 31); extreme(40) 29 in 0.4 s
(default 27); the 40-point double circle (78,220 quads) 18 in 47.5 s
(default 15); 40 points with duplicates (32 distinct) 25 in 0.4 s; the 6 x 6
grid, a 30-gon plus centre and 40 cocircular points reach floor(q) at once
(start or closed form).  At 100 points: extreme 77 in 2.0 s (default 72);
cross 97 in 5.8 s, the exact start reaching floor(q); uniform 90 in 9.1 s,
closed by the LP bound 90.5 (323 s before the exact start was added).  At
the paper's sizes (``bench_proofs.py --table1``, 600 s a set, 2 cores shared
with other jobs): Blocks 255 (500,000 faces) 246 proven, PDLP's bound
246.0000015 after 195 s, 268 s in all; BlocksFilled 280 271 proven (bound
271.5003, 388 s); Graph 380 365 of at most 367 (bound 367.7; region searches
357 -> 365); Random 700 seed 0 681 of at most 687 (PDLP not converged on
2.6 million faces in 294 s; region searches 674 -> 681).

Examples
--------
>>> grid = [(x, y) for x in range(3) for y in range(3)]
>>> result = maximum_quadrangulation(grid, start=[], time_limit=30)  # no head start
>>> len(result.quads), result.stats["status"], result.stats["bound"]
(4, 'optimal', 4)
>>> result.stats["proof"]["formulation"]
{'triangles': 32, 'quads': 12, 'rows': 29}
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from concurrent.futures import Executor
from typing import Any

import numpy as np
from scipy import sparse

from exactquads.certificate import certify
from exactquads.convex import convex_fan
from exactquads.errors import CertificationError, InputError
from exactquads.geometry.points import PointSet, as_point_set
from exactquads.geometry.predicates import caller_rows
from exactquads.highs import Model
from exactquads.mis.bound import DualBound, weak_duality_bound
from exactquads.pipeline import untiled_quadrangulate
from exactquads.plugins import as_executor
from exactquads.quads.allquads import MAX_POINTS, empty_faces
from exactquads.quads.metrics import hull_summary
from exactquads.records import Proof, Stats
from exactquads.result import Quadrangulation
from exactquads.seeds import Seed, integer_seed

__all__ = ["full_quadrangulation", "maximum_quadrangulation"]

#: Liftings of the default heuristic start (the default pipeline's count).
START_ITERATIONS = 100
#: Seconds of the whole call when no time limit is given.
TIME_LIMIT = 60.0
#: Share of the time limit kept back for extracting and certifying the answer.
_RESERVE = 0.03
#: Share of the time limit the heuristic start's richer runs get (child process).
_START_SHARE = 0.2
#: Share of the time left that listing the faces may take (else: the counting bound).
_ENUMERATE_SHARE = 0.5
#: Share of the time left that the bound's LP gets.
_LP_SHARE = 0.6
#: Faces up to which the LP is solved by interior point, beyond by PDLP.
_IPM_FACES = 150_000
#: Seconds per nonzero of PDLP's set-up and the bound's evaluation, which
#: its time limit does not stop: a 10 s limit took 19 s and the bound 2.3 s
#: more on 700 uniform points (12 million nonzeros); the LP is not started
#: when its share is below three times this.
_PDLP_SETUP = 1.5e-6
#: Seconds of one region search's MILP.
_REGION_SECONDS = 1.0
#: Kept faces beyond which the targets are not searched but regions (their MILP is
#: hopeless: 0 nodes in 48 s with 268,000 faces on Blocks 255).
_SEARCH_COLUMNS = 100_000
#: Share of the remaining time a target stage gets before maximising instead.
_TARGET_SHARE = 0.4


def maximum_quadrangulation(
    points: Any,
    *,
    time_limit: float | None = None,
    start: Any = None,
    seed: Seed = None,
    max_points: int = MAX_POINTS,
    certificate: bool = False,
    iterations: int = START_ITERATIONS,
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
    height_scale: float = 1.0,
    heights: Any = "uniform",
) -> Quadrangulation:
    """The largest partial convex quadrangulation of `points`, proven when time allows.

    Parameters
    ----------
    points
        Anything :func:`exactquads.geometry.points.as_point_set` accepts.
    time_limit
        Wall-clock seconds for the whole call (start, enumeration, solve,
        certification): a finite number at least 0 (0: the start and its
        bound, no search); None: :data:`TIME_LIMIT`.
    start
        (m, 4) caller point indices of a partial convex quadrangulation to
        start from (never returns fewer quads); by default the best of
        :func:`exactquads.quadrangulate` (the default pipeline, so never
        fewer than it with the same seed) and, within 20 % of the time limit
        (a child process, stopped there), with tetra + pairing candidates,
        greedy, local search and exact.
    seed
        Seed of the default start's liftings (:mod:`exactquads.seeds`; the int
        it stands for is ``stats.seed``).
    max_points
        Limit on the distinct points (every face is enumerated).
    certificate
        Also return the bound's certificate, ``stats["certificate"]`` (a
        JSON-able dict, :mod:`exactquads.bound_certificate`: the duals per
        segment; checked without a solver by
        :func:`~exactquads.bound_certificate.check_bound_certificate`).
    iterations, executor, progress, height_scale, heights
        The default start's liftings, as in :func:`exactquads.quadrangulate`
        (the richer runs in the child process get the liftings, seed and heights).

    Returns
    -------
    Quadrangulation
        ``method="optimum"``; ``stats`` holds ``status`` ("optimal" over all
        valid quads, or "feasible"), ``bound`` (proven over all valid quads,
        at most floor(q)), ``gap`` (bound - quads), ``full`` ("exists",
        "impossible" or "unknown": whether S has a full convex
        quadrangulation), ``start`` (quads of the start) and ``proof``
        (formulation size, LP solver and bound, stages, nodes, seconds).

    Raises
    ------
    InputError
        Bad points (fewer than 4 distinct, as :func:`exactquads.quadrangulate`)
        or start, a time limit that is not finite and at least 0, or more than
        `max_points` distinct points.
    """
    limit, deadline = _deadline(TIME_LIMIT if time_limit is None else time_limit)
    clock = time.perf_counter()
    seed = integer_seed(seed)
    ps = as_point_set(points).require(4)  # quadrangulate's rule
    summary = hull_summary(ps)
    vertices, boundary, collinear = summary.vertices, summary.boundary, summary.collinear
    ceiling = summary.ceiling
    proof: dict[str, Any] = {"ceiling": ceiling, "method": None, "seconds": {}}
    seconds = proof["seconds"]

    convex = summary.convex
    extras = clock + _START_SHARE * limit
    lifting = {"iterations": iterations, "seed": seed, "height_scale": height_scale}
    lifting["heights"] = heights
    run = {"executor": as_executor(executor), "progress": progress}  # the default pipeline's
    best = _start(
        ps, start, collinear, ceiling, heuristic=not convex, lifting=lifting, run=run, until=extras
    )
    start_count = len(best)
    seconds["start"] = time.perf_counter() - clock
    bound, tiling, basis, dual = ceiling, None, "counting-bound", None
    if convex:  # no heuristic needed: the fan reaches floor(q)
        best, proof["method"] = convex_fan(ps, vertices), "convex position: fan of floor(q) quads"
    elif len(best) >= ceiling:
        proof["method"] = "start reaches floor(q)"
    else:
        if ps.n > max_points:
            raise InputError(
                f"the exact optimum enumerates every face, limited to {max_points} points; "
                f"got {ps.n} distinct points"
            )
        best, bound, tiling, basis, dual = _prove(ps, boundary, best, ceiling, deadline, proof)
    status = "optimal" if len(best) >= bound else "feasible"
    proof["bound_by"] = basis
    seconds["total"] = time.perf_counter() - clock
    result = _result(ps, best, tiling, summary, status, bound, start_count, seed, proof)
    if certificate:
        from exactquads.bound_certificate import bound_certificate

        result = result.with_stats(certificate=bound_certificate(result, dual))
    return result


def _deadline(time_limit: Any) -> tuple[float, float]:
    """The time limit in seconds and the deadline of the work before the answer's certification."""
    try:
        limit = float(time_limit)
    except (TypeError, ValueError):
        raise InputError(f"time_limit must be a number of seconds, got {time_limit!r}") from None
    if not math.isfinite(limit) or limit < 0:
        raise InputError(f"time_limit must be finite and at least 0, got {time_limit!r}")
    return limit, time.perf_counter() + limit * (1 - _RESERVE)


def _start(
    ps: PointSet,
    start: Any,
    collinear: bool,
    ceiling: int,
    *,
    heuristic: bool,
    lifting: dict[str, Any],
    run: dict[str, Any],
    until: float,
) -> np.ndarray:
    """The start as (m, 4) distinct-point quads, certified (without `start`, the
    heuristics' best answer if `heuristic`, else none; the heuristics beyond
    the default pipeline run `until` then; `lifting` are their liftings' options,
    `run` the default pipeline's executor and progress)."""
    if collinear or ps.n < 4:
        if start is not None and len(np.asarray(start).reshape(-1)):
            raise InputError("start has quads, but the points have none (collinear or n < 4)")
        return np.zeros((0, 4), dtype=np.int64)
    if start is None and not heuristic:
        return np.zeros((0, 4), dtype=np.int64)
    if start is None:
        quads = _heuristic_start(ps, lifting, run, until)
    else:
        quads = np.asarray(start)
        if quads.size == 0:
            return np.zeros((0, 4), dtype=np.int64)
        report = certify(ps, quads)
        if not report.valid:
            raise InputError(f"start is not a partial convex quadrangulation: {report.summary()}")
    quads = ps.inverse[np.asarray(quads, dtype=np.int64).reshape(-1, 4)]
    if heuristic and 0 < len(quads) < ceiling:  # leftover triangles paired: often a few quads more
        from exactquads.mesh import complete_mesh

        quads = ps.inverse[complete_mesh(ps, ps.original[quads]).quads]
    return quads


#: The richer starts, each with its share of the time left when it begins
#: (None: it has no time limit): greedy, local search a third, exact the rest.
_RICHER_STARTS = (
    ({"candidates": "both", "mis": "greedy"}, None),
    ({"candidates": "both", "mis": "local"}, 1 / 3),
    ({"candidates": "both", "mis": "exact"}, 1.0),
)


def _heuristic_start(ps: PointSet, lifting: dict, run: dict, until: float) -> np.ndarray:
    """The default pipeline's quads (caller rows), or a better answer of the
    richer runs -- tetra + pairing candidates, greedy, local search, then exact over their
    graph (which often reaches the optimum: 90 and 97 quads, the bounds, on
    100 uniform and cross points) -- that a child process finds by `until`."""
    best = untiled_quadrangulate(ps, **lifting, **run).quads
    for quads in _forked(ps, lifting, _RICHER_STARTS, until):
        if len(quads) > len(best):
            best = quads
    return best


def _forked(ps: PointSet, lifting: dict, runs: tuple, until: float) -> list[np.ndarray]:
    """The quads of the `runs` of quadrangulate that a forked child finishes by
    `until` (the child is stopped then: a run that ignores its time limit
    cannot eat the proof's time).  Without fork (not POSIX): none."""
    import multiprocessing

    if "fork" not in multiprocessing.get_all_start_methods() or until <= time.perf_counter():
        return []
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)
    child = context.Process(target=_run_starts, args=(ps, lifting, runs, until, send), daemon=True)
    child.start()
    send.close()
    found = []
    try:
        while len(found) < len(runs) and receive.poll(max(until - time.perf_counter(), 0)):
            found.append(receive.recv())
    except EOFError:  # the child ended early (out of memory, say): what it sent stands
        pass
    finally:
        child.terminate()
        child.join()
        receive.close()
    return found


def _run_starts(ps: PointSet, lifting: dict, runs: tuple, until: float, send) -> None:
    """The child of :func:`_forked`: sends each run's quads (a run is its options
    and its share of the time left); a stop ends it quietly."""
    import signal

    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler (the CLI's)
    for run, share in runs:
        left = until - time.perf_counter()
        if left <= 0:
            break
        if share is not None:
            run = {**run, "time_limit": left * share}
        send.send(untiled_quadrangulate(ps, **lifting, **run).quads)


class _Faces:
    """Every closed-empty triangle and valid quad, and the side rows over them."""

    def __init__(self, ps: PointSet, boundary: np.ndarray, deadline: float) -> None:
        view = ps.distinct_view  # distinct-point indices
        self.n = ps.n
        self.floats = np.asarray(view.floats, dtype=np.float64)  # to choose regions only
        self.triangles, self.quads = empty_faces(view, max_points=ps.n, deadline=deadline)
        if time.perf_counter() > deadline:
            raise TimeoutError("out of time listing the empty faces")
        n, t = ps.n, len(self.triangles)
        self.count = t + len(self.quads)
        self.gain = np.concatenate([np.zeros(t, np.int64), np.ones(len(self.quads), np.int64)])
        keys, signs = [], []
        for faces in (self.triangles, self.quads):
            ahead = np.roll(faces, -1, axis=1)
            keys.append(np.minimum(faces, ahead) * n + np.maximum(faces, ahead))
            signs.append(np.where(faces < ahead, 1, -1))  # face left of low -> high
        present = np.zeros(n * n, dtype=bool)  # keys below n^2: a dense map, no sort
        for key in keys:
            present[key.ravel()] = True
        self.sides = np.flatnonzero(present)
        index = np.cumsum(present) - 1
        # column by column (each face's sides, then the count row last: 2 m + t
        # = 2q, redundant for the LP; it lets a bound trade quads against
        # triangles: y = 0 with 1/2 on it gives q), built straight as CSC
        count_row = len(self.sides)
        rows = [np.column_stack([index[k], np.full(len(k), count_row)]) for k in keys]
        values = [
            np.column_stack([v, np.full(len(v), w)]) for v, w in zip(signs, (1, 2), strict=True)
        ]
        sizes = np.repeat([4, 5], [t, len(self.quads)])
        self.A = sparse.csc_matrix(
            (np.concatenate([v.ravel() for v in values]), np.concatenate([r.ravel() for r in rows]),
             np.concatenate([[0], np.cumsum(sizes)])),
            shape=(count_row + 1, self.count),
        )  # fmt: skip
        # hull edges, counter-clockwise: the inside is left of a -> b
        a, b = boundary, np.roll(boundary, -1)
        where = np.searchsorted(self.sides, np.minimum(a, b) * n + np.maximum(a, b))
        self.b = np.zeros(count_row + 1, dtype=np.int64)
        self.b[where] = np.where(a < b, 1, -1)
        self.b[-1] = 2 * n - len(boundary) - 2

    def size(self) -> dict[str, int]:
        return {"triangles": len(self.triangles), "quads": len(self.quads), "rows": len(self.b)}

    def columns_of(self, quads: np.ndarray, triangles: np.ndarray) -> np.ndarray:
        """The face columns of (distinct-point) quads and triangles, any vertex order."""
        found = []
        for offset, faces, rows in (
            (0, self.triangles, triangles),
            (len(self.triangles), self.quads, quads),
        ):
            keys, wanted = _sorted_keys(faces, self.n), _sorted_keys(rows, self.n)
            order = np.argsort(keys)
            where = order[np.searchsorted(keys, wanted, sorter=order).clip(0, len(keys) - 1)]
            if len(wanted) and not np.array_equal(keys[where], wanted):
                raise CertificationError("internal error: a tiling face is not an enumerated face")
            found.append(offset + where)
        return np.concatenate(found)


def _model(
    faces: _Faces,
    deadline: float,
    columns: np.ndarray,
    *,
    lower: np.ndarray | None = None,
    integer: bool = False,
    **options: Any,
) -> Model:
    """The tiling rows ``A x = b`` over the faces `columns` (their lower bounds
    `lower`, else 0), maximising quads, until `deadline`; `options` go to HiGHS.

    An `integer` model runs without HiGHS's feasibility jump heuristic: on the
    40-point double circle (87,000 faces) it took 10 s of a 2 s limit before
    the root LP, and with it off the whole proof (18 quads) takes 13 s of 20.
    """
    if integer:
        options = {"mip_heuristic_run_feasibility_jump": False, **options}
    model = Model(maximize=True, time_limit=deadline - time.perf_counter(), **options)
    rhs = faces.b.astype(np.float64)
    model.add_rows(rhs, rhs)
    count = len(columns)
    low = np.zeros(count) if lower is None else lower.astype(np.float64)
    model.add_columns(
        faces.gain[columns], low, np.ones(count), faces.A[:, columns], integer=integer
    )
    return model


def _lp_bound(faces: _Faces, deadline: float, proof: dict) -> DualBound:
    """The exact bound of the tiling LP's duals over every face, until `deadline`.

    Up to :data:`_IPM_FACES` faces, interior point without crossover
    (near-optimal, well-centred duals are enough); above, PDLP (HiGHS's
    first-order primal-dual method, its presolve off: with it on, a
    time-limited run's duals were far off).  Column generation from the
    start's tiling did not get below the counting bound there: its
    restricted masters are degenerate (their duals are unbounded, the priced
    bound was 10^3 to 10^6 on a Blocks 255 set), and with the duals boxed
    each interior-point or simplex master took 40 s to minutes, where PDLP's
    iterates on all 500,000 faces give a bound within 0.3 of the LP optimum in
    60 s.  The duals, whatever their accuracy, give the bound with the count
    row's dual chosen best for them (weak duality holds for any duals),
    never worse than the counting bound.
    """
    large = faces.count > _IPM_FACES
    options = {"solver": "pdlp", "presolve": "off"} if large else {"solver": "ipm"}
    best = _counting(faces)
    overhead = _PDLP_SETUP * faces.A.nnz if large else 0.0
    if deadline - time.perf_counter() < 3 * overhead:  # too short to help: not started
        proof["lp"] = {"solver": options["solver"], "status": "skipped", "value": None}
        proof["lp"]["bound"] = best.total / best.scale
        return best
    columns = np.arange(faces.count)
    model = _model(faces, deadline - overhead, columns, run_crossover="off", **options)
    solution = model.solve()
    if solution.duals is not None:
        dual = _bound(faces, solution.duals)
        if dual.total * best.scale < best.total * dual.scale:
            best = dual
    proof["lp"] = {
        "solver": options["solver"], "status": solution.status,
        "value": solution.objective if math.isfinite(solution.objective) else None,
        "bound": best.total / best.scale,
    }  # fmt: skip
    return best


def _counting(faces: _Faces) -> DualBound:
    """The counting bound q as a dual bound: y = 0 and 1/2 on the count row
    (scale 2), so every reduced cost is gain - w / 2: 0 for quads, -1/2 for triangles."""
    duals = np.zeros(len(faces.b), dtype=np.int64)
    duals[-1] = 1
    return DualBound(2, duals, faces.gain - 1, int(faces.b[-1]))


def _bound(faces: _Faces, duals: np.ndarray):
    """:func:`~exactquads.mis.bound.weak_duality_bound` of `duals` on the side
    rows with the count row's dual replaced by the best one for them: the
    weighted median mu of the ratios s_F / w_F (s = gain - side duals' sum,
    w = 1 or 2) minimises 2q mu + sum max(0, s_F - mu w_F)."""
    y = np.nan_to_num(np.asarray(duals, dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0)
    y[-1] = 0.0
    weight = 1 + faces.gain
    ratio = (faces.gain - faces.A.T @ y) / weight
    order = np.argsort(-ratio)
    reach = np.searchsorted(np.cumsum(weight[order]), faces.b[-1])
    y[-1] = ratio[order[min(reach, len(order) - 1)]] if len(order) else 0.0
    return weak_duality_bound(faces.A, faces.b, faces.gain, y, equalities=True)


def _prove(ps, boundary, best, ceiling, deadline, proof):
    """Search over every face: the best quads found, the proven bound, the
    answer's tiling triangles, what the bound rests on and its duals."""
    seconds = proof["seconds"]
    clock = time.perf_counter()
    try:
        faces = _Faces(ps, boundary, clock + _ENUMERATE_SHARE * (deadline - clock))
    except TimeoutError:
        proof["method"] = "out of time listing the faces"
        seconds["enumerate"] = time.perf_counter() - clock
        return best, ceiling, None, "counting-bound", None
    proof["formulation"] = faces.size()
    seconds["enumerate"] = time.perf_counter() - clock
    clock = time.perf_counter()
    lp_deadline = clock + _LP_SHARE * (deadline - clock)
    start = _tiling(ps, faces, best)
    dual = _lp_bound(faces, lp_deadline, proof)
    seconds["lp"] = time.perf_counter() - clock
    bound = min(ceiling, dual.value)
    basis = "counting-bound" if bound == ceiling else "exact-dual-bound"
    proof["method"] = "LP bound over every face, then restricted MILPs by reduced cost"
    clock = time.perf_counter()
    answer = (best, start)
    best, bound, tiling, basis = _search(faces, dual, answer, bound, basis, deadline, proof)
    seconds["search"] = time.perf_counter() - clock
    return best, bound, tiling, basis, (faces, dual)


def _tiling(ps: PointSet, faces: _Faces, quads: np.ndarray) -> np.ndarray:
    """Face columns of a tiling with the (distinct-point) `quads`: they and
    the triangles of a constrained triangulation of the rest."""
    from exactquads.mesh import complete_mesh

    mesh = complete_mesh(ps, ps.original[quads], pair=False)
    return faces.columns_of(ps.inverse[mesh.quads], ps.inverse[mesh.triangles])


def _search(faces, dual, answer, bound, basis, deadline, proof):
    """Targets T = bound, bound - 1, ... over the faces whose reduced-cost loss
    fits in B - T (a larger target infeasible: the bound drops, by HiGHS's
    verdict); when those are too many, region searches from the `answer`
    (its quads and tiling columns) instead (a better answer, no bound)."""
    best, start = answer
    total, scale, reduced = dual.total, dual.scale, dual.reduced
    stages = proof["stages"] = []
    target, tiling = bound, None
    while target > len(best):
        slack = total - target * scale  # loss in objective * scale a solution may afford
        keep = np.flatnonzero(reduced >= -slack)
        forced = reduced[keep] > slack
        if len(keep) > _SEARCH_COLUMNS:
            stage = {"target": f">={len(best) + 1}", "over": "regions"}
            stages.append(stage)
            found = _regions(faces, start, bound, deadline, stage)
            if faces.gain[found].sum() <= len(best):
                found = None
            outcome = "regions"
        else:
            stage = {"target": target, "columns": len(keep), "forced": int(forced.sum())}
            stages.append(stage)
            share = time.perf_counter() + _TARGET_SHARE * (deadline - time.perf_counter())
            found, outcome, nodes = _restricted_milp(faces, keep, forced, target, share)
            stage.update(outcome=outcome, nodes=nodes)
        if outcome == "time":  # hard to decide: maximise instead, with HiGHS's bound
            goal = len(best) + 1
            slack = total - goal * scale
            keep = np.flatnonzero(reduced >= -slack)
            forced = reduced[keep] > slack
            stage = {"target": f">={goal}", "columns": len(keep), "forced": int(forced.sum())}
            stages.append(stage)
            found, upper, nodes = _best_milp(faces, keep, forced, goal, deadline)
            stage.update(outcome="found" if found is not None else "time", nodes=nodes)
            # every tiling with >= goal quads was in this MILP, so the optimum is
            # at most max(start, its bound)
            if max(len(best), upper) < bound:
                bound, basis = max(len(best), upper), "milp"
        if found is not None:
            best = faces.quads[found[found >= len(faces.triangles)] - len(faces.triangles)]
            tiling = faces.triangles[found[found < len(faces.triangles)]]
            break
        if outcome != "infeasible":
            break
        target -= 1
        bound, basis = target, "milp"
    proof["nodes"] = sum(s["nodes"] for s in stages)
    return best, bound, tiling, basis


def _regions(faces: _Faces, tiling: np.ndarray, bound: int, deadline: float, stage: dict):
    """Region searches (large neighbourhoods) from a tiling (face columns):
    the faces of the tiling with a vertex among the k points nearest a
    random vertex of one of its triangles (a random point if it has none)
    are freed, and a MILP over every face on the freed faces' vertices
    (the others fixed: their rows' right-hand sides drop) retiles the hole
    with the most quads, from the hole's own tiling; k grows by a quarter
    after a MILP proven within its few seconds and shrinks after one that was
    not.  Until `deadline`, or the tiling has `bound` quads.  Returns the best
    tiling's columns (each accepted one checked in integers); `stage` gets
    the regions tried and the quads gained.  On Graph 380 from the default
    pipeline's 352 quads: 364 in 120 s (random centres: 361), no further in
    300 s (the LP bound is 367.5)."""
    rng = np.random.default_rng(0)
    n = faces.n
    corners = np.full((faces.count, 4), n, dtype=np.int64)  # n pads a triangle
    corners[: len(faces.triangles), :3] = faces.triangles
    corners[len(faces.triangles) :] = faces.quads
    floats = faces.floats
    tiling = np.asarray(tiling, dtype=np.int64)
    k, tried, gained = 12, 0, 0
    while time.perf_counter() < deadline - 0.5 and faces.gain[tiling].sum() < bound:
        lone = tiling[faces.gain[tiling] == 0]  # the tiling's triangles: quads missing there
        centre = floats[rng.integers(n)]
        if len(lone):
            centre = floats[corners[lone[rng.integers(len(lone))], rng.integers(3)]]
        near = np.argsort(((floats - centre) ** 2).sum(axis=1))[: min(k, n)]
        marked = np.zeros(n + 1, dtype=bool)
        marked[near] = True
        freed = marked[corners[tiling]].any(axis=1)
        hole = np.zeros(n + 1, dtype=bool)
        hole[corners[tiling[freed]].ravel()] = True
        hole[n] = True
        columns = np.flatnonzero(hole[corners].all(axis=1))
        seconds = min(_REGION_SECONDS, deadline - time.perf_counter())
        found, proven = _retile(faces, tiling[~freed], tiling[freed], columns, seconds)
        tried += 1
        if found is not None:
            gained += int(faces.gain[found].sum() - faces.gain[tiling[freed]].sum())
            tiling = np.concatenate([tiling[~freed], found])
        k = min(int(k * 1.25) + 1, n) if proven else max(int(k / 1.25), 8)
    stage.update(regions=tried, gained=gained, outcome="found" if gained else "time", nodes=0)
    return tiling


def _retile(faces: _Faces, fixed: np.ndarray, hole: np.ndarray, columns: np.ndarray, seconds):
    """The most quads tiling the `hole` (face columns) with the faces `columns`,
    the `fixed` faces kept, within `seconds`: (the new hole faces or None if
    not better, whether HiGHS proved its answer optimal)."""
    kept = np.zeros(faces.count, dtype=np.int64)
    kept[fixed] = 1
    rhs = faces.b - faces.A @ kept  # what the hole's faces must meet, exactly
    matrix = faces.A[:, columns]
    rows = np.flatnonzero(np.diff(matrix.tocsr().indptr))
    if np.any(np.delete(rhs, rows)):
        raise CertificationError("internal error: the fixed faces do not tile the rest")
    # presolve off: 0.05 s instead of 1.7 s on a 1,300-face hole of 60 points
    options = {"mip_heuristic_run_feasibility_jump": False, "presolve": "off"}
    model = Model(maximize=True, time_limit=seconds, **options)
    model.add_rows(rhs[rows].astype(np.float64), rhs[rows].astype(np.float64))
    count = len(columns)
    model.add_columns(
        faces.gain[columns], np.zeros(count), np.ones(count), matrix[rows], integer=True
    )
    model.set_start(np.isin(columns, hole).astype(np.float64))
    solution = model.solve()
    proven = solution.status == "optimal"
    if not solution.feasible or solution.objective < faces.gain[hole].sum() + 0.5:
        return None, proven
    chosen = columns[solution.values > 0.5]
    picked = np.zeros(faces.count, dtype=np.int64)
    picked[chosen] = 1
    # integral rows met exactly, and more quads than the hole had (counted, not the objective)
    if (
        not np.array_equal(faces.A @ picked, rhs)
        or faces.gain[chosen].sum() <= faces.gain[hole].sum()
    ):
        return None, proven
    return chosen, proven


def _sorted_keys(rows: np.ndarray, n: int) -> np.ndarray:
    """One int64 key per index row, its vertex order ignored."""
    key = np.zeros(len(rows), dtype=np.int64)
    for column in np.sort(rows, axis=1).T:
        key = key * n + column
    return key


def _restricted_milp(faces, keep, forced, target, deadline):
    """A tiling with exactly `target` quads over the kept faces: (its quad
    columns or None, "found" | "infeasible" | "time", nodes).

    A pure feasibility problem (zero objective, a row fixing the quad count):
    HiGHS stops at the first solution; its presolve is off (on these models it
    cost 4x the whole search).
    """
    if deadline - time.perf_counter() <= 0:
        return None, "time", 0
    model = _model(faces, deadline, keep, lower=forced, integer=True)
    count = len(keep)
    model.set_costs(np.zeros(count))
    quads = np.flatnonzero(faces.gain[keep] == 1)
    counter = sparse.csr_array((np.ones(len(quads)), quads, [0, len(quads)]), shape=(1, count))
    model.add_rows([target], [target], counter)
    model.set_options(presolve="off")
    solution = model.solve()
    if solution.status == "infeasible":
        return None, "infeasible", solution.nodes
    if solution.status == "optimal" and solution.values is not None:
        chosen = keep[solution.values > 0.5]
        rounded = np.zeros(faces.count, dtype=np.int64)
        rounded[chosen] = 1
        # integral rows met exactly (not within a tolerance), with `target` quads
        if np.array_equal(faces.A @ rounded, faces.b) and faces.gain[chosen].sum() == target:
            return chosen, "found", solution.nodes
        raise CertificationError("internal error: HiGHS returned a tiling that is not one")
    return None, "time", solution.nodes


def _best_milp(faces, keep, forced, goal, deadline):
    """The most quads over the kept faces, until `deadline`: (the quad and
    triangle columns of the best tiling with at least `goal` quads or None,
    an upper bound on its quads, nodes)."""
    model = _model(faces, deadline, keep, lower=forced, integer=True)
    model.cut_off(goal - 0.5)  # tilings below goal
    solution = model.solve()
    if solution.status == "infeasible":
        return None, goal - 1, solution.nodes
    chosen = None
    if solution.feasible:
        chosen = keep[solution.values > 0.5]
        rounded = np.zeros(faces.count, dtype=np.int64)
        rounded[chosen] = 1
        if not np.array_equal(faces.A @ rounded, faces.b) or faces.gain[chosen].sum() < goal:
            chosen = None  # a time-limited run's values that are not a tiling: ignored
    upper = faces.quads.shape[0]
    if solution.bound is not None:
        upper = math.floor(solution.bound + 1e-6)
    return chosen, upper, solution.nodes


def _result(ps, best, tiling, summary, status, bound, start_count, seed, proof):
    """The certified answer (with the solver's tiling, checked as a mesh)."""
    quads = caller_rows(ps, best)
    if tiling is None:
        report = certify(ps, quads)
    else:
        report = certify(ps, quads, triangles=caller_rows(ps, tiling))
        proof["tiling_triangles"] = len(tiling)
    if not report.valid or report.mesh_valid is False:
        raise CertificationError(f"internal error, the optimum failed certification: {report}")
    h, collinear = summary.h, summary.collinear
    return Quadrangulation(
        points=ps,
        quads=quads,
        method="optimum",
        h=h,
        collinear=collinear,
        status=status,
        bound=int(bound),
        bound_scope="points",  # over every valid quad of S, not a candidate set
        seed=seed,
        certified=True,
        stats=Stats(
            mis="optimum",  # the fields of quadrangulate's stats, for one JSON shape
            mis_status=status,
            mis_bound=int(bound),
            proven_by=proof["bound_by"] if status == "optimal" else None,
            candidates="all",
            seed=seed,
            status=status,
            bound=int(bound),
            gap=int(bound) - len(quads),
            full=full_quadrangulation(len(quads), int(bound), ps.n, h, collinear),
            start=start_count,
            proof=Proof(**proof),
        ),
    )


def full_quadrangulation(quads: int, bound: int, n: int, h: int, collinear: bool) -> str:
    """Whether S has a *full* convex quadrangulation (every point a vertex, the
    hull covered by quads), from a partial one with `quads` quads and a proven
    `bound`: one has q = n - h/2 - 1 quads (h points on the hull's boundary),
    so it "exists" iff the optimum is q with h even; "impossible" when h is
    odd, the points are collinear or the bound is below q; else "unknown".

    >>> full_quadrangulation(4, 4, 9, 8, False)  # the 3 x 3 grid: q = 9 - 4 - 1
    'exists'
    >>> full_quadrangulation(1, 1, 5, 3, False), full_quadrangulation(3, 5, 10, 8, False)
    ('impossible', 'unknown')
    """
    if collinear or n < 4 or h % 2:
        return "impossible"
    q = n - h // 2 - 1
    if quads >= q:
        return "exists"
    return "impossible" if bound < q else "unknown"
