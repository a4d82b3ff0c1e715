"""SHA-256 of the library's outputs on a dozen point sets, to keep a refactor byte-identical.

Run it before and after a change and compare (``--compare before.json``): every
stage whose output a user can see is hashed, on inputs that exercise every
arithmetic route (small ints, floats, huge ints, rationals, duplicates, grids,
collinear and cocircular points).  Timings are left out; everything else is
deterministic for a fixed seed.

    python benchmarks/output_hashes.py -o before.json
    python benchmarks/output_hashes.py --compare before.json
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

import exactquads
from exactquads.geometry.points import as_point_set
from exactquads.paper import pointsets
from exactquads.quads.candidates import candidate_quads
from exactquads.quads.graph import intersection_graph

SETS = {
    "uniform300": lambda: pointsets.random_uniform(300, seed=3),
    "grid100": lambda: pointsets.grid(100),
    "few_lines": lambda: pointsets.few_lines(60, seed=0),
    "cocircular": lambda: pointsets.cocircular(40, seed=0),
    "duplicated": lambda: pointsets.duplicated(100, seed=0),
    "huge": lambda: pointsets.huge(100, seed=0),
    "tiny": lambda: pointsets.tiny(100, seed=0),
    "thirds": lambda: pointsets.thirds(100, seed=0),
    "extreme": lambda: pointsets.extreme(100),
    "double_circle": lambda: pointsets.double_circle(40),
    "cross": lambda: pointsets.cross(100, seed=0),
    "blocks": lambda: pointsets.blocks(255, seed=0),
    "floats": lambda: np.random.default_rng(5).random((200, 2)),
    "uniform20000": lambda: pointsets.random_uniform(20_000, seed=4),
}


def _digest(*parts) -> str:
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, np.ndarray):
            h.update(str(part.dtype).encode())
            if part.dtype == object:  # Python ints: their values, not their addresses
                h.update(repr(part.tolist()).encode())
            else:
                h.update(np.ascontiguousarray(part).tobytes())
        else:
            h.update(json.dumps(part, sort_keys=True, default=str).encode())
    return h.hexdigest()[:16]


def _without_timings(value):
    if isinstance(value, dict):
        return {
            k: _without_timings(v)
            for k, v in value.items()
            if "timing" not in k and not k.startswith("seconds")
        }
    if isinstance(value, list):
        return [_without_timings(v) for v in value]
    return value


def hashes_of(points) -> dict[str, str]:
    out = {}
    ps = as_point_set(points)
    out["points"] = _digest(ps.ints, ps.original, ps.inverse, repr(ps.unit), repr(ps.offset))
    found = candidate_quads(ps, candidates="both", iterations=8, seed=2)
    out["candidates"] = _digest(found.quads, found.first_iteration)
    graph = intersection_graph(ps, found.quads)
    out["graph"] = _digest(np.asarray(graph.indptr), np.asarray(graph.indices))
    for mis in ("greedy",):
        for source in ("tetra", "both", "pairing"):
            r = exactquads.quadrangulate(points, iterations=8, seed=1, mis=mis, candidates=source)
            shown = r.stats.to_json()  # the typed record's serialised form
            stats = _without_timings(
                {k: v for k, v in shown.items() if k not in ("per_iteration", "mis_detail")}
            )
            out[f"quadrangulate-{mis}-{source}"] = _digest(r.quads, stats, r.h, r.q)
    pairing = exactquads.pair_triangles(points, seed=1)
    out["pair"] = _digest(pairing.quads, pairing.h)
    report = exactquads.certify(points, r.quads)
    out["certify"] = _digest(_without_timings(report.to_json()))
    mesh = exactquads.complete_mesh(r)
    out["mesh"] = _digest(mesh.quads, mesh.triangles)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path)
    parser.add_argument("--compare", type=Path)
    args = parser.parse_args()
    result = {}
    for name, make in SETS.items():
        try:
            result[name] = hashes_of(make())
        except exactquads.ExactQuadsError as error:
            result[name] = {"error": str(error)}
        print(name, json.dumps(result[name]), flush=True)
    if args.output:
        args.output.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    if args.compare:
        before = json.loads(args.compare.read_text())
        differ = [
            f"{name}.{key}"
            for name in sorted(set(before) | set(result))
            for key in sorted(set(before.get(name, {})) | set(result.get(name, {})))
            if before.get(name, {}).get(key) != result.get(name, {}).get(key)
        ]
        print("identical" if not differ else "DIFFERENT: " + ", ".join(differ))
        return 1 if differ else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
