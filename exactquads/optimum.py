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

How it is solved (HiGHS through ``highspy``): the LP relaxation over every
face (column generation: quads enter when their reduced cost is positive);
its dual y gives, for *any* y, the bound B = y.b + sum_F max(0, c_F - y.A_F),
evaluated exactly in integers (y rounded to multiples of 2**-k); U =
min(floor(B), floor(q)).  The search then tries the targets T = U, U - 1, ...
down to the start + 1: a solution with T quads uses only faces whose reduced
cost loss fits in B - T (and keeps every face whose positive reduced cost
exceeds it), so a small restricted MILP either finds one (optimal: no
larger target was feasible) or proves none exists.  The answer is never
smaller than the start (a heuristic result, completed to a mesh whose leftover
triangles are paired), and every answer is certified with
:func:`exactquads.certify` and, as a whole subdivision, in mesh mode.  Sets in
convex position (every point a strict hull vertex) have the closed form
floor((n - 2) / 2): a fan of quads reaches floor(q).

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
closed by the LP bound 90.5 (323 s before the exact start was added).

Examples
--------
>>> grid = [(x, y) for x in range(3) for y in range(3)]
>>> result = maximum_quadrangulation(grid, start=[], time_limit=30)  # no head start
>>> len(result.quads), result.stats["status"], result.stats["bound"]
(4, 'optimal', 4)
>>> result.stats["proof"]["formulation"]
{'triangles': 32, 'quads': 12, 'rows': 28}
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from scipy import sparse

from exactquads.certificate import certify
from exactquads.errors import CertificationError, InputError
from exactquads.geometry.hull import hull
from exactquads.geometry.points import PointSet, as_point_set
from exactquads.geometry.predicates import canonical_rotation
from exactquads.highs import Model
from exactquads.mis.bound import weak_duality_bound
from exactquads.quads.allquads import MAX_POINTS, empty_faces
from exactquads.quads.metrics import quad_count_bound
from exactquads.result import Quadrangulation

__all__ = ["maximum_quadrangulation"]

#: Liftings of the default heuristic start (the default pipeline's count).
START_ITERATIONS = 100
#: Share of the time limit kept back for extracting and certifying the answer.
_RESERVE = 0.03
#: Share of the time limit the default start's exact solve (candidate graph) gets.
_EXACT_START_SHARE = 0.15
#: Share of the remaining time a target stage gets before maximising instead.
_TARGET_SHARE = 0.4


def maximum_quadrangulation(
    points: Any,
    *,
    time_limit: float = 60.0,
    start: Any = None,
    seed: int | None = 0,
    max_points: int = MAX_POINTS,
) -> Quadrangulation:
    """The largest partial convex quadrangulation of `points`, proven when time allows.

    Parameters
    ----------
    points
        Anything :func:`exactquads.geometry.points.as_point_set` accepts.
    time_limit
        Wall-clock seconds for the whole call (start, enumeration, solve,
        certification): a positive finite number.
    start
        (m, 4) caller point indices of a partial convex quadrangulation to
        start from (never returns fewer quads); by default
        the best of :func:`exactquads.quadrangulate` with tetra candidates
        (the default pipeline) and with tetra + pairing candidates, greedy
        and exact (``mis="exact"`` in 15 % of the time limit).
    seed
        Seed of the default start's liftings.
    max_points
        Limit on the distinct points (faces are enumerated, about n^3 work).

    Returns
    -------
    Quadrangulation
        ``method="optimum"``; ``stats`` holds ``status`` ("optimal" over all
        valid quads, or "feasible"), ``bound`` (proven over all valid quads,
        at most floor(q)), ``gap`` (bound - quads), ``start`` (quads of the
        start) and ``proof`` (formulation size, LP bound, stages, nodes,
        seconds).

    Raises
    ------
    InputError
        Bad points or start, a time limit that is not positive and finite, or
        more than `max_points` distinct points.
    """
    deadline = _deadline(time_limit)
    clock = time.perf_counter()
    ps = as_point_set(points)
    vertices, boundary = hull(ps)
    h, collinear = len(boundary), len(vertices) < 3
    ceiling = quad_count_bound(ps.n, h, collinear=collinear)
    proof: dict[str, Any] = {"ceiling": ceiling, "method": None, "seconds": {}}
    seconds = proof["seconds"]

    convex = ps.n >= 4 and len(vertices) == ps.n
    share = _EXACT_START_SHARE * (deadline - time.perf_counter())
    best = _start(
        ps, start, collinear, ceiling, heuristic=not convex, seed=seed, exact_seconds=share
    )
    start_count = len(best)
    seconds["start"] = time.perf_counter() - clock
    bound, tiling, basis = ceiling, None, "counting-bound"
    if convex:  # no heuristic needed: the fan reaches floor(q)
        best, proof["method"] = _fan(vertices, ceiling), "convex position: fan of floor(q) quads"
    elif len(best) >= ceiling:
        proof["method"] = "start reaches floor(q)"
    else:
        if ps.n > max_points:
            raise InputError(
                f"the exact optimum enumerates every face, limited to {max_points} points; "
                f"got {ps.n} distinct points"
            )
        best, bound, tiling, basis = _prove(ps, boundary, best, ceiling, deadline, proof)
    status = "optimal" if len(best) >= bound else "feasible"
    proof["bound_by"] = basis
    seconds["total"] = time.perf_counter() - clock
    return _result(ps, best, tiling, h, collinear, status, bound, start_count, proof)


