"""Benchmark: QUADs end to end, per stage, against CGAL insertion time in the same run.

For each n (uniform integer points, K liftings, greedy MIS, tetra candidates) a
fresh subprocess runs :func:`exactquads.quadrangulate` and reports its wall and
CPU seconds, the seconds per stage (``stats["timings"]``), its peak resident
memory (``resource.getrusage``, so one size per process) and, in the same
process, the CGAL insertion time alone: ``cgal._delaunay_3`` (bulk insert,
no extraction) on lifted copies of the same points, timed on
``--insert-samples`` liftings and scaled to K.  Then the ratio total /
insertion (target at n = 1e4, K = 100: at most 4) and the growth
exponent a of total time ~ n^a, least squares on log-log over the sizes
(target a <= 1.15 over 1e3 ... 1e5).

``--workers N`` (N > 1) passes ``executor=ProcessPoolExecutor(N)`` to
``quadrangulate`` (the liftings and validity chunks run in N processes; the
output is identical); the peak memory is then the main process's, and
``peak_children_rss_bytes`` the largest worker's.  The CGAL insertion time is
always measured serially, in the main process.

Run: ``python3 benchmarks/bench_pipeline.py [--sizes 1000 10000 100000]
[--iterations 100] [--insert-samples 10] [--workers 2] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def measure(n: int, iterations: int, seed: int, samples: int, workers: int = 1) -> dict:
    """One size, in this process: the pipeline, then CGAL insertion alone."""
    from concurrent.futures import ProcessPoolExecutor

    from exactquads import quadrangulate
    from exactquads.geometry.points import as_point_set
    from exactquads.quads import cgal, closest_pair, lifting

    points = np.random.default_rng(seed).integers(0, 2**24, size=(n, 2))
    wall, cpu = time.perf_counter(), time.process_time()
    if workers > 1:
        with ProcessPoolExecutor(workers) as executor:
            result = quadrangulate(points, iterations=iterations, seed=seed, executor=executor)
    else:
        result = quadrangulate(points, iterations=iterations, seed=seed)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux: kB
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024

    ps = as_point_set(points)
    c = closest_pair.closest_pair_distance(ps.ints)
    rng = np.random.default_rng(seed + 1)
    samples = max(1, min(samples, iterations))
    insert = []
    for _ in range(samples):
        xyz = np.column_stack([ps.floats, lifting.random_heights(ps.n, c, rng)])
        clock = time.perf_counter()
        cgal._delaunay_3(xyz)
        insert.append(time.perf_counter() - clock)
    insertion = float(np.mean(insert)) * iterations
    return {
        "n": n,
        "iterations": iterations,
        "seconds": wall,
        "cpu_seconds": cpu,
        "peak_rss_bytes": peak,
        "peak_children_rss_bytes": children,
        "workers": workers,
        "stages": result.stats["timings"],
        "insertion_seconds": insertion,
        "ratio": wall / insertion,
        "valid_quads": result.stats["valid_quads"],
        "graph_edges": result.stats["graph_edges"],
        "quads": len(result.quads),
        "rate": result.rate,
    }


def growth_exponent(rows: list[dict]) -> float | None:
    """Least-squares slope of log(seconds) against log(n)."""
    if len({r["n"] for r in rows}) < 2:
        return None
    x = np.log([r["n"] for r in rows])
    y = np.log([r["seconds"] for r in rows])
    return float(np.polyfit(x, y, 1)[0])


def run_child(n: int, args: argparse.Namespace) -> dict:
    command = [
        sys.executable,
        __file__,
        "--child",
        str(n),
        "--iterations",
        str(args.iterations),
        "--seed",
        str(args.seed),
        "--insert-samples",
        str(args.insert_samples),
        "--workers",
        str(args.workers),
    ]
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run(command, env=env, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def report(rows: list[dict]) -> str:
    stages = sorted(
        {s for r in rows for s in r["stages"]}, key=lambda s: -rows[-1]["stages"].get(s, 0)
    )
    lines = [
        "| n | K | workers | total s | CPU s | CGAL insert s | total/insert | peak GiB "
        "| valid quads | edges | quads | rate % |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['n']} | {r['iterations']} | {r.get('workers', 1)} | {r['seconds']:.1f} | "
            f"{r['cpu_seconds']:.1f} | "
            f"{r['insertion_seconds']:.1f} | {r['ratio']:.2f} | "
            f"{r['peak_rss_bytes'] / 2**30:.2f} | "
            f"{r['valid_quads']} | {r['graph_edges']} | {r['quads']} | {r['rate']:.2f} |"
        )
    lines += ["", "| n | " + " | ".join(stages) + " |", "|---:|" + "---:|" * len(stages)]
    for r in rows:
        cells = " | ".join(f"{r['stages'].get(s, 0.0):.2f}" for s in stages)
        lines.append(f"| {r['n']} | {cells} |")
    a = growth_exponent(rows)
    if a is not None:
        lines += ["", f"growth exponent a (total ~ n^a, least squares): {a:.3f} (target <= 1.15)"]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000, 100_000])
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--insert-samples", type=int, default=10)
    parser.add_argument("--workers", type=int, default=1, help="processes for the liftings")
    parser.add_argument("--json", metavar="FILE", help="also write the rows as JSON")
    parser.add_argument("--child", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        row = measure(args.child, args.iterations, args.seed, args.insert_samples, args.workers)
        print(json.dumps(row))
        return
    rows = []
    for n in args.sizes:
        rows.append(run_child(n, args))
        print(f"n = {n}: {rows[-1]['seconds']:.1f} s", file=sys.stderr, flush=True)
    print(report(rows))
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
