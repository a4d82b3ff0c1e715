"""Benchmark: the rate against the number of liftings, for each height law.

For every point set, law and seed one run of K liftings draws the candidates
(``tetra_candidates(points, iterations=K, seed=seed, heights=law)``); the
first k liftings of that run are the run of k liftings (each lifting draws
from its own seed child, an adaptive law's rounds read only earlier rounds),
so the rate after k liftings is that of the default untiled method (greedy
independent set) on the quads first found by a lifting below k.  The rate at
K equals ``untiled_quadrangulate(points, iterations=K, seed=seed,
heights=law).rate``.

Laws: the names of ``lifting.HEIGHT_LAWS`` (``uniform``, ``multiscale``,
``scarce``, ``uncovered``, ...) and ``multiscale:S``, the multiscale law with
spread S.  Point sets: ``--random N`` uniform points (``random_uniform(N, seed=s)`` for
each seed), ``--families`` of :data:`exactquads.paper.pointsets.PAPER_FAMILIES`
(each with every seed: the seed of the liftings), and point files given as
arguments.  ``--local SECONDS`` adds the rate of the local-search solver at
each checkpoint of the uniform law (whether the candidates, not the greedy,
limit the rate).  ``--plot FILE.png`` draws the mean rate of every law
against the liftings, one panel per point set; ``--from-json A.json [B.json ...]``
redraws it from earlier ``--json`` reports (merged) without measuring.

Run: ``python3 benchmarks/bench_heights.py [--random 700] [--seeds 1 2 3]
[--families Blocks Graph] [--laws uniform scarce uncovered] [--iterations 100]
[--checkpoints 1 10 30 100] [--local 5] [--json out.json] [--plot out.png]
[POINTS_FILE ...]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import replace
from functools import partial
from pathlib import Path

CHECKPOINTS = (1, 2, 3, 5, 7, 10, 15, 20, 25, 30, 40, 50, 70, 100)
#: Checkpoints where --local runs the local-search solver too.
LOCAL_AT = (10, 30, 100)


def point_sets(args: argparse.Namespace) -> list[tuple[str, int | None, object]]:
    """(name, seed of the points or None, points) for every set to measure."""
    from exactquads.geometry.points import load_points
    from exactquads.paper.pointsets import PAPER_FAMILIES, random_uniform

    sets = []
    if args.random:
        sets += [
            (f"Random {args.random}", s, random_uniform(args.random, seed=s)) for s in args.seeds
        ]
    for name in args.families:
        family = PAPER_FAMILIES[name][0]
        sets += [(name, s, family.generate(seed=s)) for s in args.seeds]
    for path in args.files:
        sets.append((Path(path).stem, None, load_points(path)))
    return sets


def prefix_source(found, k: int):
    """A candidate source giving the quads the first k liftings of `found` found."""
    keep = found.first_iteration < k
    part = replace(found, quads=found.quads[keep], first_iteration=found.first_iteration[keep])
    return lambda ps, lifting: part


def law_of(name: str):
    """A registered law's name, or ``multiscale:S`` for the multiscale law with
    spread S (registered under that name for the run)."""
    from exactquads.quads import lifting

    if name.startswith("multiscale:") and name not in lifting.HEIGHT_LAWS:
        spread = float(name.partition(":")[2])
        lifting.register_height_law(name, partial(lifting.multiscale_heights, spread=spread))
    return name


def curve(points, law: str, seed: int, iterations: int, checkpoints, local: float | None) -> dict:
    """Rate and candidates after each checkpoint's liftings, for one run."""
    from exactquads.pipeline import untiled_quadrangulate
    from exactquads.quads.candidates import tetra_candidates

    clock = time.perf_counter()
    found = tetra_candidates(points, iterations=iterations, seed=seed, heights=law_of(law))
    seconds = time.perf_counter() - clock
    rows = {}
    for k in [k for k in checkpoints if k <= iterations]:
        source = prefix_source(found, k)
        result = untiled_quadrangulate(points, iterations=k, seed=seed, candidates=source)
        row = {
            "valid": int((found.first_iteration < k).sum()),
            "quads": len(result.quads),
            "rate": result.rate,
        }
        if local is not None and law == "uniform" and k in LOCAL_AT:
            best = untiled_quadrangulate(
                points, iterations=k, seed=seed, candidates=source, mis="local", time_limit=local
            )
            row["local_rate"] = best.rate
        rows[k] = row
    return {
        "points": found.stats["totals"]["points"],
        "seconds_candidates": seconds,
        "checkpoints": rows,
    }


