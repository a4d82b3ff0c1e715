"""Benchmark of exactquads.mis: greedy vs local search vs exact, side by side.

Run ``python benchmarks/bench_mis.py`` (``--quick`` for a short run; ``--no-big``,
``--no-quads``, ``--no-geometric`` skip groups; ``--quad-sizes 700,10000``). Prints one
table: graph, n, m, sizes of the three solvers, the exact status and bound, the gaps
of greedy and local search to the optimum (or to the bound when exact did not prove
it), and the times.

:func:`compare` takes any graph (CSR arrays, scipy.sparse, networkx) and optional
cliques, so quad graphs from the pipeline plug in unchanged.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from exactquads.mis import exact, greedy, local_search
from exactquads.mis._graph import to_csr_graph


def geometric_graph(n: int, degree: float, seed: int = 0) -> sp.csr_array:
    """Unit-square random geometric graph with expected mean degree ``degree``."""
    rng = np.random.default_rng(seed)
    points = rng.random((n, 2))
    radius = np.sqrt(degree / (np.pi * n))
    pairs = cKDTree(points).query_pairs(radius, output_type="ndarray")
    data = np.ones(len(pairs), dtype=np.int8)
    upper = sp.coo_array((data, (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    return sp.csr_array(upper + upper.T)


def random_graph(n: int, m: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """G(n, m)-like random graph (loops dropped, duplicates merged) as CSR arrays."""
    rng = np.random.default_rng(seed)
    rows, cols = rng.integers(0, n, m), rng.integers(0, n, m)
    keep = rows != cols
    csr = to_csr_graph(
        sp.coo_array((np.ones(keep.sum(), np.int8), (rows[keep], cols[keep])), shape=(n, n))
    )
    return csr.indptr, csr.indices


def compare(
    name: str,
    graph: Any,
    *,
    cliques: Any = None,
    local_seconds: float = 10.0,
    exact_seconds: float = 60.0,
    seed: int = 0,
) -> dict[str, Any]:
    """Run the three solvers on one graph and return one table row."""
    csr = to_csr_graph(graph)
    row: dict[str, Any] = {"graph": name, "n": csr.n, "m": csr.m}
    first = greedy(csr)
    row.update(greedy=first.size, greedy_s=first.seconds)
    improved = local_search(csr, start=first.vertices, time_limit=local_seconds, seed=seed)
    row.update(local=improved.size, local_s=improved.seconds)
    row["local_iters"] = improved.stats["iterations"]
    if exact_seconds > 0:
        solved = exact(csr, time_limit=exact_seconds, cliques=cliques, seed=seed)
        reference = solved.size if solved.status == "optimal" else solved.bound
        row.update(
            exact=solved.size,
            status=solved.status,
            bound=solved.bound,
            exact_s=solved.seconds,
            greedy_gap=reference - first.size,
            local_gap=reference - improved.size,
        )
    return row


def quad_graphs(sizes: list[int], iterations: int = 100) -> Iterator[tuple[str, Any, Any]]:
    """Quad graphs of uniform random integer points, if the pipeline is available."""
    try:
        from exactquads.candidates import candidate_quads
        from exactquads.graph import diagonal_cliques, intersection_graph
    except ImportError as error:  # the pipeline is built elsewhere; skip if absent
        print(f"(quad graphs skipped: {error})", file=sys.stderr)
        return
    for n in sizes:
        rng = np.random.default_rng(n)
        points = rng.integers(0, 2**20, size=(n, 2))
        found = candidate_quads(points, candidates="tetra", iterations=iterations, seed=n)
        graph = intersection_graph(points, found.quads)
        cliques = diagonal_cliques(points, found.quads, graph)
        yield f"quads uniform n={n}", graph, cliques


COLUMNS = [  # (key, header, width, format spec)
    ("graph", "graph", 24, ""),
    ("n", "n", 9, "d"),
    ("m", "m", 10, "d"),
    ("greedy", "greedy", 7, "d"),
    ("local", "local", 7, "d"),
    ("exact", "exact", 7, "d"),
    ("status", "status", 9, ""),
    ("bound", "bound", 7, "d"),
    ("greedy_gap", "g.gap", 6, "d"),
    ("local_gap", "l.gap", 6, "d"),
    ("greedy_s", "greedy_s", 8, ".2f"),
    ("local_s", "local_s", 7, ".1f"),
    ("local_iters", "l.iters", 8, "d"),
    ("exact_s", "exact_s", 7, ".1f"),
]


def print_row(row: dict[str, Any] | None) -> None:
    """Print the header (``row=None``) or one row of the table."""
    cells = []
    for key, header, width, spec in COLUMNS:
        align = "<" if key == "graph" else ">"
        if row is None:
            cells.append(format(header, f"{align}{width}"))
        elif row.get(key) is None:
            cells.append(format("-", f">{width}"))
        else:
            cells.append(format(row[key], f"{align}{width}{spec}"))
    print(" ".join(cells), flush=True)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short budgets, small graphs")
    parser.add_argument("--no-big", action="store_true", help="skip the 1.4e7-edge greedy")
    parser.add_argument("--no-quads", action="store_true", help="skip the quad graphs")
    parser.add_argument("--no-geometric", action="store_true", help="skip the small graphs")
    parser.add_argument(
        "--quad-sizes", default=None, help="comma-separated point counts (default 700,10000)"
    )
    args = parser.parse_args(argv)
    local_seconds, exact_seconds = (2.0, 20.0) if args.quick else (10.0, 60.0)

    print_row(None)
    cases: list[tuple[str, Any, Any, float]] = [
        ("geometric d=6", geometric_graph(2000, 6, seed=1), None, exact_seconds),
        ("geometric d=12", geometric_graph(1500, 12, seed=2), None, exact_seconds),
        ("geometric d=20", geometric_graph(5000, 20, seed=3), None, exact_seconds),
        ("geometric d=10 100k", geometric_graph(100_000, 10, seed=4), None, exact_seconds),
    ]
    if args.quick:
        cases = cases[:2]
    if args.no_geometric:
        cases = []
    for name, graph, cliques, seconds in cases:
        print_row(
            compare(
                name, graph, cliques=cliques, local_seconds=local_seconds, exact_seconds=seconds
            )
        )
    if not args.no_quads:
        sizes = [700] if args.quick else [700, 10_000]
        if args.quad_sizes:
            sizes = [int(float(size)) for size in args.quad_sizes.split(",")]
        for name, graph, cliques in quad_graphs(sizes):
            seconds = exact_seconds if graph.n < 20_000 else 5 * exact_seconds
            print_row(
                compare(
                    name, graph, cliques=cliques, local_seconds=local_seconds, exact_seconds=seconds
                )
            )
    if not args.no_big:
        for name, build in [
            ("random 1.4e6/1.4e7", lambda: random_graph(1_400_000, 14_000_000, seed=5)),
            ("geometric 1.4e6/1.4e7", lambda: geometric_graph(1_400_000, 20, seed=6)),
        ]:
            clock = time.perf_counter()
            graph = to_csr_graph(build())
            built = time.perf_counter() - clock
            row = compare(name, graph, local_seconds=local_seconds, exact_seconds=0)
            print_row(row)
            print(
                f"  ({name}: graph built and normalised in {built:.1f} s; greedy "
                f"{row['greedy_s']:.1f} s)",
                flush=True,
            )


if __name__ == "__main__":
    main()
