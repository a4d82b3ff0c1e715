"""Benchmark: how far QUADs is from the true optimum, on small sets.

The true optimum is an exact maximum independent set over *every* valid quad
(:func:`exactquads.quads.allquads.all_valid_quads`), so no candidate source can do
better; it is started from the best of the other answers, so an unproven
"optimum" is still at least as large as each of them.  Those graphs are far
denser than the liftings' (every quad overlaps most others), which is why the
sizes are small.  For each family at a small size and a few seeds, it prints the
optimum (and whether it was proven within the time limit), the counting
bound floor(q(n, h)), and what QUADs gets with the paper's method (greedy,
tetra candidates) and with the exact solver over tetra + pairing candidates,
both with K liftings; and optimal Delaunay pairing.

Run: ``python3 benchmarks/bench_optimum.py [--seeds 5] [--iterations 100]
[--time-limit 30] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from exactquads import pair_triangles, quadrangulate
from exactquads.certificate import hull
from exactquads.geometry.points import as_point_set
from exactquads.geometry.predicates import canonical_rotation
from exactquads.mis import milp
from exactquads.paper import pointsets
from exactquads.quads.allquads import all_valid_quads
from exactquads.quads.graph import diagonal_cliques, intersection_graph
from exactquads.quads.metrics import quad_count_bound

#: (family, n) pairs: small enough for all valid quads and a proof.
SETS = (
    ("Random", 24),
    ("Blocks", 24),
    ("BlocksFilled", 24),
    ("Graph", 24),
    ("Extreme", 25),
    ("DoubleCircle", 16),
    ("Cross", 24),
    ("curves", 24),
    ("grid", 25),
    ("cocircular", 20),
)


def _rows_of(ps, quads: np.ndarray, found) -> np.ndarray:
    """Rows of `quads` (all valid quads) holding the quads of a result `found`."""
    position = {tuple(row): k for k, row in enumerate(quads.tolist())}
    rows = canonical_rotation(ps.inverse[found.quads]) if len(found.quads) else []
    return np.array([position[tuple(row)] for row in np.asarray(rows).tolist()], dtype=np.int64)


def optimum(points, time_limit: float, starts) -> dict:
    """Exact MIS over all valid quads, started from the best of `starts` (results),
    with the counting bound as its ceiling."""
    ps = as_point_set(points)
    vertices, boundary = hull(ps)
    ceiling = quad_count_bound(ps.n, len(boundary), collinear=len(vertices) < 3)
    clock = time.perf_counter()
    quads = all_valid_quads(ps)
    graph = intersection_graph(ps, quads)
    start = max((_rows_of(ps, quads, found) for found in starts), key=len)
    result = milp(
        graph,
        cliques=diagonal_cliques(ps, quads, graph),
        time_limit=time_limit,
        upper_bound=ceiling,
        start=start,
    )
    return {
        "valid_quads": len(quads),
        "edges": graph.m,
        "optimum": result.size,
        "status": result.status,
        "bound": result.bound,
        "ceiling": ceiling,
        "seconds": time.perf_counter() - clock,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--time-limit", type=float, default=30.0)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    rows = []
    header = (
        f"{'family':>12} {'n':>3} {'seed':>4} {'quads':>6} {'ceil':>4} {'opt':>4} "
        f"{'status':>8} {'greedy':>6} {'exact':>5} {'pair':>4} {'opt s':>6}"
    )
    print(header)
    for name, n in SETS:
        for seed in range(args.seeds):
            points = pointsets.FAMILIES[name].generate(n, seed=seed)
            greedy = quadrangulate(points, iterations=args.iterations, seed=seed)
            exact_both = quadrangulate(
                points,
                iterations=args.iterations,
                seed=seed,
                mis="exact",
                candidates="both",
                time_limit=args.time_limit,
            )
            pairing = pair_triangles(points)
            best = optimum(points, args.time_limit, (greedy, exact_both, pairing))
            row = {
                "family": name,
                "n": n,
                "seed": seed,
                **best,
                "greedy": len(greedy.quads),
                "exact_both": len(exact_both.quads),
                "exact_both_status": exact_both.stats["mis_status"],
                "pairing": len(pairing.quads),
            }
            rows.append(row)
            print(
                f"{name:>12} {n:>3} {seed:>4} {row['valid_quads']:>6} {row['ceiling']:>4} "
                f"{row['optimum']:>4} {row['status']:>8} {row['greedy']:>6} "
                f"{row['exact_both']:>5} {row['pairing']:>4} {row['seconds']:>6.1f}",
                flush=True,
            )
    proven = [r for r in rows if r["status"] == "optimal"]
    print(f"\noptimum proven on {len(proven)} of {len(rows)} sets")
    for key in ("greedy", "exact_both", "pairing"):
        gaps = np.array([r["optimum"] - r[key] for r in proven])
        reached = int((gaps == 0).sum())
        mean = gaps.mean() if len(gaps) else float("nan")
        print(f"{key:>10}: reaches the optimum on {reached} of {len(proven)}, mean gap {mean:.2f}")
    if args.json:
        with open(args.json, "w") as out:
            json.dump(rows, out, indent=1)


if __name__ == "__main__":
    main()