def measure(args: argparse.Namespace) -> dict:
    """{set name: {law: [one run per seed]}}, printed as it goes."""
    report: dict = {}
    for name, point_seed, points in point_sets(args):
        seeds = args.seeds if point_seed is None else [point_seed]
        for law in args.laws:
            for seed in seeds:
                run = {
                    "seed": seed,
                    **curve(points, law, seed, args.iterations, args.checkpoints, args.local),
                }
                report.setdefault(name, {}).setdefault(law, []).append(run)
                rates = " ".join(f"{k}:{row['rate']:.2f}" for k, row in run["checkpoints"].items())
                print(
                    f"{name} {law} seed {seed} ({run['seconds_candidates']:.1f} s) {rates}",
                    flush=True,
                )
    return report


def mean_curve(runs: list[dict], field: str = "rate") -> dict[int, float]:
    """Mean of `field` over the runs at each checkpoint where all of them have it."""
    ks = set.intersection(
        *({k for k, row in run["checkpoints"].items() if field in row} for run in runs)
    )
    return {k: statistics.fmean(run["checkpoints"][k][field] for run in runs) for k in sorted(ks)}


def load(paths: list[Path]) -> dict:
    """Reports written by --json, merged (runs of a set and law appended),
    checkpoints keyed by int again."""
    report: dict = {}
    for path in paths:
        for name, laws in json.loads(path.read_text()).items():
            for law, runs in laws.items():
                for run in runs:
                    run["checkpoints"] = {int(k): row for k, row in run["checkpoints"].items()}
                report.setdefault(name, {}).setdefault(law, []).extend(runs)
    return report


def summarize(report: dict) -> None:
    """Per set and law: mean rate after 10, 30 and all liftings, and the fewest
    liftings whose mean rate reaches the uniform law's final one."""
    for name, laws in report.items():
        base = mean_curve(laws["uniform"]) if "uniform" in laws else None
        target = base[max(base)] if base else None
        print(
            f"{name}: uniform after {max(base) if base else '-'} liftings "
            f"{target if target is None else round(target, 2)}"
        )
        for law, runs in laws.items():
            mean = mean_curve(runs)
            reach = next((k for k, r in mean.items() if target is not None and r >= target), None)
            shown = "  ".join(f"{k}: {mean[k]:.2f}" for k in (10, 30, max(mean)) if k in mean)
            print(f"  {law:10s} ({len(runs)} runs) {shown}  reaches it after {reach}")


