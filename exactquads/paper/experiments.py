"""The paper's experiments: Table 1, Figs. 5-9, the demo and a stage benchmark.

Library code returns text and data; only the CLI prints.
"""

from __future__ import annotations

import time
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from exactquads import _validate as check
from exactquads.errors import InputError
from exactquads.geometry.points import as_point_set
from exactquads.pairing import pair_triangles
from exactquads.paper.pointsets import PAPER_FAMILIES
from exactquads.routes import quadrangulate

__all__ = ["DEMO_POINTS", "bench", "demo", "demo_points", "figures", "format_table1", "table1"]

#: The embedded default set: CG:SHOP 2020 instance paris-0001000 (1,000 points,
#: 38 collinear triples, 24 points on the hull).
DEMO_POINTS = "paris-0001000.txt"


def demo_points():
    """The embedded default point set as a PointSet."""
    with resources.as_file(resources.files("exactquads") / "data" / DEMO_POINTS) as path:
        return as_point_set(path)


def _row(name: str, result, seconds: float) -> str:
    report = result.certificate()
    rate = "undefined" if result.rate is None else f"{result.rate:.2f}%"
    status = "valid" if report.valid else "INVALID"
    return f"| {name} | {len(result.quads)} | {rate} | {seconds:.1f} s | {status} |"


def demo(*, plot: str | Path | None = "exactquads-demo.png", seed: int = 1) -> str:
    """QUADs (paper settings and improved) vs pairing on the embedded set.

    Every result is certified independently; a picture of the improved
    result is written to `plot` (None: no picture), checked before any work.
    """
    seed = check.seed(seed)
    if plot is not None:
        from exactquads.io.files import check_outputs
        from exactquads.io.plot import _picture_format

        _picture_format(plot)
        check_outputs([plot])
    points = demo_points()
    runs: list[tuple[str, Any, float]] = []
    for name, run in (
        ("pairing (maximum matching of Delaunay pairs)", lambda: pair_triangles(points)),
        (
            "QUADs, 100 liftings, greedy (paper)",
            lambda: quadrangulate(points, iterations=100, seed=seed),
        ),
        (
            "QUADs, 100 liftings + pairs, local search 10 s",
            lambda: quadrangulate(
                points, iterations=100, seed=seed, candidates="both", mis="local", time_limit=10.0
            ),
        ),
    ):
        clock = time.perf_counter()
        result = run()
        runs.append((name, result, time.perf_counter() - clock))
    q = runs[0][1].q
    lines = [
        f"exactquads demo: {DEMO_POINTS} (n={points.n}, h={runs[0][1].h}, q(n,h)={float(q):g})",
        "",
        "| method | quads | rate | time | certificate |",
        "|---|---:|---:|---:|---|",
        *(_row(name, result, seconds) for name, result, seconds in runs),
    ]
    if plot is not None:
        from exactquads.io.plot import plot_result

        plot_result(runs[-1][1], plot, title=runs[-1][0])
        lines += ["", f"picture: {plot}"]
    return "\n".join(lines)


def bench(sizes: list[int], *, iterations: int = 10, seed: int = 0) -> str:
    """Per-stage times of QUADs on uniform random points, as a markdown table."""
    if isinstance(sizes, (str, bytes)) or not hasattr(sizes, "__iter__"):
        raise InputError(f"sizes must be a list of point counts, got {sizes!r}")
    sizes = [check.integer(n, "n", low=4, high=check.MAX_POINTS) for n in sizes]
    iterations = check.integer(iterations, "iterations", low=1, high=check.MAX_ITERATIONS)
    seed = check.integer(seed, "seed", low=0, high=check.MAX_SEED)
    rows = ["| n | stage | seconds |", "|---:|---|---:|"]
    for n in sizes:
        rng = np.random.default_rng(seed)
        points = rng.integers(0, 2**24, size=(n, 2))
        clock = time.perf_counter()
        result = quadrangulate(points, iterations=iterations, seed=seed)
        total = time.perf_counter() - clock
        for stage, seconds in result.stats["timings"].items():
            rows.append(f"| {n} | {stage} | {seconds:.3f} |")
        rows.append(
            f"| {n} | **total** ({len(result.quads)} quads, "
            f"rate {result.rate:.2f}%) | {total:.3f} |"
        )
    return "\n".join(rows)


