"""Benchmark: intersection-graph construction against CGAL insertion time, same run.

Valid candidate quads of n uniform points after K lifting iterations (CGAL 3D
Delaunay of random heights, projected tetrahedra kept when strictly convex
and exactly empty), then the graph by the vectorized path (wall and CPU
seconds, best of --repeat, with its stages); with ``--baseline REV`` also the
vectorized path of ``exactquads/graph.py`` at git revision REV, timed on the
same quads, and the check that both graphs are identical.  At the end, at
n = 1e3, the sweep path and the check that it gives the same edges.

Run: ``python3 benchmarks/bench_graph.py [--sizes 10000 100000] [--iterations 10]
[--baseline c58c870]``; the paper-sized case is ``--sizes 700 --iterations 100``.
"""

from __future__ import annotations

import argparse
import functools
import subprocess
import time
import types
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from exactquads.geometry.points import as_point_set
from exactquads.geometry.predicates import convex_quads
from exactquads.quads import graph
from exactquads.quads.cgal import delaunay_tetrahedra
from exactquads.quads.closest_pair import closest_pair_distance
from exactquads.quads.lifting import random_heights
from exactquads.quads.validity import valid_mask

ROOT = Path(__file__).resolve().parents[1]


def valid_quads(n: int, iterations: int, seed: int) -> tuple[object, np.ndarray, float]:
    """(PointSet, distinct valid CCW quads, total CGAL insertion seconds)."""
    rng = np.random.default_rng(seed)
    xy = rng.integers(0, 2**24, size=(n, 2))
    ps = as_point_set(xy)
    c = closest_pair_distance(ps.ints)
    found, cgal = [], 0.0
    for _ in range(iterations):
        xyz = np.column_stack([ps.floats, random_heights(ps.n, c, rng)])
        start = time.perf_counter()
        tetrahedra = delaunay_tetrahedra(xyz)
        cgal += time.perf_counter() - start
        convex, ordered = convex_quads(ps, tetrahedra)
        found.append(ordered[convex])
    quads = np.unique(np.concatenate(found), axis=0)
    return ps, quads[valid_mask(ps, quads)], cgal


def cgal_insert_seconds(ps, seed: int) -> float:
    """One bulk CGAL 3D Delaunay insertion of the lifted points (no extraction)."""
    from CGAL.CGAL_Kernel import Point_3
    from CGAL.CGAL_Triangulation_3 import Delaunay_triangulation_3

    rng = np.random.default_rng(seed)
    z = rng.random(ps.n)
    points = [Point_3(float(x), float(y), float(h)) for (x, y), h in zip(ps.floats, z, strict=True)]
    start = time.perf_counter()
    Delaunay_triangulation_3().insert(points)
    return time.perf_counter() - start


def load_baseline(revision: str) -> types.ModuleType:
    """exactquads/graph.py as of a git revision, as a module (for old-vs-new timing)."""
    source = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{revision}:exactquads/graph.py"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    module = types.ModuleType(f"graph_{revision}")
    exec(compile(source, f"{revision}:exactquads/graph.py", "exec"), module.__dict__)
    return module


def timed(function, *args, repeat: int = 1):
    """(result, best wall seconds, best CPU seconds) over `repeat` runs."""
    walls, cpus = [], []
    for _ in range(repeat):
        wall, cpu = time.perf_counter(), time.process_time()
        result = function(*args)
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return result, min(walls), min(cpus)