def plot(report: dict, path: Path, against: str = "liftings") -> None:
    """Mean rate against the liftings (or, ``against="valid"``, against the mean
    number of distinct valid candidates per point), one panel per point set,
    one line per law; dashed: the uniform law's final rate; dotted: 30 liftings.
    The frame shows at most 4 points below the dashed line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [
        name
        for name, laws in report.items()
        if against == "liftings" or all(mean_curve(runs, "valid") for runs in laws.values())
    ]
    columns = min(3, len(names))
    rows = -(-len(names) // columns)
    figure, axes = plt.subplots(rows, columns, figsize=(4.6 * columns, 3.4 * rows), squeeze=False)
    for axis, name in zip(axes.ravel(), names, strict=False):
        _panel(axis, name, report[name], against)
    for axis in axes.ravel()[len(names) :]:
        axis.set_visible(False)
    figure.tight_layout()
    figure.savefig(path, dpi=75)
    plt.close(figure)
    _to_palette(path)


def _to_palette(path: Path) -> None:
    """Rewrite a PNG with a 256-colour palette (a third of the bytes; docs/ stays small)."""
    from PIL import Image

    with Image.open(path) as image:
        small = image.convert("RGB").quantize(256)
    small.save(path, optimize=True)


def _panel(axis, name: str, laws: dict, against: str) -> None:
    """One point set's curves (see :func:`plot`)."""
    points = None
    low = 100.0
    for law, runs in laws.items():
        mean = mean_curve(runs)
        x = list(mean)
        if against == "valid":
            points = points or _points_of(runs, name)
            x = [v / points for v in mean_curve(runs, "valid").values()]
        axis.plot(x, list(mean.values()), marker=".", label=law, color=_color(law))
        low = min(low, min(mean.values()))
        best = mean_curve(runs, "local_rate")
        if law == "uniform" and best and against == "liftings":
            axis.plot(list(best), list(best.values()), ls=":", color="grey", label="uniform, local")
    if "uniform" in laws:
        base = mean_curve(laws["uniform"])
        axis.axhline(base[max(base)], color="black", lw=0.6, ls="--")
        low = max(low, base[max(base)] - 4)  # the first liftings below the frame: see the table
    if against == "liftings":
        axis.axvline(30, color="black", lw=0.6, ls=":")
        axis.set_xscale("log")
    runs = len(next(iter(laws.values())))
    axis.set_title(f"{name} ({runs} run{'s' * (runs > 1)} a law)", fontsize=9)
    axis.set_xlabel(
        "liftings" if against == "liftings" else "valid candidates per point", fontsize=8
    )
    axis.set_ylabel("mean rate (%)", fontsize=8)
    axis.set_ylim(bottom=low - 1)
    axis.tick_params(labelsize=7)
    axis.legend(fontsize=6)


_COLORS = {
    "uniform": "tab:blue",
    "multiscale": "tab:orange",
    "scarce": "tab:green",
    "uncovered": "tab:red",
}


def _color(law: str) -> str | None:
    """The same colour for a law in every panel (matplotlib's cycle for others)."""
    return _COLORS.get(law)


def _points_of(runs: list[dict], name: str) -> int:
    """Points of a set: recorded in its runs, else read from its name (``Random
    700``, a family of PAPER_FAMILIES, a file stem ending in its size)."""
    if "points" in runs[0]:
        return runs[0]["points"]
    from exactquads.paper.pointsets import PAPER_FAMILIES

    if name in PAPER_FAMILIES:
        return PAPER_FAMILIES[name][0].n
    digits = "".join(ch for ch in name.split("-")[-1] if ch.isdigit()) or name.split()[-1]
    return int(digits)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("files", nargs="*", help="point files (one set each, every seed)")
    parser.add_argument("--random", type=int, default=700, help="uniform points (0: none)")
    parser.add_argument("--families", nargs="*", default=[], help="PAPER_FAMILIES names")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--laws", nargs="+", default=["uniform", "scarce", "uncovered"])
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--checkpoints", type=int, nargs="+", default=list(CHECKPOINTS))
    parser.add_argument("--local", type=float, default=None, help="local-search seconds")
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--plot", type=Path, default=None)
    parser.add_argument("--plot-valid", type=Path, default=None, help="rate against candidates")
    parser.add_argument("--from-json", type=Path, nargs="+", default=None)
    args = parser.parse_args(argv)
    report = load(args.from_json) if args.from_json else measure(args)
    if args.json and not args.from_json:
        args.json.write_text(json.dumps(report, indent=1))
    summarize(report)
    if args.plot:
        plot(report, args.plot)
    if args.plot_valid:
        plot(report, args.plot_valid, against="valid")
    return 0


if __name__ == "__main__":
    sys.exit(main())
