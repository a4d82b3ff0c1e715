"""Lazy submodules (PEP 562): every public module reachable as an attribute, imported on use.

``import exactquads`` stays cheap (CGAL, scipy.optimize and matplotlib load only
when a module that needs them is touched), and ``exactquads.quads.validity``
works without importing ``exactquads.quads.validity`` first.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from importlib import import_module
from typing import Any


def lazy_modules(
    package: str, submodules: Iterable[str], namespace: dict[str, Any]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for `package` importing `submodules` on first use."""
    names = frozenset(submodules)

    def __getattr__(name: str) -> Any:
        if name in names:
            module = import_module(f"{package}.{name}")
            namespace[name] = module
            return module
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(namespace.get("__all__", ())) | names)

    return __getattr__, __dir__
