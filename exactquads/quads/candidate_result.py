"""What every candidate source gives: :class:`CandidateResult`, the distinct
valid quads with the lifting each first appeared in, and their statistics."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from exactquads.quads.pairs import PairingCandidates
from exactquads.quads.validity import CallerRows

__all__ = ["CandidateResult", "to_caller"]


@dataclass(frozen=True, eq=False)
class CandidateResult:
    """Distinct valid candidate quads with where they came from.

    Attributes
    ----------
    quads
        (m, 4) distinct valid quads, counter-clockwise, smallest index first,
        rows sorted lexicographically.
    first_iteration
        (m,) iteration (0-based) in which each quad first appeared as a
        projected tetrahedron; -1 for quads found only by DT pairing (or by
        the exhaustive source "all").
    stats
        ``{"iterations": [per-iteration dict, keys STAT_NAMES], "totals":
        {...}, "timings": {stage: seconds}, "seed": ..., ...}``.
    pairing
        The :class:`PairingCandidates` when pairing was a source, else None.
    """

    quads: np.ndarray
    first_iteration: np.ndarray
    stats: dict[str, Any]
    pairing: PairingCandidates | None = None

    @property
    def per_iteration(self) -> list[dict[str, Any]]:
        """Per-iteration statistics (the data of the paper's Figs. 5, 7 and 9)."""
        return self.stats["iterations"]

    @property
    def timings(self) -> dict[str, float]:
        """Seconds per stage, summed over iterations."""
        return self.stats["timings"]

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict: quads and first iterations as lists, and the stats."""
        return {
            "quads": self.quads.tolist(),
            "first_iteration": self.first_iteration.tolist(),
            "stats": self.stats,
        }


def to_caller(door: CallerRows, found: CandidateResult) -> CandidateResult:
    """`found` (on the distinct points) in the caller's indices."""
    if not door.mapped:
        return found
    pairing = found.pairing
    if pairing is not None:
        pairing = replace(
            pairing, triangles=door.caller(pairing.triangles), quads=door.caller(pairing.quads)
        )
    return replace(found, quads=door.caller(found.quads), pairing=pairing)