def _deadline(time_limit: Any) -> float:
    try:
        limit = float(time_limit)
    except (TypeError, ValueError):
        raise InputError(f"time_limit must be a number of seconds, got {time_limit!r}") from None
    if not math.isfinite(limit) or limit <= 0:
        raise InputError(f"time_limit must be positive and finite, got {time_limit!r}")
    return time.perf_counter() + limit * (1 - _RESERVE)


def _start(
    ps: PointSet,
    start: Any,
    collinear: bool,
    ceiling: int,
    *,
    heuristic: bool,
    seed: int | None,
    exact_seconds: float,
) -> np.ndarray:
    """The start as (m, 4) distinct-point quads, certified (without `start`, the
    heuristics' best answer if `heuristic`, else none; the exact one over the
    tetra + pairing candidates gets `exact_seconds`)."""
    if collinear or ps.n < 4:
        if start is not None and len(np.asarray(start).reshape(-1)):
            raise InputError("start has quads, but the points have none (collinear or n < 4)")
        return np.zeros((0, 4), dtype=np.int64)
    if start is None and not heuristic:
        return np.zeros((0, 4), dtype=np.int64)
    if start is None:
        from exactquads.pipeline import quadrangulate

        # the default pipeline (so never fewer than it, same seed) and the richer
        # candidates, greedy and exact over their graph (which often reaches the
        # optimum: 90 and 97 quads, the bounds, on 100 uniform and cross points)
        runs = [{"candidates": "tetra"}, {"candidates": "both"}]
        if exact_seconds > 0:
            runs.append({"candidates": "both", "mis": "exact", "time_limit": exact_seconds})
        quads = max(
            (
                quadrangulate(ps, iterations=START_ITERATIONS, seed=seed, **run).quads
                for run in runs
            ),
            key=len,
        )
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


def _fan(vertices: np.ndarray, count: int) -> np.ndarray:
    """Quads (v0, v_2i+1, v_2i+2, v_2i+3) of a convex polygon: floor((n - 2) / 2)."""
    i = 2 * np.arange(count)
    return np.stack(
        [np.full(count, vertices[0]), vertices[i + 1], vertices[i + 2], vertices[i + 3]], axis=1
    )


