"""Benchmark: how the Random line of Table 1 depends on the region the points fill.

The paper says only "a uniformly distributed point set" for Table 1 (and "uniformly
at random in a rectangle" for Fig. 6).  The rate q(n, h) = n - h/2 - 1 depends on
the hull size h, and the losses sit near the hull, so the region's shape moves
both of the paper's Random columns.  For 700 distinct integer points uniform in a
square (``pointsets.random_uniform``, our Random), a 2:1 rectangle and a disk,
this prints the mean over ``--sets`` sets of QUADs with the paper's method
(greedy MIS, tetra candidates, K liftings, median rate of ``--runs`` seeds, as
``exactquads table1``), of optimal Delaunay pairing, and of h, beside the paper's
97.08 and 95.91.

Run: ``python3 benchmarks/bench_random_shape.py [--sets 10] [--runs 5]
[--iterations 100] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import json
import statistics

import numpy as np

from exactquads import pair_triangles, quadrangulate
from exactquads.paper import pointsets

SIDE = pointsets.SPAN
PAPER = {"quads": 97.08, "pairing": 95.91}


def _rectangle(rng: np.random.Generator, k: int) -> np.ndarray:
    return np.column_stack([rng.integers(0, SIDE, size=k), rng.integers(0, SIDE // 2, size=k)])


def _disk(rng: np.random.Generator, k: int) -> np.ndarray:
    radius = np.sqrt(rng.random(k)) * (SIDE / 2)
    angle = rng.random(k) * (2 * np.pi)
    centre = SIDE / 2
    return np.column_stack(
        [centre + radius * np.cos(angle), centre + radius * np.sin(angle)]
    ).astype(np.int64)


SHAPES = {"square": None, "rectangle 2:1": _rectangle, "disk": _disk}


def distinct_points(shape: str, n: int, seed: int) -> np.ndarray:
    """The first n distinct points drawn from `shape` (draw order kept); the
    square is ``pointsets.random_uniform``, so its row is Table 1's Random."""
    if shape == "square":
        return pointsets.random_uniform(n, seed=seed)
    rng = np.random.default_rng(seed)
    drawn = np.empty((0, 2), dtype=np.int64)
    while True:
        drawn = np.concatenate([drawn, SHAPES[shape](rng, n)])
        _, first = np.unique(drawn, axis=0, return_index=True)
        if len(first) >= n:
            return drawn[np.sort(first)[:n]]


def measure(shape: str, *, n: int, sets: int, runs: int, iterations: int) -> dict:
    """Mean over `sets` point sets of the median QUADs rate, pairing's rate and h."""
    quads, pairing, hull = [], [], []
    for s in range(sets):
        points = distinct_points(shape, n, seed=s)
        results = [
            quadrangulate(points, iterations=iterations, seed=1000 * s + r) for r in range(runs)
        ]
        quads.append(statistics.median(result.rate for result in results))
        paired = pair_triangles(points)
        pairing.append(paired.rate)
        hull.append(paired.h)
    return {
        "shape": shape,
        "quads": statistics.fmean(quads),
        "pairing": statistics.fmean(pairing),
        "h": statistics.fmean(hull),
        "quads_sem": statistics.stdev(quads) / sets**0.5 if sets > 1 else None,
        "pairing_sem": statistics.stdev(pairing) / sets**0.5 if sets > 1 else None,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=700)
    parser.add_argument("--sets", type=int, default=10)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--json", help="also write the rows to this JSON file")
    args = parser.parse_args()
    rows = []
    print(f"n = {args.n}, {args.sets} sets, median of {args.runs} runs, K = {args.iterations}")
    print("| region | QUADs greedy/tetra | pairing | QUADs - pairing | mean h |")
    print("|---|---|---|---|---|")
    for shape in SHAPES:
        row = measure(shape, n=args.n, sets=args.sets, runs=args.runs, iterations=args.iterations)
        rows.append(row)
        print(
            f"| {shape} | {row['quads']:.2f} | {row['pairing']:.2f} | "
            f"{row['quads'] - row['pairing']:.2f} | {row['h']:.1f} |",
            flush=True,
        )
    gap = PAPER["quads"] - PAPER["pairing"]
    print(f"| paper | {PAPER['quads']:.2f} | {PAPER['pairing']:.2f} | {gap:.2f} | |")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