# --------------------------------------------------------------------- Table 1


def _measure(result) -> dict[str, Any]:
    from exactquads.quads.metrics import quad_metrics

    ps = result.points
    summary = quad_metrics(ps, result.quads).to_json()
    return {"rate": result.rate, "quads": len(result.quads), **summary}


def _median_by_rate(measured: list[dict[str, Any]]) -> dict[str, Any]:
    ranked = sorted(measured, key=lambda row: row["rate"] if row["rate"] is not None else -1.0)
    return ranked[(len(ranked) - 1) // 2]


def _mean_rows(rows: list[dict[str, Any]]) -> dict[str, Any]:
    keys = [k for k in rows[0] if all(isinstance(r.get(k), (int, float)) for r in rows)]
    return {k: float(np.mean([r[k] for r in rows])) for k in keys}


def table1(
    *,
    runs: int = 5,
    random_sets: int = 10,
    iterations: int = 100,
    seed: int = 0,
    improved: bool = False,
    local_time: float = 30.0,
    exact: bool = False,
    exact_time: float = 60.0,
    optimum: bool = False,
    optimum_time: float = 600.0,
    families: list[str] | None = None,
) -> list[dict[str, Any]]:
    """Reproduce Table 1: per family, QUADs (median of `runs` by rate) and pairing.

    Random is averaged over `random_sets` sets.  With `improved`, a column with
    local search over tetra + pairing candidates (one run per set, `local_time`
    seconds) is added; with `exact`, one with the exact solver over the same
    candidates (`exact_time` seconds); with `optimum`, the proven optimum over
    all valid quads (:func:`exactquads.optimum.maximum_quadrangulation`,
    `optimum_time` seconds a set; or its best answer and bound), what its bound
    rests on, and every method's gap to that bound.  The budgets are
    wall-clock time, so these columns depend on the machine's speed and load.
    Returns one JSON-able dict per family, with the paper's numbers beside ours.
    """
    runs, random_sets, iterations = (
        check.integer(value, name, low=1, high=check.MAX_ITERATIONS)
        for value, name in (
            (runs, "runs"),
            (random_sets, "random_sets"),
            (iterations, "iterations"),
        )
    )
    # every seed used, seed + 1000 * set + run, stays a valid seed
    seed = check.integer(seed, "seed", low=0, high=check.MAX_SEED - 1000 * random_sets - runs)
    local_time, exact_time, optimum_time = (
        check.seconds(local_time, "local_time"),
        check.seconds(exact_time, "exact_time"),
        check.seconds(optimum_time, "optimum_time"),
    )
    unknown = sorted(set(families or ()) - set(PAPER_FAMILIES))
    if unknown:
        raise InputError(
            f"unknown Table 1 families {', '.join(unknown)}; known: {', '.join(PAPER_FAMILIES)}"
        )
    rows = []
    for name, (family, paper) in PAPER_FAMILIES.items():
        if families is not None and name not in families:
            continue
        sets = random_sets if name == "Random" else 1
        per_set: dict[str, list[dict[str, Any]]] = {
            "quads": [],
            "pairing": [],
            "local_both": [],
            "exact_both": [],
            "optimum": [],
        }
        solvers = [("local_both", "local", local_time)] if improved else []
        solvers += [("exact_both", "exact", exact_time)] if exact else []
        for s in range(sets):
            points = as_point_set(family.generate(seed=seed + s))
            per_set["pairing"].append(_measure(pair_triangles(points)))
            per_set["quads"].append(
                _median_by_rate(
                    [
                        _measure(
                            quadrangulate(points, iterations=iterations, seed=seed + 1000 * s + r)
                        )
                        for r in range(runs)
                    ]
                )
            )
            for key, solver, seconds in solvers:
                per_set[key].append(
                    _measure(
                        quadrangulate(
                            points,
                            iterations=iterations,
                            seed=seed + 1000 * s,
                            mis=solver,
                            candidates="both",
                            time_limit=seconds,
                        )
                    )
                )
            if optimum:
                per_set["optimum"].append(_optimum(points, seed + 1000 * s, optimum_time))
        row: dict[str, Any] = {
            "family": name,
            "n": family.n,
            "sets": sets,
            "runs": runs,
            "iterations": iterations,
            "paper": paper.to_json(),
        }
        proofs = per_set.pop("optimum")
        for key, measured in per_set.items():
            if measured:
                row[key] = _mean_rows(measured)
        if proofs:
            row["optimum"] = _proven(proofs, row)
        rows.append(row)
    return rows


def _optimum(points, seed: int, seconds: float) -> dict[str, Any]:
    from exactquads.optimum import maximum_quadrangulation

    found = maximum_quadrangulation(points, time_limit=seconds, seed=seed)
    stats = found.stats
    return {
        "quads": len(found.quads), "bound": stats.bound, "status": stats.status,
        "bound_by": stats.proof["bound_by"], "full": stats.full,
    }  # fmt: skip


def _proven(proofs: list[dict[str, Any]], row: dict[str, Any]) -> dict[str, Any]:
    """The optimum's column: mean quads and bound, optimal sets, the kinds of
    proof, and each method's mean gap to the bound."""
    bound = float(np.mean([p["bound"] for p in proofs]))
    kinds = sorted({p["bound_by"] for p in proofs})
    return {
        "quads": float(np.mean([p["quads"] for p in proofs])),
        "bound": bound,
        "optimal": sum(p["status"] == "optimal" for p in proofs),
        "proof": "+".join(kinds),
        "sets": proofs,
        "gaps": {
            key: bound - row[key]["quads"]
            for key in ("quads", "pairing", "local_both", "exact_both")
            if key in row
        },
    }


def _cells(values: dict[str, Any] | None) -> list[str]:
    if not values:
        return ["", "", ""]
    return [
        f"{values['rate']:.2f}" if values.get("rate") is not None else "n/a",
        f"{values['f']:.2f}" if values.get("f") is not None else "n/a",
        "/".join(
            f"{values[k]:.0f}" if k != "e" else f"{values[k]:.1f}" for k in ("alpha", "beta", "e")
        )
        if values.get("alpha") is not None
        else "n/a",
    ]


def format_table1(rows: list[dict[str, Any]]) -> str:
    """Markdown: ours beside the paper's, for QUADs, pairing and improvements."""
    extra = [
        (key, title)
        for key, title in (("local_both", "local+both"), ("exact_both", "exact+both"))
        if any(key in row for row in rows)
    ]
    header = [
        "Point set",
        "n",
        "QUADs rate",
        "f",
        "α/β/e",
        "paper rate",
        "paper f",
        "paper α/β/e",
        "pairing rate",
        "f",
        "α/β/e",
        "paper rate",
        "paper f",
        "paper α/β/e",
    ]
    for _, title in extra:
        header += [f"{title} rate", "f", "α/β/e"]
    proven = any("optimum" in row for row in rows)
    if proven:
        header += ["optimum (quads/bound)", "proof", "gap QUADs", "gap pairing"]
        header += [f"gap {title}" for _, title in extra]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        cells = [row["family"], str(row["n"])]
        cells += _cells(row.get("quads")) + _cells(row["paper"]["quads"])
        cells += _cells(row.get("pairing")) + _cells(row["paper"]["pairing"])
        for key, _ in extra:
            cells += _cells(row.get(key))
        if proven:
            cells += _optimum_cells(
                row.get("optimum"), ["quads", "pairing"] + [k for k, _ in extra]
            )
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _optimum_cells(values: dict[str, Any] | None, methods: list[str]) -> list[str]:
    if not values:
        return [""] * (2 + len(methods))
    sets = len(values["sets"])
    if values["optimal"] == sets:
        found = f"{values['quads']:g} optimal"
    else:
        found = f"{values['quads']:g}/{values['bound']:g}"
        found += f" ({values['optimal']} of {sets} optimal)" if sets > 1 else ""
    gaps = [f"{values['gaps'][k]:.1f}" if k in values["gaps"] else "" for k in methods]
    return [found, values["proof"]] + gaps


# --------------------------------------------------------------------- figures


def _save_figure(figure, path: Path) -> Path:
    from exactquads.io.files import atomic_path

    with atomic_path(path) as temporary:
        figure.savefig(temporary, format=path.suffix[1:], dpi=100)
    return path


def _save_json(data: Any, path: Path) -> Path:
    import json

    from exactquads.io.files import write_text_atomic

    write_text_atomic(path, json.dumps(data, indent=1, sort_keys=True) + "\n")
    return path


def _new_figure(width: float = 7.0, height: float = 4.5):
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width, height), layout="constrained")
    return figure, figure.add_subplot()


