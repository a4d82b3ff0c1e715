"""Cost per orient2d: vectorised exact routes vs a plain Python-int loop.

Run ``python benchmarks/bench_predicates.py [--triples N]``.  For each of the
three arithmetic routes (normalised coordinates < 2**30: int64; < 2**53:
float64 + Shewchuk filter; beyond: Python-int object arrays) it times
orient2d on N random triples and the same triples in a Python-int loop, and
prints ns per triple and the ratio from one run.  It then checks that the
vectorised answers equal the loop's on adversarial sets (Kettner et al.'s
near-collinear grids, points on y = x (1 + 2**-50), cocircular and collinear
lattice points), and times the points parser on a 1e5-line text file.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # run from a checkout without installing

from exactquads.geometry.points import as_point_set, read_table  # noqa: E402
from exactquads.geometry.predicates import orient2d  # noqa: E402


def loop_orient(ints: list[tuple[int, int]], a, b, c) -> list[int]:
    """The plain Python-int loop every vectorised route is measured against."""
    out = []
    for i, j, k in zip(a, b, c, strict=True):
        ax, ay = ints[i]
        bx, by = ints[j]
        cx, cy = ints[k]
        det = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        out.append((det > 0) - (det < 0))
    return out


def random_set(rng: np.random.Generator, bits: int, n: int) -> list[tuple[int, int]]:
    """n random points with coordinates below 2**bits, spanning that range."""
    words = (bits + 61) // 62
    values = rng.integers(0, 2**62, size=(n, 2, words), dtype=np.int64).tolist()
    points = [
        tuple(sum(w << (62 * k) for k, w in enumerate(v)) % 2**bits for v in p) for p in values
    ]
    return [(0, 0), (2**bits - 1, 1), *points]


def time_route(name: str, bits: int, triples: int, rng: np.random.Generator) -> None:
    ps = as_point_set(random_set(rng, bits, 100_000))
    route = 1 if ps.int64_safe else 2 if ps.float_exact else 3
    a, b, c = rng.integers(0, ps.n, size=(3, triples))
    start = time.perf_counter()
    fast = orient2d(ps, a, b, c)
    vector = time.perf_counter() - start
    ints = ps.exact_ints()
    la, lb, lc = a.tolist(), b.tolist(), c.tolist()
    start = time.perf_counter()
    slow = loop_orient(ints, la, lb, lc)
    loop = time.perf_counter() - start
    assert fast.tolist() == slow, f"{name}: vectorised and loop disagree"
    print(
        f"route {route} {name:<22} vectorised {vector / triples * 1e9:7.1f} ns"
        f"   Python-int loop {loop / triples * 1e9:7.1f} ns   ratio {loop / vector:6.1f}x"
    )


def adversarial_sets() -> dict[str, list]:
    u = 2.0**-53
    kettner = [(0.5 + i * u, 0.5 + j * u) for i in range(256) for j in range(256)]
    base = 2**48
    kettner_int = [(base + i, base + j) for i in range(128) for j in range(128)]
    line = [(0, 0)]
    for k in range(1, 2000):
        line += [(k * 2**50, k * (2**50 + 1)), (k * 2**50 + 1, k * (2**50 + 1))]
    circle = []
    r2 = 27625
    for x in range(-math.isqrt(r2), math.isqrt(r2) + 1):
        y = math.isqrt(r2 - x * x)
        if y * y == r2 - x * x:
            circle += [(x, y), (x, -y)]
    return {
        "Kettner float grid (route 3)": [*kettner, (12.0, 12.0), (24.0, 24.0)],
        "Kettner integer grid (route 2)": [*kettner_int, (3 * 2**51 + 7,) * 2, (2**53 - 3,) * 2],
        "y = x(1 + 2^-50) +- 1": line,
        "cocircular x2+y2=27625": circle,
        "collinear 2**40 steps": [(k * 2**40, 3 * k * 2**40 + 5) for k in range(3000)],
    }


def check_adversarial(rng: np.random.Generator) -> bool:
    good = True
    for name, points in adversarial_sets().items():
        ps = as_point_set(points)
        n = ps.n
        a = rng.integers(0, n, 200_000)
        b, c = rng.integers(0, n, 200_000), rng.integers(0, n, 200_000)
        if name.startswith("Kettner"):  # the grid against the two far points, exhaustively
            a = np.concatenate([np.arange(n - 2), a])
            b = np.concatenate([np.full(n - 2, n - 2), b])
            c = np.concatenate([np.full(n - 2, n - 1), c])
        fast = orient2d(ps, a, b, c).tolist()
        slow = loop_orient(ps.exact_ints(), a.tolist(), b.tolist(), c.tolist())
        wrong = sum(f != s for f, s in zip(fast, slow, strict=True))
        route = 1 if ps.int64_safe else 2 if ps.float_exact else 3
        zeros = slow.count(0)
        print(
            f"  {name:<32} route {route}  {len(a):>7} triples  {zeros:>6} collinear"
            f"  disagreements {wrong}"
        )
        good &= wrong == 0
    return good


def time_parser() -> None:
    # a file of the shape of the CG:SHOP uniform instances: 100,000 integer points
    rng = np.random.default_rng(1)
    values = rng.integers(0, 10**7, size=(100_000, 2))
    path = Path(tempfile.mkdtemp()) / "uniform.txt"
    path.write_text("# generated\n" + "\n".join(f"{x} {y}" for x, y in values) + "\n")
    start = time.perf_counter()
    ps = as_point_set(path)
    fast = time.perf_counter() - start
    start = time.perf_counter()
    rows = read_table(path, columns=2)
    slow_ps = as_point_set(rows)
    general = time.perf_counter() - start
    assert (slow_ps.ints == ps.ints).all()
    print(
        f"parser: {path.name} ({ps.n_input} points): as_point_set(path) {fast:.2f} s,"
        f" general exact path (read_table + as_point_set) {general:.2f} s"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--triples", type=int, default=1_000_000)
    parser.add_argument("--seed", type=int, default=2)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    print(f"orient2d on {args.triples:,} random triples of 100,000 points, one run:")
    time_route("int64 (< 2**30)", 29, args.triples, rng)
    time_route("float filter (< 2**53)", 52, args.triples, rng)
    time_route("Python ints (2**64)", 64, args.triples, rng)
    time_route("Python ints (2**200)", 200, args.triples, rng)
    print("exactness on adversarial sets (vectorised vs Python-int loop):")
    good = check_adversarial(rng)
    time_parser()
    return 0 if good else 1


if __name__ == "__main__":
    sys.exit(main())
