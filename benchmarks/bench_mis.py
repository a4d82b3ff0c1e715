"""Benchmark of exactquads.mis: greedy vs local search vs exact, side by side.

Run ``python benchmarks/bench_mis.py`` (``--quick`` for a short run; ``--no-big``,
``--no-quads``, ``--no-geometric`` skip groups; ``--quad-sizes 700,10000``). Prints one
table: graph, n, m, sizes of the three solvers, the exact status and bound, the gaps
of greedy and local search to the optimum (or to the bound when exact did not prove
it), and the times.

``--backend scip`` runs ``exact`` with SCIP instead of HiGHS.

``--exact-report 700:100,700:20`` instead prints, for the quad graph of
``pointsets.random_uniform(n, seed=0)`` after K liftings (cached in ``/tmp``), what
the exact solver does: the kernel after each reduction (size, time), the LP bound of
the clique program on the kernel (and its time), and ``exact`` with the pipeline's
inputs (diagonal cliques, the optimum over the first 20 liftings as start, the
caller bound ``floor(q(n, h))``): size, status, bound, gap and time at the budget.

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

from exactquads.mis import greedy, local_search, milp
from exactquads.mis.bound import dual_bound, lp_relaxation
from exactquads.mis.graph import Graph, as_graph
from exactquads.mis.milp import BACKENDS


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
    csr = as_graph(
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
    backend: str = "highs",
) -> dict[str, Any]:
    """Run the three solvers on one graph and return one table row."""
    csr = as_graph(graph)
    row: dict[str, Any] = {"graph": name, "n": csr.n, "m": csr.m}
    first = greedy(csr)
    row.update(greedy=first.size, greedy_s=first.seconds)
    improved = local_search(csr, start=first.vertices, time_limit=local_seconds, seed=seed)
    row.update(local=improved.size, local_s=improved.seconds)
    row["local_iters"] = improved.stats["iterations"]
    if exact_seconds > 0:
        solved = milp(csr, time_limit=exact_seconds, cliques=cliques, seed=seed, backend=backend)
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
        from exactquads.quads.candidates import candidate_quads
        from exactquads.quads.graph import diagonal_cliques, intersection_graph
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


def cached_quad_graph(n: int, iterations: int) -> dict[str, Any]:
    """The quad graph of ``random_uniform(n, seed=0)``, K liftings, its diagonal cliques."""
    from pathlib import Path

    from exactquads.certificate import hull_boundary_count
    from exactquads.geometry.points import as_point_set
    from exactquads.paper import pointsets
    from exactquads.quads.candidates import candidate_quads
    from exactquads.quads.graph import diagonal_cliques, intersection_graph
    from exactquads.quads.metrics import full_quad_count

    path = Path(f"/tmp/exactquads-bench-mis-{n}-{iterations}.npz")
    if not path.exists():
        clock = time.perf_counter()
        points = as_point_set(pointsets.random_uniform(n, seed=0))
        found = candidate_quads(points, candidates="tetra", iterations=iterations, seed=0)
        graph = intersection_graph(points, found.quads)
        cliques = diagonal_cliques(points, found.quads, graph)
        lengths = np.array([len(c) for c in cliques], dtype=np.int64)
        clique_ptr = np.concatenate([[0], np.cumsum(lengths)])
        members = np.concatenate(cliques) if cliques else np.zeros(0, np.int64)
        np.savez(
            path,
            indptr=np.asarray(graph.indptr),
            indices=np.asarray(graph.indices),
            clique_ptr=clique_ptr,
            members=members,
            first=found.first_iteration,
            q=full_quad_count(points.n, hull_boundary_count(points)),
        )
        print(f"  (built and cached {path} in {time.perf_counter() - clock:.1f} s)")
    data = np.load(path)
    return {key: data[key] for key in data.files}


def _kernel_program(csr: Any, kernel: Any, cliques: tuple[np.ndarray, np.ndarray]) -> Any:
    """The clique program ``exact`` builds on the kernel (same rows, same order)."""
    from exactquads.mis.milp import _checked_cliques, _program, clique_cover

    given = _checked_cliques(csr, cliques)
    given = sp.csr_array(given[:, kernel.kept])
    given = given[np.diff(given.indptr) >= 2]
    greedy_cliques, _left = clique_cover(kernel.kernel, given)
    rows = greedy_cliques + list(np.split(given.indices.astype(np.int64), given.indptr[1:-1]))
    return _program(rows, kernel.kernel.n)


def exact_report(
    n: int, iterations: int, seconds: float, *, lp: bool = True, backend: str = "highs"
) -> None:
    """Kernel sizes, LP bound and the exact solve (with `backend`) on one cached quad graph."""
    from exactquads.mis.reduce import kernelize

    data = cached_quad_graph(n, iterations)
    csr = Graph(data["indptr"].astype(np.int64), data["indices"].astype(np.int32), canonical=True)
    cliques = (data["clique_ptr"], data["members"])
    bound_q = int(np.floor(data["q"]))
    print(
        f"== random_uniform({n}), {iterations} liftings: {csr.n} nodes, {csr.m} edges, "
        f"{len(data['clique_ptr']) - 1} diagonal cliques, floor(q) = {bound_q}"
    )
    clock = time.perf_counter()
    kernel = kernelize(csr)
    print(f"  kernelize: {time.perf_counter() - clock:.1f} s, taken {kernel.taken.size}")
    for step in kernel.log:
        extra = f", simplicial {step['simplicial']}" if "simplicial" in step else ""
        print(
            f"    {step['rule']:<10} taken {step['taken']:>5} deleted {step['deleted']:>6} -> "
            f"n {step['n']:>6} m {step['m']:>8}  {step['seconds']:.2f} s{extra}"
        )
    matrix = _kernel_program(csr, kernel, cliques)
    print(f"  kernel program: {matrix.shape[0]} clique rows, {matrix.nnz} nonzeros")
    if lp:
        clock = time.perf_counter()
        x, duals, solved = lp_relaxation(matrix)  # as mis="exact" computes it
        proven = dual_bound(matrix, duals) + kernel.taken.size
        print(
            f"  LP bound: kernel {x.sum():.2f} + taken {kernel.taken.size} = "
            f"{x.sum() + kernel.taken.size:.2f}, exact dual bound {proven}"
            f"{'' if solved else ' (LP unfinished)'}  ({time.perf_counter() - clock:.1f} s)"
        )
    # The start a pipeline run hands on: the optimum over the first 20 liftings.
    first = data["first"]
    start = None
    if iterations > 20:
        members = np.flatnonzero(first < 20)
        sub_cliques = _restrict(cliques, members, csr.n)
        # HiGHS, as the pipeline's layered solve (it finds this start fastest).
        sub = milp(csr.subgraph(members), time_limit=seconds, cliques=sub_cliques)
        start = members[sub.vertices]
        print(
            f"  start: first 20 liftings ({members.size} nodes) {sub.size} {sub.status} "
            f"bound {sub.bound} in {sub.seconds:.1f} s"
        )
    result = milp(
        csr,
        time_limit=seconds,
        cliques=cliques,
        start=start,
        upper_bound=bound_q,
        seed=0,
        backend=backend,
    )
    print(
        f"  exact {seconds:.0f} s budget: size {result.size} {result.status} "
        f"bound {result.bound} gap {result.gap} proof {result.stats['proof']} "
        f"in {result.seconds:.1f} s (reduce {result.stats['reduce_seconds']:.1f} s, "
        f"cover {result.stats['cover_seconds']:.1f} s, kernel {result.stats['kernel_n']})",
        flush=True,
    )


def _restrict(cliques: tuple[np.ndarray, np.ndarray], members: np.ndarray, m: int):
    indptr, flat = cliques
    position = np.full(m, -1, dtype=np.int64)
    position[members] = np.arange(members.size)
    owner = np.repeat(np.arange(len(indptr) - 1), np.diff(indptr))
    mapped = position[flat]
    inside = mapped >= 0
    counts = np.bincount(owner[inside], minlength=len(indptr) - 1)
    return np.concatenate([[0], np.cumsum(counts)]), mapped[inside]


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
    parser.add_argument(
        "--exact-report",
        default=None,
        help="comma-separated N:K quad graphs (e.g. 700:100,700:20): kernel, LP, exact only",
    )
    parser.add_argument("--exact-seconds", type=float, default=60.0)
    parser.add_argument(
        "--backend", choices=sorted(BACKENDS), default="highs", help="MILP solver of exact"
    )
    parser.add_argument(
        "--no-lp", action="store_true", help="skip the LP bound (over 15 min at 3,000 x 100)"
    )
    args = parser.parse_args(argv)
    if args.exact_report:
        for case in args.exact_report.split(","):
            n, k = (int(v) for v in case.split(":"))
            exact_report(n, k, args.exact_seconds, lp=not args.no_lp, backend=args.backend)
        return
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

    def run(name: str, graph: Any, cliques: Any, seconds: float) -> None:
        print_row(
            compare(
                name,
                graph,
                cliques=cliques,
                local_seconds=local_seconds,
                exact_seconds=seconds,
                backend=args.backend,
            )
        )

    for name, graph, cliques, seconds in cases:
        run(name, graph, cliques, seconds)
    if not args.no_quads:
        sizes = [700] if args.quick else [700, 10_000]
        if args.quad_sizes:
            sizes = [int(float(size)) for size in args.quad_sizes.split(",")]
        for name, graph, cliques in quad_graphs(sizes):
            run(name, graph, cliques, exact_seconds if graph.n < 20_000 else 5 * exact_seconds)
    if not args.no_big:
        for name, build in [
            ("random 1.4e6/1.4e7", lambda: random_graph(1_400_000, 14_000_000, seed=5)),
            ("geometric 1.4e6/1.4e7", lambda: geometric_graph(1_400_000, 20, seed=6)),
        ]:
            clock = time.perf_counter()
            graph = as_graph(build())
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
