"""The stage profile of QUADs against CGAL's insertion, measured in one run.

Part 1, per lifting (in this process, serial): for each size, ``--liftings``
liftings of uniform integer points, each stage timed on its own with the
library's functions: building CGAL's points, CGAL's bulk insertion (the
floor), the read-back (write, parse, exact row match; capped as in the
command's processes, and uncapped as in a library caller's), projection and
classification; then one whole ``quadrangulate`` run with as many liftings,
serial and with ``--workers`` processes, whose ``stats.timings`` give the
other stages (heights, dedup, validity, graph, MIS, certificate).  Every
stage is printed as a ratio to the insertion of the same liftings.

Part 2, whole processes (``--whole N``; the targets of issue 26): N points,
100 liftings, timed as fresh processes in rounds, alternating, in one run:
CGAL's 100 serial insertions alone (the floor), the command with
``--workers 2`` and ``--workers 1``, and a library call (``quadrangulate``
with ``executor=ProcessPoolExecutor(2)``, the caller's process unchanged).
Prints the minimum over ``--rounds`` of each, and the ratios.

Run pinned and say so (the machine is shared)::

    PYTHONPATH=$PWD taskset -c 0,1 python benchmarks/bench_profile.py \
        --sizes 10000 100000 1000000 --liftings 20 5 2 --whole 10000
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from exactquads import quadrangulate
from exactquads.geometry.image import float_image
from exactquads.geometry.points import as_point_set
from exactquads.quads import capped_writes, cgal, closest_pair, lifting
from exactquads.quads.classification import classify
from exactquads.quads.projection import project
from exactquads.quads.vertex_rows import RowIndex

FLOOR = """
import sys, time
import numpy as np
from exactquads.geometry.points import as_point_set
from exactquads.quads import cgal, closest_pair, lifting
ps = as_point_set(np.loadtxt(sys.argv[1], dtype=np.int64))
c = closest_pair.closest_pair_distance(ps.ints)
rng = np.random.default_rng(1)
point = cgal._point_constructor(3)
from CGAL.CGAL_Triangulation_3 import Delaunay_triangulation_3
seconds = 0.0
for _ in range(int(sys.argv[2])):
    xyz = np.column_stack([ps.floats, lifting.random_heights(ps.n, c, rng)])
    points = list(map(point, *xyz.T.tolist()))
    clock = time.perf_counter()
    Delaunay_triangulation_3().insert(points)
    seconds += time.perf_counter() - clock
print(seconds)
"""

LIBRARY = """
import sys
from concurrent.futures import ProcessPoolExecutor
import numpy as np
from exactquads import quadrangulate
points = np.loadtxt(sys.argv[1], dtype=np.int64)
with ProcessPoolExecutor(int(sys.argv[3])) as pool:
    result = quadrangulate(points, iterations=int(sys.argv[2]), seed=1, executor=pool)
