"""Benchmark: candidate stages of QUADs as ratios to CGAL insertion, same run.

n uniform points in the unit square (float64 input, so the exact predicates run
their certified-float route), K liftings with the seed recipe of
:func:`exactquads.quads.tetra.tetra_candidates`.  Per stage, CPU seconds summed
over the K iterations (the machine is shared; CGAL and numpy here are single
threaded), each as a ratio to CGAL's own bulk insertion:

- insert: ``Delaunay_triangulation_3.insert(list of Point_3)``;
- points: building that list of ``Point_3`` from numpy;
- extract: finite cells to an (m, 4) index array (``cgal._tetrahedra_of``);
- project: exact classification and CCW ordering (``project_tetrahedra``);
- dedup: distinct quads over the K iterations (the library's distinct set,
  ``distinct.distinct_quads``: one int64 key per quad, batched merges);
- validity: exact emptiness, once per distinct quad (``validity.empty_mask``,
  timed inside the distinct set's merges).

Then the whole ``tetra_candidates`` call (must find the same quads) and the
number of valid quads per point.  The paper (section 4, Random, n = 700) says
"most of the quadrangles are produced in the first 20 iterations.  The number
of valid quadrangles collected in these iterations is less than 14 per point";
``--paper`` prints the cumulative count per point after K = 1, 10, 20, 50 and
100 liftings at n = 700 and 1e4.  Prints a table, asserts nothing about time.

Run: ``python3 benchmarks/bench_candidates.py [--sizes 10000 100000] [--iterations 10]
[--paper]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout
from exactquads.geometry.points import as_point_set  # noqa: E402
from exactquads.quads import cgal, closest_pair, distinct, lifting  # noqa: E402  # noqa: E402
from exactquads.quads.projection import project_tetrahedra  # noqa: E402
from exactquads.quads.tetra import tetra_candidates  # noqa: E402
from exactquads.quads.validity import empty_mask  # noqa: E402

STAGES = ("points", "insert", "extract", "project", "dedup", "validity")


def stages(n: int, iterations: int, seed: int) -> dict[str, float]:
    """CPU seconds of each stage, counts, and the end-to-end call, for one size."""
    from CGAL.CGAL_Kernel import Point_3
    from CGAL.CGAL_Triangulation_3 import Delaunay_triangulation_3

    ps = as_point_set(np.random.default_rng(seed).random((n, 2)))
    c = closest_pair.closest_pair_distance(ps.ints)
    seconds = dict.fromkeys(STAGES, 0.0)
    found, tetrahedra = [], 0
    for child in np.random.SeedSequence(seed).spawn(iterations):
        heights = lifting.random_heights(ps.n, c, np.random.default_rng(child))
        xyz = np.column_stack([ps.floats, heights])
        t0 = time.process_time()
        points = list(map(Point_3, xyz[:, 0].tolist(), xyz[:, 1].tolist(), xyz[:, 2].tolist()))
        t1 = time.process_time()
        tri = Delaunay_triangulation_3()
        tri.insert(points)
        t2 = time.process_time()
        tetra = cgal._tetrahedra_of(tri, xyz)
        t3 = time.process_time()
        _, quads = project_tetrahedra(ps, tetra)
        t4 = time.process_time()
        seconds["points"] += t1 - t0
        seconds["insert"] += t2 - t1
        seconds["extract"] += t3 - t2
        seconds["project"] += t4 - t3
        tetrahedra += len(tetra)
        found.append(quads)
        del tri, points
    # the library's distinct set (batched merges, validity of new quads only);
    # validity CPU is timed inside distinct._empty_all, dedup is the rest
    validity_seconds = [0.0]

    def timed_empty_all(points, quads, executor):
        start = time.process_time()
        mask = empty_mask(points, quads)
        validity_seconds[0] += time.process_time() - start
        return mask

    t0 = time.process_time()
    saved, distinct._empty_all = distinct._empty_all, timed_empty_all
    try:
        distinct_set = distinct.distinct_quads(ps, iterations, None)
        for i, quads in enumerate(found):
            distinct_set.add(i, quads)
        distinct_set.flush()
    finally:
        distinct._empty_all = saved
    t1 = time.process_time()
    valid_quads, _ = distinct_set.result()
    seconds["dedup"] = t1 - t0 - validity_seconds[0]
    seconds["validity"] = validity_seconds[0]
    t0, w0 = time.process_time(), time.perf_counter()
    result = tetra_candidates(ps, iterations=iterations, seed=seed)
    seconds["call"] = time.process_time() - t0
    seconds["call_wall"] = time.perf_counter() - w0
    if not np.array_equal(result.quads, valid_quads):
        raise AssertionError("tetra_candidates disagrees with the staged run")
    return {
        **seconds,
        "n": ps.n,
        "tetrahedra": tetrahedra,
        "candidates": len(distinct_set.quads),
        "valid": len(valid_quads),
        "per_point": len(valid_quads) / ps.n,
    }


def paper_check(n: int, iterations: int, seed: int) -> str:
    """Valid quads per point after many iterations (paper: < 14 on random sets)."""
    ps = as_point_set(np.random.default_rng(seed).random((n, 2)))
    start = time.perf_counter()
    result = tetra_candidates(ps, iterations=iterations, seed=seed)
    wall = time.perf_counter() - start
    new = [row["new_valid"] for row in result.per_iteration]
    gained = np.cumsum(new) / ps.n
    marks = ", ".join(f"K={k}: {gained[k - 1]:.2f}" for k in (1, 10, 20, 50) if k <= len(new))
    return (
        f"n={ps.n} K={iterations}: {result.stats['totals']['valid_per_point']:.2f} valid quads "
        f"per point ({marks}), {wall:.0f} s wall"
    )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=float, nargs="+", default=[1e4, 1e5])
    parser.add_argument("--iterations", type=int, default=10)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--paper", action="store_true", help="also K=100 at n=700 and 1e4")
    args = parser.parse_args(argv)
    print(f"candidate stages, K = {args.iterations} liftings: CPU seconds (ratio to insert)")
    header = f"{'n':>7} {'tetra':>9} {'distinct':>9} {'valid':>8} {'/pt':>6}"
    header += "".join(f" {name:>15}" for name in STAGES)
    header += f" {'tetra_candidates':>18} {'wall':>7}"
    print(header)
    for size in args.sizes:
        r = stages(int(size), args.iterations, args.seed)
        line = f"{r['n']:>7} {r['tetrahedra']:>9} {r['candidates']:>9} {r['valid']:>8}"
        line += f" {r['per_point']:>6.2f}"
        for name in STAGES + ("call",):
            cell = f"{r[name]:.2f} ({r[name] / r['insert']:.2f})"
            line += f" {cell:>{18 if name == 'call' else 15}}"
        line += f" {r['call_wall']:>7.1f}"
        print(line, flush=True)
    if args.paper:
        for n in (700, 10_000):
            print(paper_check(n, 100, args.seed), flush=True)


if __name__ == "__main__":
    main()
