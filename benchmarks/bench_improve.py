"""Benchmark: the improvement stage's rate against time, next to the default run.

For each point source (a count of uniform integer points in [0, 2**24)^2, or
a point file such as a CG:SHOP instance) it runs, each in a fresh subprocess
(so peaks are one run's): the default ``quadrangulate`` (greedy over the
tetrahedra's quads), then for each MODE ``quadrangulate(mis=MODE,
candidates=CANDIDATES, time_limit=FACTOR x the default's wall)``. Printed per
run: quads, rate, wall, limit, peak RSS of the process and of its largest
worker, and whether the answer was certified; for an improved run, its rate
after each class of windows (``stats.improve.trace``) against the seconds
since the call began (the rate-vs-time curve), and the gain over the default
in rate points. With ``--plot out.png`` the curves are drawn, one panel per
source, one curve per mode.

Run: ``python benchmarks/bench_improve.py 10000 [FILE ...] [--iterations 100]
[--mode local exact] [--candidates both] [--factor 3] [--workers 2]
[--json out.json] [--plot out.png]``.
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


def _points(source: str):
    if source.isdigit():
        return np.random.default_rng(1).integers(0, 2**24, size=(int(source), 2))
    from exactquads.geometry.points import load_points

    return load_points(source)


def measure(
    source: str, mis: str, candidates: str, iterations: int, workers: int, limit: float | None
) -> dict:
    """One run in this process: figures and, for an improved run, its curve."""
    from concurrent.futures import ProcessPoolExecutor

    from exactquads import quadrangulate

    points = _points(source)
    clock = time.perf_counter()
    pool = ProcessPoolExecutor(workers) if workers > 1 else None
    try:
        result = quadrangulate(
            points,
            iterations=iterations,
            seed=1,
            mis=mis,
            candidates=candidates,
            time_limit=limit,
            executor=pool,
        )
    finally:
        if pool is not None:
            pool.shutdown()
    wall = time.perf_counter() - clock
    improve = result.stats.improve
    row = {
        "source": source,
        "mis": mis,
        "candidates": candidates,
        "iterations": iterations,
        "n": result.n,
        "quads": len(result.quads),
        "rate": result.rate,
        "wall": wall,
        "time_limit": limit,
        "peak": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
        "worker_peak": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024,
        "certified": bool(result.certified and result.certificate().valid),
    }
    if improve is not None:
        q = float(result.q)
        stage_start = wall - improve.seconds - result.stats.timings.get("certify", 0.0)
        curve = [(stage_start, 100 * improve.start / q)]
        curve += [(stage_start + seconds, 100 * quads / q) for seconds, quads in improve.trace]
        row |= {"curve": curve, "improve": improve.to_json()}
    return row


def _run(source: str, mis: str, args: argparse.Namespace, limit: float | None) -> dict:
    """`measure` in a fresh subprocess (the default run: greedy over tetra)."""
    candidates = "tetra" if mis == "greedy" else args.candidates
    command = [sys.executable, __file__, "--one", source, mis, candidates, str(args.iterations)]
    command += [str(args.workers), "" if limit is None else str(limit)]
    done = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def _plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    improved = [r for r in rows if "curve" in r]  # runs that improved by windows
    sources = list(dict.fromkeys(r["source"] for r in improved))
    figure, axes = plt.subplots(1, len(sources), figsize=(6 * len(sources), 4.5), squeeze=False)
    for axis, source in zip(axes[0], sources, strict=True):
        runs = [r for r in improved if r["source"] == source]
        for row in runs:
            seconds, rates = zip(*row["curve"], strict=True)
            label = f"mis={row['mis']}, candidates={row['candidates']}"
            axis.plot(seconds, rates, "o-", ms=3, label=label)
        first = runs[0]
        axis.axhline(first["default_rate"], color="grey", ls="--", label="default (greedy)")
        wall = first["default_wall"]
        axis.axvline(wall, color="grey", ls=":", label="default's wall")
        axis.axvline(3 * wall, color="black", ls=":", lw=0.8, label="3 x default's wall")
        axis.axhline(98.7, color="red", ls="-.", lw=0.8, label="target 98.7 %")
        axis.set_title(f"{Path(source).name} (n = {first['n']:,}, {first['iterations']} liftings)")
        axis.set_xlabel("seconds since the call began")
        axis.set_ylabel("rate (%)")
        axis.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path, dpi=90)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sources", nargs="*", default=["10000"])
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--mode", nargs="+", default=["exact"], choices=["local", "exact"])
    parser.add_argument("--candidates", default="both", choices=["tetra", "pairing", "both"])
    parser.add_argument("--factor", type=float, default=3.0)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--json", type=Path)
    parser.add_argument("--plot", type=Path)
    parser.add_argument("--one", nargs=6, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        source, mis, candidates, iterations, workers, limit = args.one
        seconds = float(limit) if limit else None
        row = measure(source, mis, candidates, int(iterations), int(workers), seconds)
        print(json.dumps(row))
        return 0
    rows = []
    for source in args.sources:
        default = _run(source, "greedy", args, None)
        _say(default)
        rows.append(default)
        for mode in args.mode:
            improved = _run(source, mode, args, args.factor * default["wall"])
            improved |= {"default_rate": default["rate"], "default_wall": default["wall"]}
            improved["gain_points"] = improved["rate"] - default["rate"]
            _say(improved)
            curve = " ".join(f"{s:.0f}s:{r:.3f}" for s, r in improved.get("curve", []))
            print(f"  curve {curve}  gain={improved['gain_points']:+.3f} points", flush=True)
            rows.append(improved)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    if args.plot:
        _plot(rows, args.plot)
    return 0


def _say(row: dict) -> None:
    print(
        f"{Path(row['source']).name} mis={row['mis']} candidates={row['candidates']} "
        f"n={row['n']} quads={row['quads']} rate={row['rate']:.3f} wall={row['wall']:.1f}s "
        f"limit={row['time_limit']} peak={row['peak'] / 2**30:.2f}GiB "
        f"worker_peak={row['worker_peak'] / 2**30:.2f}GiB certified={row['certified']}",
        flush=True,
    )


if __name__ == "__main__":
    sys.exit(main())
