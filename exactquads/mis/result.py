"""The one result type every MIS solver returns."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from exactquads.errors import CertificationError
from exactquads.mis.graph import Graph, check_independent

__all__ = ["MISResult"]

Status = Literal["optimal", "feasible"]


@dataclass(frozen=True)
class MISResult:
    """An independent set, checked independent when it was built.

    Attributes
    ----------
    vertices : numpy.ndarray
        Sorted int64 vertex indices of the independent set.
    size : int
        ``len(vertices)``.
    solver : str
        ``"greedy"``, ``"local"`` or ``"exact"``.
    status : {"optimal", "feasible"}
        ``"optimal"`` only when maximality of the size is proven.
    bound : int or None
        A proven upper bound on the maximum size, when one is known.
    seconds : float
        Wall time of the solver.
    progress : list of (float, int)
        ``(seconds, size)`` whenever the best size improved.
    stats : dict
        Solver-specific counters (iterations, components, ...).
    log : dict
        What :func:`~exactquads.mis.portfolio.solve` did around the solver (start
        sizes, exact subproblems); empty from a solver called directly.
    """

    vertices: np.ndarray
    size: int
    solver: str
    status: Status
    bound: int | None
    seconds: float
    progress: list[tuple[float, int]] = field(default_factory=list)
    stats: dict[str, Any] = field(default_factory=dict)
    log: dict[str, Any] = field(default_factory=dict)

    @property
    def gap(self) -> int | None:
        """``bound - size`` when a bound is known."""
        return None if self.bound is None else self.bound - self.size

    def to_json(self) -> dict[str, Any]:
        """A dict of plain Python values (``json.dumps`` works on it)."""
        return {
            "vertices": [int(v) for v in self.vertices],
            "size": int(self.size),
            "solver": self.solver,
            "status": self.status,
            "bound": None if self.bound is None else int(self.bound),
            "seconds": float(self.seconds),
            "progress": [[float(t), int(s)] for t, s in self.progress],
            "stats": _plain(self.stats),
            "log": _plain(self.log),
        }

    def summary(self) -> str:
        """A one-line human-readable summary."""
        bound = "" if self.bound is None else f", bound {self.bound}"
        return (
            f"{self.solver}: independent set of {self.size} ({self.status}{bound}) "
            f"in {self.seconds:.3f}s"
        )


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def make_result(
    graph: Graph,
    vertices: Any,
    *,
    solver: str,
    status: Status,
    bound: int | None,
    seconds: float,
    progress: list[tuple[float, int]] | None = None,
    stats: dict[str, Any] | None = None,
) -> MISResult:
    """Sort, verify independence (raises CertificationError) and wrap."""
    chosen = np.sort(np.asarray(vertices, dtype=np.int64).reshape(-1))
    check_independent(graph, chosen)
    size = int(chosen.size)
    if bound is not None and bound < size:
        raise CertificationError(f"upper bound {bound} is below the size {size} found")
    return MISResult(
        vertices=chosen,
        size=size,
        solver=solver,
        status=status,
        bound=None if bound is None else int(bound),
        seconds=float(seconds),
        progress=list(progress or []),
        stats=dict(stats or {}),
    )


def proven_result(
    graph: Graph,
    vertices: np.ndarray,
    *,
    solver: str,
    bound: int,
    proof: str | None,
    clock: float,
    stats: dict[str, Any],
    progress: list[tuple[float, int]] | None = None,
) -> MISResult:
    """:func:`make_result` of a solver that names what its bound rests on:
    ``"optimal"`` exactly when `proof` does (it goes to ``stats["proof"]``);
    seconds since `clock`; progress by default the one final point."""
    stats["proof"] = proof
    seconds = time.perf_counter() - clock
    return make_result(
        graph,
        vertices,
        solver=solver,
        status="optimal" if proof else "feasible",
        bound=int(bound),
        seconds=seconds,
        progress=progress or [(seconds, int(vertices.size))],
        stats=stats,
    )