def figure5(out: Path, *, seed: int, samples: int) -> list[Path]:
    """Fig. 5: what the tetrahedra of one lifting project to, per family."""
    from exactquads.quads.tetra import tetra_candidates

    data = {}
    for name, (family, _) in PAPER_FAMILIES.items():
        stats = tetra_candidates(
            family.generate(seed=seed), iterations=samples, seed=seed
        ).per_iteration
        total = sum(s["tetrahedra"] for s in stats)
        valid = sum(s["valid"] for s in stats)
        with_points = sum(s["quads_with_points"] for s in stats)
        data[name] = {
            "tetrahedra_per_lifting": total / samples,
            "triangle_or_degenerate": (total - valid - with_points) / total,
            "quads_with_points": with_points / total,
            "valid_quads": valid / total,
        }
    figure, axes = _new_figure()
    names = list(data)
    bottom = np.zeros(len(names))
    for key, colour in (
        ("valid_quads", "#ffffff"),
        ("quads_with_points", "#555555"),
        ("triangle_or_degenerate", "#bbbbbb"),
    ):
        values = np.array([data[name][key] for name in names])
        axes.bar(
            names,
            values,
            bottom=bottom,
            color=colour,
            edgecolor="black",
            label=key.replace("_", " "),
        )
        bottom += values
    axes.set_ylabel(f"fraction of tetrahedra (one lifting, {samples} samples)")
    axes.set_title("Fig. 5: projections of Delaunay tetrahedra")
    axes.legend(loc="lower right", fontsize=8)
    axes.tick_params(axis="x", labelsize=8)
    return [_save_figure(figure, out / "fig5.png"), _save_json(data, out / "fig5.json")]


