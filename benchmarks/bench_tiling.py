"""Benchmark: tiled vs untiled QUADs (greedy), rate, wall, peak memory, growth.

Each run is a fresh subprocess (so ``resource.getrusage`` peaks are one run's):
uniform integer points in [0, 2**24)^2, K liftings, ``quadrangulate(...,
tile_size=0)`` (untiled) or :func:`exactquads.tiling.tiled_quadrangulate`
(serial, or ``--workers N`` processes). Reported per run: quads, rate, wall
seconds, peak RSS of the main process and of the largest worker, bytes and
seconds per point, tiles, per-tile medians (seen points, seconds, quads) and
the quads the seam windows gained.
Then the growth exponents a of wall ~ n^a and peak ~ n^a per mode (least
squares on log-log). Every run's result is certified again, timed alone.
``--files`` runs tiled on point files (e.g. CG:SHOP instances).
``--certify-grid SIDE`` times ``certify`` alone on the SIDE x SIDE grid and
its (SIDE - 1)^2 unit squares (10^6 points at SIDE = 1000), without QUADs.

Run: ``python benchmarks/bench_tiling.py [--sizes 10000 100000] [--modes
untiled tiled] [--iterations 100] [--tile-size 10000] [--workers 1]
[--files F ...] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _points(source: str, seed: int):
    if source.isdigit():
        return np.random.default_rng(seed).integers(0, 2**24, size=(int(source), 2))
    from exactquads.geometry.points import load_points

    return load_points(source)


def _cpu_seconds() -> float:
    """User + system CPU seconds of this process and its finished children."""
    own, kids = (
        resource.getrusage(who) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
    )
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def measure(source: str, mode: str, iterations: int, tile_size: int, workers: int) -> dict:
    """One run, in this process."""
    from concurrent.futures import ProcessPoolExecutor

    from exactquads import certify, quadrangulate
    from exactquads.tiling import tiled_quadrangulate

    points = _points(source, seed=1)
    wall, cpu = time.perf_counter(), _cpu_seconds()
    pool = ProcessPoolExecutor(workers) if workers > 1 else None
    try:
        if mode == "untiled":
            result = quadrangulate(points, iterations=iterations, seed=1, tile_size=0)
        else:
            result = tiled_quadrangulate(
                points, iterations=iterations, seed=1, tile_size=tile_size, executor=pool
            )
    finally:
        if pool is not None:
            pool.shutdown()
    wall, cpu = time.perf_counter() - wall, _cpu_seconds() - cpu
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
    clock = time.perf_counter()
    valid = certify(result.points, result.quads).valid
    certify_seconds = time.perf_counter() - clock
    n = result.n
    row = {
        "source": source,
        "mode": mode,
        "n": n,
        "iterations": iterations,
        "workers": workers,
        "quads": len(result.quads),
        "rate": result.rate,
        "wall_s": wall,
        "cpu_s": cpu,
        "peak_bytes": peak,
        "peak_children_bytes": children,
        "peak_max_bytes": max(peak, children),
        "bytes_per_point": max(peak, children) / n,
        "seconds_per_point": wall / n,
        "certified": valid,
        "certify_s": certify_seconds,
        "timings": result.stats["timings"],
    }
    tiles = result.stats.get("per_tile")
    if tiles:
        row["tiles"] = len(tiles)
        row["classes"] = result.stats["classes"]
        row["tile_size"] = tile_size
        for key in ("seen", "seconds", "chosen", "fixed", "edges"):
            row[f"tile_median_{key}"] = float(np.median([t[key] for t in tiles]))
        row["tile_max_seconds"] = max(t["seconds"] for t in tiles)
        row["seams"] = result.stats["seams"]  # windows, solved, released, gained
    return row


def certify_grid(side: int) -> dict:
    """Seconds of ``certify`` on a side x side grid with all its unit squares."""
    from exactquads import certify

    x, y = np.divmod(np.arange(side * side, dtype=np.int64), side)
    points = np.stack([x, y], axis=1)
    corner = (x * side + y).reshape(side, side)[:-1, :-1].ravel()
    quads = np.stack([corner, corner + side, corner + side + 1, corner + 1], axis=1)
    clock, cpu = time.perf_counter(), time.process_time()
    report = certify(points, quads)
    seconds, cpu = time.perf_counter() - clock, time.process_time() - cpu
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return {
        "points": len(points),
        "quads": len(quads),
        "valid": report.valid,
        "certify_s": seconds,
        "certify_cpu_s": cpu,
        "peak_bytes": peak,
    }


def _exponent(rows: list[dict], key: str) -> float | None:
    if len(rows) < 2:
        return None
    x = np.log([r["n"] for r in rows])
    y = np.log([r[key] for r in rows])
    return float(np.polyfit(x, y, 1)[0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="*", type=int, default=[10_000, 100_000])
    parser.add_argument("--files", nargs="*", default=[])
    parser.add_argument("--modes", nargs="+", default=["untiled", "tiled"])
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--tile-size", type=int, default=10_000)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--certify-grid", type=int, default=0)
    parser.add_argument("--json")
    parser.add_argument("--one", nargs=2, metavar=("SOURCE", "MODE"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        row = measure(args.one[0], args.one[1], args.iterations, args.tile_size, args.workers)
        print(json.dumps(row))
        return
    if args.certify_grid:
        print(json.dumps(certify_grid(args.certify_grid)), flush=True)
    runs = [(str(n), mode) for n in args.sizes for mode in args.modes]
    runs += [(f, "tiled") for f in args.files]
    rows = []
    for source, mode in runs:
        command = [sys.executable, __file__, "--one", source, mode]
        command += ["--iterations", str(args.iterations), "--tile-size", str(args.tile_size)]
        command += ["--workers", str(args.workers)]
        out = subprocess.run(command, check=True, capture_output=True, text=True, cwd=ROOT)
        row = json.loads(out.stdout.strip().splitlines()[-1])
        rows.append(row)
        name = Path(source).name
        print(
            f"{name:>24} {mode:>8} n={row['n']:>8} quads={row['quads']:>8} "
            f"rate={row['rate']:.3f} wall={row['wall_s']:8.1f}s cpu={row['cpu_s']:8.1f}s "
            f"peak={max(row['peak_bytes'], row['peak_children_bytes']) / 2**30:6.2f}GiB "
            f"{row['bytes_per_point'] / 1e3:6.1f}kB/pt {row['seconds_per_point'] * 1e3:6.3f}ms/pt "
            f"tiles={row.get('tiles', '-')} "
            f"seam_gain={row.get('seams', {}).get('gained', '-')} certified={row['certified']} "
            f"certify={row['certify_s']:.1f}s",
            flush=True,
        )
    for mode in args.modes:
        chosen = [r for r in rows if r["mode"] == mode and r["source"].isdigit()]
        wall, peak = _exponent(chosen, "wall_s"), _exponent(chosen, "peak_max_bytes")
        if wall is not None:
            print(f"{mode}: wall ~ n^{wall:.2f}, peak memory ~ n^{peak:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
