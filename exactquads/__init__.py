"""exactquads: exact convex quadrangulations of planar point sets.

The public surface is imported lazily (PEP 562), so ``import exactquads``
stays cheap and CGAL is loaded only when a triangulation is needed.

Examples
--------
>>> import exactquads
>>> square = [(0, 0), (1, 0), (1, 1), (0, 1)]
>>> exactquads.certify(square, [[0, 1, 2, 3]]).valid
True
"""

from importlib import import_module
from typing import Any

# Eager on purpose: the function `certify` must shadow the module of the same name.
from exactquads.certify import certify  # noqa: E402
from exactquads.errors import CertificationError, ExactQuadsError, InputError

__version__ = "0.1.0"

_LAZY = {
    "quadrangulate": ("exactquads.pipeline", "quadrangulate"),
    "pair_triangles": ("exactquads.pairing", "pair_triangles"),
    "as_point_set": ("exactquads.points", "as_point_set"),
    "complete_mesh": ("exactquads.mesh", "complete_mesh"),
    "Quadrangulation": ("exactquads.result", "Quadrangulation"),
}
_SUBMODULES = {
    "candidates",
    "graph",
    "lifting",
    "mesh",
    "metrics",
    "mis",
    "pairing",
    "pipeline",
    "plot",
    "points",
    "pointsets",
    "predicates",
    "sweep",
    "experiments",
}

__all__ = [
    "CertificationError",
    "ExactQuadsError",
    "InputError",
    "__version__",
    "certify",
    *sorted(_LAZY),
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module, attribute = _LAZY[name]
        value = getattr(import_module(module), attribute)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return import_module(f"exactquads.{name}")
    raise AttributeError(f"module 'exactquads' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(__all__) | _SUBMODULES)