np.savetxt(sys.argv[4], result.quads, fmt="%d")
"""


def uniform(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 2**24, size=(n, 2))


def lifting_stages(n: int, liftings: int) -> dict[str, float]:
    """Seconds of each per-lifting stage, summed over `liftings` liftings."""
    ps = as_point_set(uniform(n))
    xy = float_image(ps).coordinates
    c = closest_pair.closest_pair_distance(ps.ints)
    index = RowIndex(xy)
    point = cgal._point_constructor(3)
    rng = np.random.default_rng(1)
    from CGAL.CGAL_Triangulation_3 import Delaunay_triangulation_3

    seconds = dict.fromkeys(
        (
            "points",
            "insertion",
            "read-back capped",
            "read-back pipe",
            "read-back plain file",
            "classification",
            "projection",
        ),
        0.0,
    )
    for _ in range(liftings):
        xyz = np.column_stack([xy, lifting.random_heights(ps.n, c, rng)])
        clock = time.perf_counter()
        points = list(map(point, *xyz.T.tolist()))
        built = time.perf_counter()
        tri = Delaunay_triangulation_3()
        tri.insert(points)
        inserted = time.perf_counter()
        previous = capped_writes.allow_capped_writes(True)
        try:
            tetrahedra = cgal._tetrahedra_of(tri, xyz, index)
        finally:
            capped_writes.allow_capped_writes(previous)
        capped = time.perf_counter()
        piped = cgal._tetrahedra_of(tri, xyz, index)  # a library caller's: the pipe
        fifo_route = time.perf_counter()
        cgal.read_prefix, saved = (lambda *args: None), cgal.read_prefix  # the plain file
        try:
            plain = cgal._tetrahedra_of(tri, xyz, index)
        finally:
            cgal.read_prefix = saved
        uncapped = time.perf_counter()
        assert np.array_equal(piped, tetrahedra) and np.array_equal(plain, tetrahedra)
        classify(ps, np.ascontiguousarray(tetrahedra.T))
        classified = time.perf_counter()
        project(ps, tetrahedra)  # classifies again: its own part is the difference
        projected = time.perf_counter()
        del tri, points
        for name, value in zip(
            seconds,
            (
                built - clock,
                inserted - built,
                capped - inserted,
                fifo_route - capped,
                uncapped - fifo_route,
                classified - uncapped,
                projected - classified - (classified - uncapped),
            ),
            strict=True,
        ):
            seconds[name] += value
    return seconds


def run_stages(n: int, liftings: int, workers: int) -> dict[str, float]:
    """``stats.timings`` of one whole run (tiled above 50,000 points) and its wall time."""
    points = uniform(n)
    clock = time.perf_counter()
    if workers > 1:
        with ProcessPoolExecutor(workers, initializer=capped_writes.allow_capped_writes) as pool:
            result = quadrangulate(points, iterations=liftings, seed=1, executor=pool)
    else:
        result = quadrangulate(points, iterations=liftings, seed=1)
    timings = dict(result.stats.timings or {})
    timings["whole run (wall)"] = time.perf_counter() - clock
    return timings


def profile(sizes: list[int], liftings: list[int], workers: int) -> None:
    print("Part 1: per stage, as a multiple of CGAL's insertion of the same liftings")
    for n, k in zip(sizes, liftings, strict=True):
        stages = lifting_stages(n, k)
        floor = stages["insertion"]
        print(f"\nn = {n:,}, {k} liftings: CGAL insertion {floor:.2f} s = 1.00")
        for name, value in stages.items():
            print(f"  {name:<28} {value:8.2f} s  {value / floor:6.2f}x")
        for label, count in (("serial", 1), (f"{workers} workers", workers)):
            timings = run_stages(n, k, count)
            print(
                f"  whole quadrangulate, {label} (stats.timings; per-lifting stages are CPU sums):"
            )
            for name, value in timings.items():
                print(f"    {name:<26} {value:8.2f} s  {value / floor:6.2f}x")


def whole_processes(n: int, iterations: int, rounds: int) -> None:
    print(
        f"\nPart 2: whole processes, {n:,} uniform points x {iterations} liftings, min of {rounds}"
    )
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    with tempfile.TemporaryDirectory() as tmp:
        source = Path(tmp) / "points.txt"
        np.savetxt(source, uniform(n), fmt="%d")
        out = str(Path(tmp) / "quads.txt")
        command = [sys.executable, "-m", "exactquads", "quadrangulate", str(source), "-q"]
        command += ["--iterations", str(iterations), "--seed", "1", "-o", out]
        runs = {
            "CGAL's serial insertions": [sys.executable, "-c", FLOOR, str(source), str(iterations)],
            "command, 2 workers": [*command, "--workers", "2"],
            "command, --workers 1": [*command, "--workers", "1"],
            "library, 2-process pool": [
                sys.executable,
                "-c",
                LIBRARY,
                str(source),
                str(iterations),
                "2",
                out,
            ],
        }
        best: dict[str, float] = {}
        floor = float("inf")
        for _ in range(rounds):
            for name, argv in runs.items():
                clock = time.perf_counter()
                done = subprocess.run(argv, env=env, check=True, capture_output=True, text=True)
                seconds = time.perf_counter() - clock
                if name.startswith("CGAL"):
                    floor = min(floor, float(done.stdout.split()[-1]))  # insertions only
                best[name] = min(best.get(name, seconds), seconds)
    print(f"  {'CGAL insertions alone':<28} {floor:7.2f} s  1.00x (the floor, in its process)")
    for name, seconds in best.items():
        print(f"  {name:<28} {seconds:7.2f} s  {seconds / floor:5.2f}x")
    library, command_2 = best["library, 2-process pool"], best["command, 2 workers"]
    print(f"  library call / command (2 workers): {library / command_2:.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[10_000, 100_000])
    parser.add_argument("--liftings", type=int, nargs="*", default=[20, 5])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--whole", type=int, default=0, help="points of part 2 (0: skip)")
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    if args.sizes:
        profile(args.sizes, args.liftings, args.workers)
    if args.whole:
        whole_processes(args.whole, args.iterations, args.rounds)


if __name__ == "__main__":
    main()
