"""Tiled certificate at scale: a perturbed grid and all its cells, certified by
:func:`exactquads.tiled_certificate.certify_tiled` in a process pool, with the
peak memory of the caller's process and of the largest worker.

    PYTHONPATH=$PWD python benchmarks/bench_tiled_certificate.py --points 10000000 --workers 2
    PYTHONPATH=$PWD python benchmarks/bench_tiled_certificate.py --points 1000000 --compare

``--compare`` also runs :func:`exactquads.certify` in one process (same report).
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

import numpy as np

from exactquads.certificate import certify
from exactquads.tiled_certificate import TILE_POINTS, certify_tiled


def perturbed_grid(side: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """side x side points, each moved by at most 3 units from the grid of spacing
    16, and every cell of the grid as a quad (a full quadrangulation: the cells
    stay strictly convex and empty under such moves).  Built column by column,
    so the peak is the two arrays."""
    rng = np.random.default_rng(seed)
    n = side * side
    xy = rng.integers(-3, 4, size=(n, 2))
    xy[:, 0] += np.repeat(np.arange(side) * 16, side)
    xy[:, 1] += np.tile(np.arange(side) * 16, side)
    corner = (np.arange(side - 1)[:, None] * side + np.arange(side - 1)).ravel()
    quads = np.empty((len(corner), 4), dtype=np.int64)
    for c, step in enumerate((0, side, side + 1, 1)):
        quads[:, c] = corner + step
    return xy, quads


def peak_gib() -> float:
    """This process's peak resident memory, GiB (Linux VmHWM: unlike ru_maxrss,
    it does not count what a process started by fork and exec held before exec)."""
    with open("/proc/self/status") as fh:
        kib = next(int(line.split()[1]) for line in fh if line.startswith("VmHWM:"))
    return kib / 2**20


def worker_peak(_: int) -> float:
    time.sleep(0.5)  # so that each worker takes one of these tasks
    return peak_gib()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1_000_000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--tile-size", type=int, default=TILE_POINTS)
    parser.add_argument("--compare", action="store_true")
    args = parser.parse_args()
    side = int(round(args.points**0.5))
    xy, quads = perturbed_grid(side)
    print(
        f"{side * side:,} points, {len(quads):,} quads (all cells), tiles of "
        f"{args.tile_size:,}; input built, peak {peak_gib():.2f} GiB"
    )
    clock = time.perf_counter()
    # spawned workers: a forked one would count the caller's pages as its own
    with ProcessPoolExecutor(args.workers, mp_context=get_context("spawn")) as pool:
        report = certify_tiled(xy, quads, tile_size=args.tile_size, executor=pool)
        tiled = time.perf_counter() - clock
        workers = max(pool.map(worker_peak, range(args.workers)))
    print(
        f"tiled ({args.workers} workers): {tiled:.1f} s, valid {report.valid}, rate "
        f"{report.rate:.4f} %, peak caller {peak_gib():.2f} GiB, largest worker {workers:.2f} GiB"
    )
    if args.compare:
        clock = time.perf_counter()
        whole = certify(xy, quads)
        print(
            f"certify (one process): {time.perf_counter() - clock:.1f} s, same report "
            f"{whole == report}, peak caller {peak_gib():.2f} GiB"
        )


if __name__ == "__main__":
    main()
