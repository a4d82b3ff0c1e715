"""Benchmark: exactquads.geometry.sweep against the PyPI package ``bentley-ottmann``.

Segment sets: the edges of the 2D Delaunay triangulation (scipy) of ``n``
uniform integer points, plus ``round(sqrt(n))`` long random chords so that
there are proper crossings besides the touches at shared vertices.  Both
sweeps are exact on this input; the pairs they find must agree.

``bentley-ottmann`` (9.0.1) is a benchmark-only dependency, imported lazily
(``pip install bentley-ottmann==9.0.1``, or the ``bench`` extra).  It runs on
Fraction coordinates (exact; its integer mode computes crossing points with
float division) in a child process with a time limit, since it is slow.

Times are CPU seconds (``time.process_time``; bentley-ottmann runs in a child
process under a CPU-time limit, ``--timeout``): the machines are shared and
wall times are noisy.

Run: ``python benchmarks/bench_sweep.py [--sizes 1000 10000] [--timeout 600]``.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout


def segment_set(n: int, seed: int = 0, side: int = 2**20) -> np.ndarray:
    """Delaunay edges of n uniform integer points plus sqrt(n) long chords, (s, 4) int64."""
    from scipy.spatial import Delaunay

    rng = np.random.default_rng(seed)
    points = np.unique(rng.integers(0, side, size=(n, 2)), axis=0)
    simplices = Delaunay(points).simplices
    edges = np.concatenate([simplices[:, [0, 1]], simplices[:, [1, 2]], simplices[:, [2, 0]]])
    edges = np.unique(np.sort(edges, axis=1), axis=0)
    chords = round(math.sqrt(n))
    starts = np.column_stack([rng.integers(0, side // 4, chords), rng.integers(0, side, chords)])
    ends = np.column_stack(
        [rng.integers(3 * side // 4, side, chords), rng.integers(0, side, chords)]
    )
    return np.concatenate(
        [np.hstack([points[edges[:, 0]], points[edges[:, 1]]]), np.hstack([starts, ends])]
    ).astype(np.int64)


def run_exactquads(segments: np.ndarray) -> tuple[float, set[tuple[int, int]], dict]:
    from exactquads.geometry.sweep import intersections

    start = time.process_time()
    result = intersections(segments)
    elapsed = time.process_time() - start
    return elapsed, {(pair.first, pair.second) for pair in result.pairs}, result.stats


def _bentley_ottmann_pairs(rows: list, queue, limit: float) -> None:
    import resource
    from fractions import Fraction

    from bentley_ottmann._core.base import sweep
    from ground.context import Context
    from ground.enums import Relation

    resource.setrlimit(resource.RLIMIT_CPU, (math.ceil(limit), resource.RLIM_INFINITY))
    context = Context(coordinate_factory=Fraction, sqrt=math.sqrt)
    point, segment = context.point_cls, context.segment_cls
    segments = [
        segment(point(Fraction(x1), Fraction(y1)), point(Fraction(x2), Fraction(y2)))
        for x1, y1, x2, y2 in rows
    ]
    start = time.process_time()
    pairs = {
        (min(i.first_segment_id, i.second_segment_id), max(i.first_segment_id, i.second_segment_id))
        for i in sweep(
            segments,
            context.angle_orientation,
            lambda a, b, c, d: context.segments_intersection(segment(a, b), segment(c, d)),
        )
        if i.relation is not Relation.DISJOINT
    }
    queue.put((time.process_time() - start, pairs))


def degenerate_disagreements(sets: int = 300, seed: int = 0) -> tuple[int, int]:
    """On random 7x7-grid sets with duplicates and overlaps: (b-o wrong, b-o raising).

    Compares pairs only, with bentley-ottmann on Fraction coordinates, run in
    this process (the sets are small).
    """
    from fractions import Fraction

    from bentley_ottmann._core.base import sweep
    from ground.context import Context
    from ground.enums import Relation

    from exactquads.geometry.sweep import intersections

    context = Context(coordinate_factory=Fraction, sqrt=math.sqrt)
    point, segment = context.point_cls, context.segment_cls
    rng = np.random.default_rng(seed)
    wrong = raised = 0
    for _ in range(sets):
        rows = rng.integers(0, 7, size=(int(rng.integers(3, 12)), 4))
        rows = np.concatenate([rows, rows[rng.integers(0, len(rows), size=2)]]).tolist()
        ours = {(pair.first, pair.second) for pair in intersections(rows).pairs}
        segments = [
            segment(point(Fraction(a), Fraction(b)), point(Fraction(c), Fraction(d)))
            for a, b, c, d in rows
        ]
        try:
            theirs = {
                (
                    min(i.first_segment_id, i.second_segment_id),
                    max(i.first_segment_id, i.second_segment_id),
                )
                for i in sweep(
                    segments,
                    context.angle_orientation,
                    lambda a, b, c, d: context.segments_intersection(segment(a, b), segment(c, d)),
                )
                if i.relation is not Relation.DISJOINT
            }
        except ValueError:  # zero-length segments
            raised += 1
            continue
        wrong += theirs != ours
    return wrong, raised


def run_bentley_ottmann(segments: np.ndarray, limit: float):
    """(CPU seconds, pairs), or (None, None) once the child used ``limit`` CPU seconds."""
    import queue as queues

    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    process = context.Process(target=_bentley_ottmann_pairs, args=(segments.tolist(), queue, limit))
    process.start()
    try:
        while True:
            try:
                return queue.get(timeout=5)
            except queues.Empty:
                if not process.is_alive():  # killed by its CPU limit
                    return None, None
    finally:
        process.kill()
        process.join()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000])
    parser.add_argument("--timeout", type=float, default=600.0, help="CPU seconds for b-o")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--degenerate", type=int, default=300, help="random degenerate sets")
    arguments = parser.parse_args()
    print(
        f"{'n':>7} {'segments':>9} {'pairs':>8} {'cross':>6} {'sweep s':>8} "
        f"{'b-o s':>8} {'ratio':>7}  agree (CPU seconds)"
    )
    for n in arguments.sizes:
        segments = segment_set(n, arguments.seed)
        ours, our_pairs, stats = run_exactquads(segments)
        theirs, their_pairs = run_bentley_ottmann(segments, arguments.timeout)
        if theirs is None:
            their_text, ratio, agree = (
                f">{arguments.timeout:.0f}",
                f">{arguments.timeout / ours:.0f}x",
                "-",
            )
        else:
            their_text, ratio = f"{theirs:.2f}", f"{theirs / ours:.1f}x"
            agree = (
                "yes"
                if their_pairs == our_pairs
                else (
                    f"NO (only sweep {len(our_pairs - their_pairs)}, "
                    f"only b-o {len(their_pairs - our_pairs)})"
                )
            )
        print(
            f"{n:>7} {len(segments):>9} {len(our_pairs):>8} {stats['cross']:>6} {ours:>8.2f} "
            f"{their_text:>8} {ratio:>7}  {agree}",
            flush=True,
        )
    if arguments.degenerate:
        wrong, raised = degenerate_disagreements(arguments.degenerate, arguments.seed)
        print(
            f"{arguments.degenerate} degenerate 7x7-grid sets: bentley-ottmann finds other pairs"
            f" than this sweep on {wrong}, raises on {raised} (zero-length segments)"
        )


if __name__ == "__main__":
    main()