def figure6(out: Path, *, seed: int, sizes: list[int]) -> list[Path]:
    """Fig. 6: running time over n, QUADs (40 and 100 liftings) vs pairing."""
    data: dict[str, list[float]] = {"n": sizes, "quads_40": [], "quads_100": [], "pairing": []}
    for n in sizes:
        points = as_point_set(np.random.default_rng(seed).integers(0, 2**24, size=(n, 2)))
        for key, iterations in (("quads_40", 40), ("quads_100", 100)):
            clock = time.perf_counter()
            quadrangulate(points, iterations=iterations, seed=seed)
            data[key].append(time.perf_counter() - clock)
        clock = time.perf_counter()
        pair_triangles(points)
        data["pairing"].append(time.perf_counter() - clock)
    figure, axes = _new_figure()
    for key, label in (
        ("quads_40", "QUADs, 40 liftings"),
        ("quads_100", "QUADs, 100 liftings"),
        ("pairing", "pairing (networkx maximum matching)"),
    ):
        axes.plot(sizes, data[key], marker="o", label=label)
    axes.set_xlabel("n (uniform random points)")
    axes.set_ylabel("seconds")
    axes.set_title("Fig. 6: running time")
    axes.legend()
    return [_save_figure(figure, out / "fig6.png"), _save_json(data, out / "fig6.json")]


def figure7(out: Path, *, seed: int, iterations: int) -> list[Path]:
    """Fig. 7: valid quads and greedy solution size over the number of liftings."""
    from exactquads.mis import greedy
    from exactquads.quads.graph import intersection_graph
    from exactquads.quads.tetra import tetra_candidates

    checkpoints = sorted(
        {k for k in (1, 2, 5, 10, 20, 30, 40, 60, 80, 100) if k <= iterations} | {iterations}
    )
    data: dict[str, Any] = {"iterations": checkpoints}
    for name in ("Random", "Blocks", "Graph"):
        family, _ = PAPER_FAMILIES[name]
        points = as_point_set(family.generate(seed=seed))
        found = tetra_candidates(points, iterations=iterations, seed=seed)
        adjacency = intersection_graph(points, found.quads).to_scipy()
        valid, solution = [], []
        for k in checkpoints:
            keep = np.flatnonzero(found.first_iteration < k)
            valid.append(len(keep) / points.n)
            solution.append(greedy(adjacency[keep][:, keep]).size)
        data[name] = {"valid_per_point": valid, "solution": solution, "n": points.n}
    figure = _new_figure(10.0, 4.0)[0]
    figure.clear()
    left, right = figure.subplots(1, 2)
    for name in ("Random", "Blocks", "Graph"):
        left.plot(checkpoints, data[name]["valid_per_point"], marker="o", label=name)
        right.plot(checkpoints, data[name]["solution"], marker="o", label=name)
    left.set_xlabel("liftings")
    left.set_ylabel("valid quads per point")
    right.set_xlabel("liftings")
    right.set_ylabel("quads in the greedy solution")
    left.legend()
    figure.suptitle("Fig. 7: the effect of iterating step 1")
    return [_save_figure(figure, out / "fig7.png"), _save_json(data, out / "fig7.json")]


