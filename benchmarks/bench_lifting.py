"""Benchmark of exactquads.quads.cgal: CGAL insertion vs. index extraction, same run.

Run ``python benchmarks/bench_lifting.py [n ...]`` (default 1e4 and 1e5 uniform
points in the unit square, integer-scaled, lifted with random heights).  Prints
medians over repeats; nothing is asserted.  The ratios are to CGAL's own bulk
``insert`` of the same points measured in the same process.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout
from exactquads.quads import (  # noqa: E402
    capped_writes,
    cgal,
    closest_pair,
    lifting,  # noqa: E402
)


def _timed(f, *args):
    t0 = time.perf_counter()
    out = f(*args)
    return time.perf_counter() - t0, out


def bench(n: int, repeats: int = 3, seed: int = 0) -> dict[str, float]:
    """Median timings (seconds) of each stage of ``delaunay_tetrahedra`` at size ``n``."""
    from CGAL.CGAL_Kernel import Point_3
    from CGAL.CGAL_Triangulation_3 import Delaunay_triangulation_3

    rng = np.random.default_rng(seed)
    xy = np.unique(rng.integers(0, 2**30, size=(n, 2)), axis=0)
    t_cp, c2 = _timed(closest_pair.closest_pair_squared, xy)
    h = lifting.random_heights(len(xy), c2**0.5, rng)
    xyz = np.column_stack([xy.astype(np.float64), h])
    rows: dict[str, list[float]] = {k: [] for k in ("points", "insert", "extract", "call")}
    m = 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        pts = list(map(Point_3, xyz[:, 0].tolist(), xyz[:, 1].tolist(), xyz[:, 2].tolist()))
        t1 = time.perf_counter()
        tri = Delaunay_triangulation_3()
        tri.insert(pts)
        t2 = time.perf_counter()
        tets = cgal._tetrahedra_of(tri, xyz)
        t3 = time.perf_counter()
        rows["points"].append(t1 - t0)
        rows["insert"].append(t2 - t1)
        rows["extract"].append(t3 - t2)
        del tri, pts
        t_call, tets2 = _timed(cgal.delaunay_tetrahedra, xyz)
        rows["call"].append(t_call)
        assert np.array_equal(tets, tets2) or len(tets) == len(tets2)
        m = len(tets)
    med = {k: statistics.median(v) for k, v in rows.items()}
    med["closest_pair"] = t_cp
    med["cells"] = m
    med["n"] = len(xy)
    return med


def bench_2d(n: int, repeats: int = 3, seed: int = 0) -> dict[str, float]:
    """Median timings of ``delaunay_triangles_2d`` against CGAL's 2D insertion."""
    from CGAL.CGAL_Kernel import Point_2
    from CGAL.CGAL_Triangulation_2 import Delaunay_triangulation_2

    rng = np.random.default_rng(seed)
    xy = rng.random((n, 2))
    ins, ext = [], []
    for _ in range(repeats):
        pts = list(map(Point_2, xy[:, 0].tolist(), xy[:, 1].tolist()))
        t0 = time.perf_counter()
        tri = Delaunay_triangulation_2()
        tri.insert(pts)
        t1 = time.perf_counter()
        cgal._triangles_of(tri, xy)
        t2 = time.perf_counter()
        ins.append(t1 - t0)
        ext.append(t2 - t1)
    return {"insert": statistics.median(ins), "extract": statistics.median(ext)}


def bench_write(n: int, repeats: int = 15, seed: int = 0) -> dict[str, float]:
    """Minimum seconds of one Triangulation_3 write, whole and capped (alternating).

    The capped write (a file-size limit just past the part that is read) is
    what processes that call ``capped_writes.allow_capped_writes()`` get; a library
    in a caller's process writes the whole file.
    """
    rng = np.random.default_rng(seed)
    xy = np.unique(rng.integers(0, 2**30, size=(n, 2)), axis=0)
    c = closest_pair.closest_pair_squared(xy) ** 0.5
    xyz = np.column_stack([xy.astype(np.float64), lifting.random_heights(len(xy), c, rng)])
    tri = cgal._delaunay_3(xyz)
    bound = cgal._tds3_prefix(tri)
    times: dict[str, list[float]] = {"plain": [], "capped": []}
    previous = capped_writes.allow_capped_writes()
    try:
        for _ in range(repeats):
            times["plain"].append(_timed(cgal._write_and_read, tri)[0])
            times["capped"].append(_timed(cgal._write_and_read, tri, bound)[0])
    finally:
        capped_writes.allow_capped_writes(previous)
    return {key: min(values) for key, values in times.items()}


def main(argv: list[str]) -> None:
    sizes = [int(float(a)) for a in argv] or [10_000, 100_000]
    print("3D Delaunay of lifted points (medians of 3; ratios to CGAL bulk insert)")
    hdr = (
        f"{'n':>8} {'cells':>8} {'Point_3':>8} {'insert':>8} {'extract':>8} "
        f"{'ext/ins':>8} {'ins+ext':>8} {'/ins':>6} {'call':>7} {'/ins':>6} {'c.pair':>7}"
    )
    print(hdr)
    for n in sizes:
        r = bench(n)
        tot = r["insert"] + r["extract"]
        print(
            f"{r['n']:>8} {r['cells']:>8} {r['points']:>8.3f} {r['insert']:>8.3f} "
            f"{r['extract']:>8.3f} {r['extract'] / r['insert']:>8.2f} {tot:>8.3f} "
            f"{tot / r['insert']:>6.2f} {r['call']:>7.3f} {r['call'] / r['insert']:>6.2f} "
            f"{r['closest_pair']:>7.3f}"
        )
    print("Triangulation_3 write_to_file + read (min of 15): whole vs capped file")
    print(f"{'n':>8} {'plain':>8} {'capped':>8} {'saved':>8}")
    for n in sizes:
        r = bench_write(n)
        print(f"{n:>8} {r['plain']:>8.4f} {r['capped']:>8.4f} {r['plain'] - r['capped']:>8.4f}")
    print("2D Delaunay (medians of 3)")
    print(f"{'n':>8} {'insert':>8} {'extract':>8} {'ext/ins':>8}")
    for n in sizes:
        r = bench_2d(n)
        print(f"{n:>8} {r['insert']:>8.3f} {r['extract']:>8.3f} {r['extract'] / r['insert']:>8.2f}")
    print(
        "columns: Point_3 = building the CGAL point list; extract = write_to_file + parse "
        "+ exact row match; call = the whole delaunay_tetrahedra(xyz); c.pair = exact "
        "closest pair"
    )


if __name__ == "__main__":
    main(sys.argv[1:])
