"""Benchmark: intersection-graph construction against CGAL insertion time, same run.

Valid candidate quads of n uniform points after K lifting iterations (CGAL 3D
Delaunay of random heights, projected tetrahedra kept when strictly convex
and exactly empty), then the graph by the vectorized path; at n = 1e3 also
the sweep path, and the check that both give the same edges.

Run: ``python3 benchmarks/bench_graph.py [--sizes 10000 100000] [--iterations 10]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from exactquads.graph import diagonal_cliques, intersection_graph
from exactquads.lifting import closest_pair_distance, delaunay_tetrahedra, random_heights
from exactquads.points import as_point_set
from exactquads.predicates import convex_quads
from exactquads.validity import valid_mask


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000])
    parser.add_argument("--iterations", type=int, default=10)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    for n in args.sizes:
        ps, quads, cgal_total = valid_quads(n, args.iterations, args.seed)
        insert = cgal_insert_seconds(ps, args.seed)
        start = time.perf_counter()
        graph = intersection_graph(ps, quads)
        seconds = time.perf_counter() - start
        print(f"n={n}: graph {seconds:.2f} s", flush=True)
        start = time.perf_counter()
        cliques = diagonal_cliques(ps, quads, graph)
        clique_seconds = time.perf_counter() - start
        print(
            f"n={n} K={args.iterations}: {len(quads)} valid quads, {graph.m} edges; "
            f"graph {seconds:.2f} s; CGAL insert {insert:.2f} s (ratio {seconds / insert:.2f}), "
            f"CGAL DT3 total over K {cgal_total:.2f} s (ratio {seconds / cgal_total:.2f}); "
            f"{len(cliques)} diagonal cliques in {clique_seconds:.2f} s",
            flush=True,
        )
    ps, quads, _ = valid_quads(1000, args.iterations, args.seed)
    start = time.perf_counter()
    vectorized = intersection_graph(ps, quads)
    middle = time.perf_counter()
    swept = intersection_graph(ps, quads, method="sweep")
    end = time.perf_counter()
    same = np.array_equal(vectorized.pairs(), swept.pairs())
    print(
        f"n=1000 K={args.iterations}: {len(quads)} quads, {vectorized.m} edges; vectorized "
        f"{middle - start:.3f} s, sweep {end - middle:.2f} s "
        f"(ratio {(end - middle) / (middle - start):.0f}x); "
        f"identical graphs: {same}"
    )


if __name__ == "__main__":
    main()