def figure8(out: Path, *, seed: int, iterations: int) -> list[Path]:
    """Fig. 8: overlap density of the valid quads (Random and Graph)."""
    from exactquads.io.plot import density_grid, plot_density
    from exactquads.quads.tetra import tetra_candidates

    paths, data = [], {}
    for name in ("Random", "Graph"):
        family, _ = PAPER_FAMILIES[name]
        points = as_point_set(family.generate(seed=seed))
        found = tetra_candidates(points, iterations=iterations, seed=seed)
        caller = found.quads  # the caller's rows of `points`
        path = out / f"fig8-{name.lower()}.png"
        plot_density(points, caller, path, title=f"Fig. 8: overlap density, {name}")
        xy = points.floats
        extent = (xy[:, 0].min(), xy[:, 0].max(), xy[:, 1].min(), xy[:, 1].max())
        grid = density_grid(xy, found.quads, extent, (400, 400))
        covered = grid[grid > 0]
        data[name] = {"median": float(np.median(covered)), "max": int(grid.max())}
        paths.append(path)
    return [*paths, _save_json(data, out / "fig8.json")]


def figure9(out: Path, *, seed: int, samples: int) -> list[Path]:
    """Fig. 9: counts of one lifting over the height interval (0, s*c)."""
    from exactquads.quads.tetra import tetra_candidates

    scales = [0.25, 1.0, 4.0, 16.0, 64.0, 256.0, 1024.0]  # the paper: 0.25 ... 4
    data: dict[str, Any] = {"scales": scales}
    for name in ("Random", "Blocks"):
        family, _ = PAPER_FAMILIES[name]
        points = as_point_set(family.generate(seed=seed))
        series: dict[str, list[float]] = {"tetrahedra": [], "quads_with_points": [], "valid": []}
        for scale in scales:
            stats = tetra_candidates(
                points, iterations=samples, seed=seed, height_scale=scale
            ).per_iteration
            for key in series:
                series[key].append(float(np.mean([s[key] for s in stats])))
        data[name] = series
    figure = _new_figure(10.0, 4.0)[0]
    figure.clear()
    for axes, name in zip(figure.subplots(1, 2), ("Random", "Blocks"), strict=True):
        for key, label in (
            ("tetrahedra", "tetrahedra"),
            ("quads_with_points", "non-empty quads"),
            ("valid", "valid quads"),
        ):
            axes.plot(scales, data[name][key], marker="o", label=label)
        axes.set_xscale("log", base=2)
        axes.set_xlabel("height interval (multiple of c)")
        axes.set_title(name)
        axes.legend(fontsize=8)
    figure.suptitle(f"Fig. 9: impact of the height interval (one lifting, {samples} samples)")
    return [_save_figure(figure, out / "fig9.png"), _save_json(data, out / "fig9.json")]


def figures(out: str | Path, *, seed: int = 0, quick: bool = False) -> list[Path]:
    """Write the data (JSON) and PNG plots of the paper's Figs. 5-9 into `out`."""
    seed = check.integer(seed, "seed", low=0, high=check.MAX_SEED)
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"{out}: cannot create folder ({error.strerror})") from None
    samples = 3 if quick else 20
    iterations = 10 if quick else 100
    sizes = [500, 1000, 2000] if quick else [1000, 2000, 5000, 10000]
    return [
        *figure5(out, seed=seed, samples=samples),
        *figure6(out, seed=seed, sizes=sizes),
        *figure7(out, seed=seed, iterations=iterations),
        *figure8(out, seed=seed, iterations=iterations),
        *figure9(out, seed=seed, samples=samples),
    ]
