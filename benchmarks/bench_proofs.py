"""Benchmark: proven optima over all valid quads (exactquads.optimum), per set.

For each set it prints n, h, the quads found / the proven bound over every
valid quad, the status ("optimal" or "feasible"), the wall-clock seconds of
:func:`exactquads.optimum.maximum_quadrangulation`, the formulation size
(empty triangles, valid quads, side rows) and, for comparison, what the
default pipeline (:func:`exactquads.quadrangulate`, greedy over 100 liftings'
tetrahedra) finds on the same input and seed.  Targets: n <= 40 optimal
within 60 s each; n = 100 optimal or a gap of at most one within 10 minutes.

Run: ``python3 benchmarks/bench_proofs.py [--large] [--time-limit 60]
[--large-time-limit 600] [--json out.json]`` (``--large`` adds n = 100).

``--table1 [FAMILY ...]`` instead proves Table 1's families at the paper's
sizes (blocks 255, blocks_filled 280, graph 380, extreme 100, double_circle
40, cross 100, uniform 700 with ``--random-seeds``, uniform 1000), each with
``--large-time-limit`` (default 600; targets: optimal or a proven gap of at
most 1 within 10 minutes, Random 700 optimal on 8 of 10; uniform 1000 with
``--time-limit 60``: peak memory <= 8 GiB, bound within 1 %), printing quads,
bound, gap, what the bound rests on, the seconds of the call and of checking
its bound certificate without a solver, the peak resident memory and the
default pipeline's quads.

``--mis700 SEEDS`` (e.g. ``0-9``) instead runs the candidate-graph proof:
``quadrangulate(random_uniform(700, seed=s), seed=s, mis="exact",
time_limit=--time-limit)`` (100 liftings' tetrahedra; target: optimal within
60 s on 8 of 10 sets), printing quads, bound, status, what an "optimal" rests
on, the MIS stage's wall seconds against its limit, the whole call's seconds,
the default pipeline's quads on the same input and seed, and how the search
went (start sizes, LP bound, the complementary MILP's outcome, regions,
improvements).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from exactquads import quadrangulate
from exactquads.optimum import maximum_quadrangulation
from exactquads.paper import pointsets


def _with_centre(n: int) -> np.ndarray:
    """n - 1 cocircular points and the circle's centre."""
    return np.vstack([pointsets.cocircular(n - 1), [[0, 0]]])


SMALL = {
    **{
        f"uniform-{seed}": (lambda s=seed: pointsets.random_uniform(40, seed=s))
        for seed in range(4)
    },
    "extreme": lambda: pointsets.extreme(40),
    "double_circle": lambda: pointsets.double_circle(40),
    "grid 6x6": lambda: pointsets.grid(36),
    "cocircular+centre": lambda: _with_centre(31),
    "convex position": lambda: pointsets.cocircular(40),
    "duplicates": lambda: pointsets.duplicated(40),
}
LARGE = {
    "extreme": lambda: pointsets.extreme(100),
    "cross": lambda: pointsets.cross(100),
    "uniform": lambda: pointsets.random_uniform(100, seed=0),
}


def measure(name: str, points, time_limit: float) -> dict:
    clock = time.perf_counter()
    found = maximum_quadrangulation(points, time_limit=time_limit)
    seconds = time.perf_counter() - clock
    default = quadrangulate(points, seed=0)
    stats = found.stats
    return {
        "set": name,
        "n": found.n,
        "h": found.h,
        "quads": len(found.quads),
        "bound": stats["bound"],
        "status": stats["status"],
        "seconds": seconds,
        "start": stats["start"],
        "default": len(default.quads),
        "formulation": stats["proof"].get("formulation"),
        "lp_bound": stats["proof"].get("lp", {}).get("bound"),
        "stages": stats["proof"].get("stages"),
        "method": stats["proof"]["method"],
    }


TABLE1 = {
    "blocks": lambda seed: pointsets.blocks(255, seed=0),
    "blocks_filled": lambda seed: pointsets.blocks_filled(280, seed=0),
    "graph": lambda seed: pointsets.graph(380, seed=0),
    "extreme": lambda seed: pointsets.extreme(100),
    "double_circle": lambda seed: pointsets.double_circle(40),
    "cross": lambda seed: pointsets.cross(100, seed=0),
    "random": lambda seed: pointsets.random_uniform(700, seed=seed),
    "uniform1000": lambda seed: pointsets.random_uniform(1000, seed=0),
}


def table1(families: list[str], seeds: list[int], limit: float, short: float) -> list[dict]:
    """Prove each family (Random 700 once per seed), the certificate checked."""
    import resource

    from exactquads.bound_certificate import check_bound_certificate

    print(
        f"{'set':>16} {'quads/bound':>11} {'gap':>3} {'status':>8} {'bound by':>16} "
        f"{'call s':>7} {'check s':>7} {'peak GiB':>8} {'default':>7}"
    )
    rows = []
    for family in families:
        for seed in seeds if family == "random" else [0]:
            points = TABLE1[family](seed)
            budget = short if family == "uniform1000" else limit
            clock = time.perf_counter()
            found = maximum_quadrangulation(points, time_limit=budget, seed=seed, certificate=True)
            seconds = time.perf_counter() - clock
            clock = time.perf_counter()
            check = check_bound_certificate(points, found.stats.certificate)
            checking = time.perf_counter() - clock
            peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
            default = len(quadrangulate(points, seed=seed).quads)
            stats = found.stats
            row = {
                "set": f"{family}-{seed}" if family == "random" else family,
                "n": found.n, "quads": len(found.quads), "bound": stats["bound"],
                "gap": stats["gap"], "status": stats["status"],
                "bound_by": stats["proof"]["bound_by"], "seconds": seconds,
                "check_seconds": checking, "check_valid": check.valid,
                "peak_gib": peak, "default": default, "proof": stats["proof"],
            }  # fmt: skip
            rows.append(row)
            print(
                f"{row['set']:>16} {row['quads']:>5}/{row['bound']:<5} {row['gap']:>3} "
                f"{row['status']:>8} {row['bound_by']:>16} {seconds:>7.1f} "
                f"{checking:>7.1f}{'' if check.valid else '!'} {peak:>8.2f} {default:>7}",
                flush=True,
            )
    return rows