def stages(ps, quads) -> str:
    """CPU seconds of the vectorized path's stages (one run)."""
    out, clock = {}, time.process_time()
    ps, quads, label = graph._spatial_order(ps, quads)
    out["spatial-order"], clock = time.process_time() - clock, time.process_time()
    shared = graph._shared_vertex_keys(ps, quads, label)
    out["shared-vertex"], clock = time.process_time() - clock, time.process_time()
    crossing = graph._crossing_keys(ps, quads, label)
    out["crossings"], clock = time.process_time() - clock, time.process_time()
    keys = np.sort(np.concatenate(shared + crossing))  # disjoint, repeat-free lists
    out["merge"], clock = time.process_time() - clock, time.process_time()
    graph.QuadGraph.from_keys(len(quads), keys)
    out["csr"] = time.process_time() - clock
    counts = f"{sum(map(len, shared))} + {sum(map(len, crossing))} keys"
    return ", ".join(f"{k} {v:.2f}" for k, v in out.items()) + f" (CPU s; {counts})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000])
    parser.add_argument("--iterations", type=int, default=10)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    parser.add_argument("--baseline", metavar="REV", help="also time graph.py at git REV")
    parser.add_argument("--no-sweep", action="store_true", help="skip the n=1000 sweep check")
    parser.add_argument(
        "--workers", type=int, default=0, help="also time executor= with N processes"
    )
    args = parser.parse_args()
    baseline = load_baseline(args.baseline) if args.baseline else None
    for n in args.sizes:
        ps, quads, cgal_total = valid_quads(n, args.iterations, args.seed)
        insert = cgal_insert_seconds(ps, args.seed)
        g, wall, cpu = timed(graph.intersection_graph, ps, quads, repeat=args.repeat)
        print(
            f"n={n} K={args.iterations}: {len(quads)} valid quads, {g.m} edges; "
            f"graph {wall:.2f} s wall, {cpu:.2f} s CPU; CGAL insert {insert:.2f} s "
            f"(ratio {wall / insert:.1f}), CGAL DT3 total over K {cgal_total:.2f} s "
            f"(ratio {wall / cgal_total:.2f})",
            flush=True,
        )
        print(f"  stages: {stages(ps, quads)}", flush=True)
        if args.workers:
            with ProcessPoolExecutor(args.workers) as pool:
                graph.intersection_graph(ps, quads[:2], executor=pool)  # start the workers
                run = functools.partial(graph.intersection_graph, executor=pool)
                pg, p_wall, p_cpu = timed(run, ps, quads, repeat=args.repeat)
            same = np.array_equal(pg.indptr, g.indptr) and np.array_equal(pg.indices, g.indices)
            print(
                f"  executor ({args.workers} processes): {p_wall:.2f} s wall, {p_cpu:.2f} s CPU "
                f"here; speed-up {wall / p_wall:.2f}x wall; identical graphs: {same}",
                flush=True,
            )
        if baseline is not None:
            old, old_wall, old_cpu = timed(baseline.intersection_graph, ps, quads)
            same = np.array_equal(old.indptr, g.indptr) and np.array_equal(old.indices, g.indices)
            print(
                f"  baseline {args.baseline}: {old_wall:.2f} s wall, {old_cpu:.2f} s CPU "
                f"(ratio to CGAL insert {old_wall / insert:.1f}); speed-up {old_wall / wall:.1f}x "
                f"wall, {old_cpu / cpu:.1f}x CPU; identical graphs: {same}",
                flush=True,
            )
        start = time.perf_counter()
        cliques = graph.diagonal_cliques(ps, quads, g)
        print(f"  {len(cliques)} diagonal cliques in {time.perf_counter() - start:.2f} s")
    if args.no_sweep:
        return
    ps, quads, _ = valid_quads(1000, args.iterations, args.seed)
    vectorized, fast, _ = timed(graph.intersection_graph, ps, quads)
    swept, slow, _ = timed(lambda: graph.intersection_graph(ps, quads, method="sweep"))
    same = np.array_equal(vectorized.pairs(), swept.pairs())
    print(
        f"n=1000 K={args.iterations}: {len(quads)} quads, {vectorized.m} edges; vectorized "
        f"{fast:.3f} s, sweep {slow:.2f} s (ratio {slow / fast:.0f}x); identical graphs: {same}"
    )


if __name__ == "__main__":
    main()
