"""exactquads: exact convex quadrangulations of planar point sets.

The layers, each using only the ones below it (docs/architecture.md):

- :mod:`exactquads.geometry`: points, the exact kernel, predicates, the sweep;
- :mod:`exactquads.quads`: liftings (CGAL), candidates, validity, the graph, metrics;
- :mod:`exactquads.mis`: independent sets of any graph;
- :mod:`exactquads.pipeline`, :mod:`exactquads.pairing`, :mod:`exactquads.mesh`,
  :mod:`exactquads.certificate`: the methods and the independent checker;
- :mod:`exactquads.io`, :mod:`exactquads.paper`, :mod:`exactquads.cli`: the edge.

The public surface is imported lazily (PEP 562), so ``import exactquads``
imports no third-party package (the command line can name a missing one in
one line) and CGAL is loaded only when a triangulation is needed.
``exactquads.sweep`` and ``exactquads.pointsets`` are short names of
:mod:`exactquads.geometry.sweep` and :mod:`exactquads.paper.pointsets`.

Examples
--------
>>> import exactquads
>>> square = [(0, 0), (1, 0), (1, 1), (0, 1)]
>>> exactquads.certify(square, [[0, 1, 2, 3]]).valid
True
"""

from importlib import import_module
from typing import Any

from exactquads.errors import CertificationError, ExactQuadsError, InputError

__version__ = "0.1.0"

_LAZY = {
    "certify": ("exactquads.certificate", "certify"),
    "quadrangulate": ("exactquads.routes", "quadrangulate"),
    "pair_triangles": ("exactquads.pairing", "pair_triangles"),
    "as_point_set": ("exactquads.geometry.points", "as_point_set"),
    "complete_mesh": ("exactquads.mesh", "complete_mesh"),
    "Quadrangulation": ("exactquads.result", "Quadrangulation"),
}
_SUBMODULES = {
    name: f"exactquads.{name}"
    for name in (
        "certificate",
        "cli",
        "convex",
        "errors",
        "geometry",
        "io",
        "mesh",
        "mis",
        "optimum",
        "pairing",
        "paper",
        "pipeline",
        "quads",
        "records",
        "result",
        "routes",
        "seeds",
        "testing",
        "tiling",
    )
} | {"sweep": "exactquads.geometry.sweep", "pointsets": "exactquads.paper.pointsets"}

__all__ = [
    "CertificationError",
    "ExactQuadsError",
    "InputError",
    "__version__",
    *sorted(_LAZY),
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module, attribute = _LAZY[name]
        value = getattr(import_module(module), attribute)
    elif name in _SUBMODULES:
        value = import_module(_SUBMODULES[name])
    else:
        raise AttributeError(f"module 'exactquads' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(__all__) | set(_SUBMODULES))