def measure_mis(seed: int, time_limit: float) -> dict:
    """The mis="exact" pipeline on random_uniform(700, seed), 100 liftings."""
    points = pointsets.random_uniform(700, seed=seed)
    clock = time.perf_counter()
    found = quadrangulate(points, seed=seed, mis="exact", time_limit=time_limit)
    seconds = time.perf_counter() - clock
    default = quadrangulate(points, seed=seed)
    detail = found.stats["mis_detail"]
    lns = detail.get("lns", {})
    return {
        "set": f"uniform700-{seed}",
        "quads": len(found.quads),
        "bound": found.bound,
        "status": found.status,
        "proven_by": found.stats.get("proven_by"),
        "mis_seconds": found.stats["timings"]["mis"],
        "seconds": seconds,
        "default": len(default.quads),
        "start": detail.get("start"),
        "local": detail.get("local"),
        "layers": [(e["layer"], e["size"], e["status"]) for e in detail.get("layers", [])],
        "lp": lns.get("lp"),
        "complementary": lns.get("complementary"),
        "regions": lns.get("regions"),
        "improvements": lns.get("improvements"),
    }


def mis700(seeds: list[int], time_limit: float) -> list[dict]:
    print(
        f"{'set':>14} {'quads/bound':>11} {'status':>8} {'proven by':>16} {'mis s':>6} "
        f"{'call s':>6} {'default':>7}  search"
    )
    rows = []
    for seed in seeds:
        row = measure_mis(seed, time_limit)
        rows.append(row)
        lp = row["lp"] or {}
        print(
            f"{row['set']:>14} {row['quads']:>5}/{row['bound']:<5} {row['status']:>8} "
            f"{row['proven_by'] or '-':>16} "
            f"{row['mis_seconds']:>6.1f} {row['seconds']:>6.1f} {row['default']:>7}  "
            f"start {row['start']} local {row['local']} layers {row['layers']} "
            f"LP {lp.get('value', float('nan')):.2f} ({lp.get('seconds', float('nan')):.1f} s) "
            f"complementary {_outcome(row['complementary'])} "
            f"regions {row['regions']} improvements {row['improvements']}",
            flush=True,
        )
    optimal = sum(row["status"] == "optimal" for row in rows)
    print(f"optimal on {optimal} of {len(rows)}")
    return rows


def _outcome(complementary: dict | None) -> str:
    if not complementary:
        return "-"
    return f"{complementary['outcome']} ({complementary['seconds']:.1f} s)"


def _seeds(text: str) -> list[int]:
    first, _, last = text.partition("-")
    return list(range(int(first), int(last or first) + 1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--large", action="store_true", help="also n = 100")
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--large-time-limit", type=float, default=600.0)
    parser.add_argument("--json", default=None)
    parser.add_argument("--mis700", type=_seeds, default=None, metavar="SEEDS")
    parser.add_argument("--table1", nargs="*", choices=sorted(TABLE1), default=None)
    parser.add_argument("--random-seeds", type=_seeds, default=[0], metavar="SEEDS")
    args = parser.parse_args()
    if args.table1 is not None:
        families = args.table1 or list(TABLE1)
        rows = table1(families, args.random_seeds, args.large_time_limit, args.time_limit)
        if args.json:
            with open(args.json, "w") as out:
                json.dump(rows, out, indent=1, default=str)
        return
    if args.mis700 is not None:
        rows = mis700(args.mis700, args.time_limit)
        if args.json:
            with open(args.json, "w") as out:
                json.dump(rows, out, indent=1, default=str)
        return
    runs = [(name, make, args.time_limit) for name, make in SMALL.items()]
    if args.large:
        runs += [(name, make, args.large_time_limit) for name, make in LARGE.items()]
    print(
        f"{'set':>18} {'n':>4} {'h':>3} {'opt/bound':>9} {'status':>8} {'s':>6} "
        f"{'start':>5} {'default':>7}  formulation"
    )
    rows = []
    for name, make, limit in runs:
        row = measure(name, make(), limit)
        rows.append(row)
        size = row["formulation"] or {}
        shape = " ".join(f"{k} {v}" for k, v in size.items()) or row["method"]
        if row["lp_bound"] is not None:
            shape += f", LP {row['lp_bound']:.3f}, stages " + " ".join(
                f"{s['target']}:{s['outcome']}" for s in row["stages"]
            )
        print(
            f"{name:>18} {row['n']:>4} {row['h']:>3} {row['quads']:>4}/{row['bound']:<4} "
            f"{row['status']:>8} {row['seconds']:>6.1f} {row['start']:>5} {row['default']:>7}  "
            f"{shape}",
            flush=True,
        )
    if args.json:
        with open(args.json, "w") as out:
            json.dump(rows, out, indent=1)


if __name__ == "__main__":
    main()
