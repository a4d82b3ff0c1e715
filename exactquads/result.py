"""The result type shared by QUADs and the pairing baseline."""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np

from exactquads.errors import CertificationError
from exactquads.geometry.points import PointSet
from exactquads.quads.metrics import full_quad_count, rate
from exactquads.records import Stats

__all__ = ["Quadrangulation", "certified"]


@dataclass(frozen=True, eq=False)
class Quadrangulation:
    """A certified partial convex quadrangulation.

    Attributes
    ----------
    points
        The normalised input (distinct points and the way back to the input).
    quads
        (m, 4) int64 rows of the caller's original point indices, counter-
        clockwise, smallest index first, rows sorted.
    method
        "quads" (projected tetrahedra + independent set) or "pairing".
    h
        Points of S on the convex hull boundary (vertices and edge points).
    collinear
        True when all points lie on one line (rate undefined).
    status
        "optimal" when no larger set of the candidates exists (proven by the
        solver, or the size reached ``bound``), else "feasible".
    bound
        A proven upper bound on the number of quads, or None; ``bound_scope``
        says over what it holds.
    bound_scope
        "points" when ``bound`` is the counting bound floor(q(n, h)), which no
        partial convex quadrangulation of the points exceeds; "candidates" when
        it is a solver's bound, over the sets of this run's candidate quads only.
    seed
        The seed that reproduces the result (drawn when none was given).
    certified
        True when :func:`exactquads.certify` accepted the quads before the
        result was returned (a Quadrangulation built by hand starts False).
    stats
        The run's :class:`~exactquads.records.Stats` (counts, solver details,
        per-stage timings in seconds; ``stats.mis_status`` and ``stats.mis_bound``
        repeat ``status`` and ``bound``). Frozen like the result: use
        :meth:`with_stats` for a copy with more.
    """

    points: PointSet
    quads: np.ndarray
    method: str
    h: int
    collinear: bool
    stats: Stats = field(default_factory=Stats)
    status: Literal["optimal", "feasible"] = "feasible"
    bound: int | None = None
    bound_scope: Literal["points", "candidates"] | None = None
    seed: int | None = None
    certified: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.stats, Stats):  # a mapping of Stats' fields
            object.__setattr__(self, "stats", Stats(**self.stats))

    def with_stats(self, **changes: Any) -> Quadrangulation:
        """A copy whose stats have `changes` (this result unchanged)."""
        return replace(self, stats=self.stats.replace(**changes))

    @property
    def n(self) -> int:
        """Number of distinct points."""
        return self.points.n

    @property
    def q(self) -> float | None:
        """q(n, h) = n - h/2 - 1 (see :func:`exactquads.quads.metrics.full_quad_count`)."""
        return full_quad_count(self.n, self.h, collinear=self.collinear)

    @property
    def rate(self) -> float | None:
        """Quads found as a percentage of q(n, h); None when undefined."""
        return rate(len(self.quads), self.n, self.h, collinear=self.collinear)

    def certificate(self):
        """Independent exact check of this result (see :func:`exactquads.certify`)."""
        from exactquads.certificate import certify

        return certify(self.points, self.quads)

    def to_json(self) -> dict[str, Any]:
        """JSON-able summary: counts, rate, status, bound, solver and timings (not the quads)."""
        return {
            "method": self.method,
            "status": self.status,
            "bound": self.bound,
            "bound_scope": self.bound_scope,
            "certified": self.certified,
            "n": self.n,
            "n_input": self.points.n_input,
            "duplicates_merged": [list(g) for g in self.points.merged],
            "h": self.h,
            "q": self.q,
            "quads": len(self.quads),
            "rate": self.rate,
            **self.stats.to_json(),
        }

    def summary(self) -> str:
        """A short human-readable summary."""
        q = "undefined (collinear)" if self.q is None else f"{self.q:g}"
        rate = "undefined" if self.rate is None else f"{self.rate:.2f}%"
        lines = [
            f"{self.method}: {len(self.quads)} quads on n={self.n} points "
            f"(h={self.h}, q(n,h)={q}), rate {rate}",
        ]
        if self.points.merged:
            lines.append(f"merged {len(self.points.merged)} groups of duplicate points")
        if self.bound is not None:
            over = "all valid quads" if self.bound_scope == "points" else "these candidates"
            lines.append(f"{self.status}: at most {self.bound} quads over {over}")
        stage = self.stats.improve
        if stage is not None:
            lines.append(
                f"improved by windows ({stage.mode}): {stage.start} -> {stage.start + stage.gained}"
                f" quads in {len(stage.passes)} passes of {stage.windows} windows"
                f" ({stage.seconds:.1f}s, stopped: {stage.stopped})"
            )
        claim = (self.stats.mis_detail or {}).get("claim")
        if claim and not claim["checked"]:  # exactquads.plugins: never called proven
            said = (
                claim["status"]
                if claim["bound"] is None
                else f"{claim['status']}, bound {claim['bound']}"
            )
            lines.append(f"solver {claim['solver']!r} claims {said}: its claim, not checked")
        timings = self.stats.timings
        if timings:
            lines.append("timings: " + ", ".join(f"{k} {v:.3f}s" for k, v in timings.items()))
        return "\n".join(lines)


def certified(
    result: Quadrangulation, *, tiled: bool = False, executor: Any = None
) -> Quadrangulation:
    """`result` with ``certified=True`` once :func:`exactquads.certify` accepts it
    (`tiled`: the same check by tiles on `executor`,
    :func:`exactquads.tiled_certificate.certify_tiled`, memory per tile).

    Raises :class:`~exactquads.errors.CertificationError` otherwise (an internal
    error of the producer); the check's time goes to ``stats.timings["certify"]``.
    """
    clock = time.perf_counter()
    if tiled:
        from exactquads.tiled_certificate import certify_tiled

        report = certify_tiled(result.points, result.quads, executor=executor)
    else:
        report = result.certificate()
    seconds = time.perf_counter() - clock
    if not report.valid:
        raise CertificationError(
            f"internal error, {result.method} result failed certification: {report.summary()}"
        )
    return replace(result, stats=result.stats.with_timings(certify=seconds), certified=True)