class _Faces:
    """Every closed-empty triangle and valid quad, and the side rows over them."""

    def __init__(self, ps: PointSet, boundary: np.ndarray) -> None:
        view = ps.distinct_view  # distinct-point indices
        self.triangles, self.quads = empty_faces(view, max_points=ps.n)
        n, t = ps.n, len(self.triangles)
        columns, keys, signs = [], [], []
        for offset, faces in ((0, self.triangles), (t, self.quads)):
            ahead = np.roll(faces, -1, axis=1)
            keys.append((np.minimum(faces, ahead) * n + np.maximum(faces, ahead)).ravel())
            signs.append(np.where(faces < ahead, 1, -1).ravel())  # face left of low -> high
            columns.append(np.repeat(np.arange(len(faces)) + offset, faces.shape[1]))
        key = np.concatenate(keys)
        self.sides, row = np.unique(key, return_inverse=True)
        self.count = t + len(self.quads)
        self.A = sparse.csc_matrix(
            (np.concatenate(signs), (row, np.concatenate(columns))),
            shape=(len(self.sides), self.count),
            dtype=np.int64,
        )
        # hull edges, counter-clockwise: the inside is left of a -> b
        a, b = boundary, np.roll(boundary, -1)
        where = np.searchsorted(self.sides, np.minimum(a, b) * n + np.maximum(a, b))
        self.b = np.zeros(len(self.sides), dtype=np.int64)
        self.b[where] = np.where(a < b, 1, -1)
        self.gain = np.concatenate(
            [np.zeros(t, dtype=np.int64), np.ones(len(self.quads), np.int64)]
        )

    def size(self) -> dict[str, int]:
        return {"triangles": len(self.triangles), "quads": len(self.quads), "rows": len(self.sides)}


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
    `lower`, else 0), maximising quads, until `deadline`; `options` go to HiGHS."""
    model = Model(maximize=True, time_limit=deadline - time.perf_counter(), **options)
    rhs = faces.b.astype(np.float64)
    model.add_rows(rhs, rhs)
    count = len(columns)
    low = np.zeros(count) if lower is None else lower.astype(np.float64)
    model.add_columns(
        faces.gain[columns], low, np.ones(count), faces.A[:, columns], integer=integer
    )
    return model


def _lp_duals(faces: _Faces, deadline: float, proof: dict) -> np.ndarray | None:
    """Duals of the LP relaxation over every face (None: out of time).

    Interior point without crossover: near-optimal duals are enough, as any
    duals give a valid bound (:func:`~exactquads.mis.bound.weak_duality_bound`);
    on these degenerate LPs it was 4x faster than the simplex (the 40-point
    double circle).
    """
    model = _model(faces, deadline, np.arange(faces.count), solver="ipm", run_crossover="off")
    solution = model.solve()
    duals = solution.duals
    if solution.status != "optimal" or duals is None:
        return None
    if not np.all(np.abs(duals) < 2.0**40):  # never seen; would not scale exactly
        return None
    proof["lp"] = {"value": solution.objective}
    return duals


def _prove(ps, boundary, best, ceiling, deadline, proof):
    """Search over every face: the best quads found and the proven bound."""
    seconds = proof["seconds"]
    clock = time.perf_counter()
    faces = _Faces(ps, boundary)
    proof["formulation"] = faces.size()
    seconds["enumerate"] = time.perf_counter() - clock
    clock = time.perf_counter()
    duals = _lp_duals(faces, deadline, proof)
    seconds["lp"] = time.perf_counter() - clock
    if duals is None:
        proof["method"] = "out of time in the LP"
        return best, ceiling, None, "counting-bound"
    dual = weak_duality_bound(faces.A, faces.b, faces.gain, duals, equalities=True)
    total, scale, reduced = dual.total, dual.scale, dual.reduced
    bound = min(ceiling, total // scale)
    basis = "counting-bound" if bound == ceiling else "exact-dual-bound"
    proof["lp"]["bound"] = total / scale
    proof["method"] = "LP bound, then restricted MILPs by reduced cost"
    stages = proof["stages"] = []
    clock = time.perf_counter()
    target, tiling = bound, None
    while target > len(best):
        slack = total - target * scale  # loss in objective * scale a solution may afford
        keep = np.flatnonzero(reduced >= -slack)
        forced = reduced[keep] > slack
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
    seconds["search"] = time.perf_counter() - clock
    proof["nodes"] = sum(s["nodes"] for s in stages)
    return best, bound, tiling, basis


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


def _result(ps, best, tiling, h, collinear, status, bound, start_count, proof):
    """The certified answer (with the solver's tiling, checked as a mesh)."""
    quads = _caller_rows(ps, best)
    if tiling is None:
        report = certify(ps, quads)
    else:
        report = certify(ps, quads, triangles=_caller_rows(ps, tiling))
        proof["tiling_triangles"] = len(tiling)
    if not report.valid or report.mesh_valid is False:
        raise CertificationError(f"internal error, the optimum failed certification: {report}")
    return Quadrangulation(
        points=ps,
        quads=quads,
        method="optimum",
        h=h,
        collinear=collinear,
        status=status,
        bound=int(bound),
        bound_scope="points",  # over every valid quad of S, not a candidate set
        certified=True,
        stats={
            "mis": "optimum",  # the keys of quadrangulate's stats, for one JSON shape
            "mis_status": status,
            "mis_bound": int(bound),
            "candidates": "all",
            "status": status,
            "bound": int(bound),
            "gap": int(bound) - len(quads),
            "proven_by": proof["bound_by"] if status == "optimal" else None,
            "start": start_count,
            "proof": proof,
        },
    )


def _caller_rows(ps: PointSet, rows: np.ndarray) -> np.ndarray:
    """Distinct-point rows as caller indices, smallest first, rows sorted."""
    if len(rows) == 0:
        return np.zeros((0, rows.shape[1]), dtype=np.int64)
    rows = canonical_rotation(ps.original[rows])
    return rows[np.lexsort(rows.T[::-1])]
