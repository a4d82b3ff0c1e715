"""The typed records of a run: statistics, a proof, a tile, a seam window, improvement.

Every method's result carries one :class:`Stats` (``result.stats``); its fields
are written here, once, with what each means. A record is frozen all the way
down: nested mappings are read-only and sequences are tuples, so a
result cannot be changed after it was certified (:meth:`Record.replace` makes
a new one; a nested mapping raises TypeError on any change). ``to_json()`` is
the serialised form: every field that is set (not None), nested records
serialised too. A record also reads as a read-only
mapping of its fields (``stats["mis_status"]``, ``stats.get("proof")``), as
``to_json()`` spells them; a field that is not set reads as None and is not
among the keys.

Examples
--------
>>> stats = Stats(mis="greedy", mis_status="feasible", seed=1, timings={"mis": 0.5})
>>> stats.mis_status, stats["seed"], "proof" in stats, stats.get("proof")
('feasible', 1, False, None)
>>> stats.with_timings(certify=0.25).timings["certify"], "certify" in stats.timings
(0.25, False)
>>> stats.to_json()
{'mis': 'greedy', 'mis_status': 'feasible', 'seed': 1, 'timings': {'mis': 0.5}}
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Any

__all__ = ["ImproveStats", "PassStats", "Proof", "SeamStats", "Stats", "TileStats", "WindowStats"]


class FrozenDict(dict):
    """A dict that refuses every change (a record's nested mapping): it prints,
    compares and serialises as the dict it holds."""

    def _refuse(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError("a record's mapping is read-only (make a new record with replace())")

    __setitem__ = __delitem__ = __ior__ = _refuse
    clear = pop = popitem = setdefault = update = _refuse  # type: ignore[assignment]

    def __reduce__(self) -> tuple:  # pickled and copied as one dict, not item by item
        return (FrozenDict, (dict(self),))


def frozen(value: Any) -> Any:
    """`value` made read-only all the way down: mappings frozen, lists as tuples."""
    if isinstance(value, Record):
        return value
    if isinstance(value, Mapping):
        return FrozenDict({k: frozen(v) for k, v in value.items()})
    if isinstance(value, list | tuple):
        return tuple(frozen(v) for v in value)
    return value


def to_json(value: Any) -> Any:
    """The JSON-able form of a (nested) record value."""
    if isinstance(value, Record):
        return value.to_json()
    if isinstance(value, Mapping):
        return {k: to_json(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [to_json(v) for v in value]
    return value


class Record(Mapping):
    """Base of the records: frozen dataclasses that read as read-only mappings."""

    #: Field name -> the key ``to_json()`` uses, where they differ (a Python keyword).
    _KEYS: Mapping[str, str] = MappingProxyType({})

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, frozen(getattr(self, f.name)))

    def _items(self) -> Iterator[tuple[str, Any]]:
        for f in fields(self):
            value = getattr(self, f.name)
            if value is not None:
                yield self._KEYS.get(f.name, f.name), value

    def to_json(self) -> dict[str, Any]:
        """Every set field, by its key, nested records serialised."""
        return {key: to_json(value) for key, value in self._items()}

    def __getitem__(self, key: str) -> Any:
        names = {self._KEYS.get(f.name, f.name): f.name for f in fields(self)}
        if key not in names:
            raise KeyError(key)
        return getattr(self, names[key])

    def __contains__(self, key: object) -> bool:
        return any(key == k for k, _ in self._items())

    def __iter__(self) -> Iterator[str]:
        return (key for key, _ in self._items())

    def __len__(self) -> int:
        return sum(1 for _ in self._items())

    def replace(self, **changes: Any) -> Any:
        """A copy with `changes` (the record itself stays as it is)."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True, eq=False)
class TileStats(Record):
    """What one tile of tiled QUADs did (``stats.per_tile[i]``).

    Attributes
    ----------
    tile, class_
        The tile's number and its colour class (``"class"`` in JSON): the
        tiles of one class run at once, in rank order.
    seen, own, fixed
        Points the tile sees (its own and its halo), its own points, and the
        already chosen quads of its neighbours that it must not meet.
    valid, kept, chosen
        Valid candidate quads, those kept (inside its rectangle, within the
        edge budget), and the quads it chose (each with an own point).
    edges
        Edges of its exact intersection graph.
    edge_budget
        The edge budget's record when it cut the candidates, else None.
    seconds
        Wall-clock seconds of the task.
    """

    tile: int | None = None
    class_: int | None = None
    seen: int | None = None
    own: int | None = None
    fixed: int | None = None
    valid: int | None = None
    kept: int | None = None
    chosen: int | None = None
    edges: int | None = None
    edge_budget: Mapping[str, Any] | None = None
    seconds: float | None = None

    _KEYS = MappingProxyType({"class_": "class"})


@dataclass(frozen=True, eq=False)
class WindowStats(TileStats):
    """What one seam window did (``stats.per_window[i]``): a tile's fields, plus

    Attributes
    ----------
    window
        The window's number.
    released
        Chosen quads it released to re-solve (it chose ``chosen`` back: never fewer).
    """

    window: int | None = None
    released: int | None = None


@dataclass(frozen=True, eq=False)
class SeamStats(Record):
    """The seam windows of a tiled run (``stats.seams``): windows made, solved,
    quads released and quads gained (chosen minus released, never negative)."""

    windows: int = 0
    solved: int = 0
    released: int = 0
    gained: int = 0


@dataclass(frozen=True, eq=False)
class PassStats(Record):
    """One pass of the improvement stage's windows (``stats.improve.passes[i]``).

    Attributes
    ----------
    windows, solved
        Windows of the pass, and those solved (the others had nothing to move,
        or the time was up).
    released, gained
        Chosen quads the windows released, and the quads they gained (chosen
        back minus released: never negative).
    milp
        Quads gained by the exact mode's region MILPs (part of ``gained``).
    quads
        Quads chosen after the pass.
    seconds
        Wall-clock seconds of the pass.
    """

    windows: int = 0
    solved: int = 0
    released: int = 0
    gained: int = 0
    milp: int = 0
    quads: int = 0
    seconds: float = 0.0


@dataclass(frozen=True, eq=False)
class ImproveStats(Record):
    """The improvement stage of :mod:`exactquads.improve` (``stats.improve``).

    Attributes
    ----------
    mode
        "local" (local search per window) or "exact" (then region MILPs).
    windows, solved, released, gained
        The passes' figures, summed (:class:`PassStats`).
    start
        Quads chosen when the stage began (the largest start: ``gained`` is over it).
    candidates
        Candidate quads the windows chose from (kept from the tiles or the run).
    passes
        Each pass's :class:`PassStats`, in order: gains per pass.
    trace
        ``(seconds, quads)`` after each class of windows, seconds since the stage
        began: the anytime curve.
    stopped
        Why it ended: "passes" (its iteration budget), "converged" (a pass pair
        gained nothing) or "time_limit".
    seconds
        Wall-clock seconds of the stage.
    """

    mode: str | None = None
    windows: int = 0
    solved: int = 0
    released: int = 0
    gained: int = 0
    start: int = 0
    candidates: int = 0
    passes: tuple[PassStats, ...] = ()
    trace: tuple[tuple[float, int], ...] = ()
    stopped: str | None = None
    seconds: float = 0.0


@dataclass(frozen=True, eq=False)
class Proof(Record):
    """What the optimum's answer and bound rest on (``stats.proof``, :mod:`exactquads.optimum`).

    Attributes
    ----------
    ceiling
        floor(q(n, h)), the counting bound.
    method
        How the answer was reached, in words.
    bound_by
        What the bound rests on: "counting-bound", "exact-dual-bound" or "milp".
    formulation
        Sizes of the face formulation (triangles, quads, rows).
    lp
        The LP relaxation: its value and the exact dual bound.
    stages
        The restricted MILPs tried, in order (target, outcome, nodes, seconds).
    nodes
        Branch-and-bound nodes over all stages.
    tiling_triangles
        Triangles of the returned tiling (checked as a mesh).
    seconds
        Wall-clock seconds per stage.
    """

    ceiling: int | None = None
    method: str | None = None
    bound_by: str | None = None
    formulation: Mapping[str, int] | None = None
    lp: Mapping[str, Any] | None = None
    stages: tuple[Mapping[str, Any], ...] | None = None
    nodes: int | None = None
    tiling_triangles: int | None = None
    seconds: Mapping[str, float] | None = None


@dataclass(frozen=True, eq=False)
class Stats(Record):
    """A run's statistics (``result.stats``): the same record for every method.

    Attributes
    ----------
    mis
        The solver: a name of :data:`exactquads.mis.SOLVERS`, "optimum" (the
        proof over all valid quads), "matching"/"exact" (pairing) or a plugin's
        name.
    mis_status, mis_bound
        The solver's status ("optimal" or "feasible") and proven bound (None:
        none): the result's ``status`` and ``bound``.
    proven_by
        What an "optimal" rests on: "counting-bound" (floor(q) quads),
        "exact-dual-bound" or "milp" (HiGHS's verdict); None (not set) when
        unproven; "claim of solver 'NAME'" when a plugin solver claimed an
        optimum or a bound the library did not check (the status stays
        "feasible"; the claim is ``mis_detail["claim"]``).
    candidates
        The candidate source's name.
    iterations, seed
        Liftings made and the seed that reproduces the run.
    valid_quads, graph_edges
        Valid candidate quads and edges of their intersection graph.
    edge_budget
        The edge budget's record when it cut the candidates (:mod:`exactquads.quads.budget`).
    triangles, image, adjacent, convex
        Pairing: Delaunay triangles, the float image CGAL saw, adjacent and
        convex pairs.
    tile_size, halo, tiles, classes, per_tile, seams, per_window
        Tiled runs: own points per tile, the halo, tiles and colour classes,
        each tile's :class:`TileStats`, the :class:`SeamStats` and each
        window's :class:`WindowStats`.
    improve
        The improvement stage (:class:`ImproveStats`) when ``mis`` ran by windows
        (tiled runs, or graphs too large for the whole-graph solver), else None.
    shortcut
        Why no search ran ("convex position": the optimal fan).
    status, bound, gap, full, start, proof, certificate
        The optimum: its status and bound over every valid quad, bound minus
        quads, whether a full convex quadrangulation of S "exists", is
        "impossible" or "unknown", the start's quads, the :class:`Proof` and,
        when asked for, the bound's certificate (a JSON-able mapping,
        :mod:`exactquads.bound_certificate`).
    workers
        The command line's worker processes (or the dask scheduler's address).
    mis_detail
        The solver's own log (free-form, per solver: :class:`exactquads.mis.MISResult`).
    per_iteration
        Per lifting: tetrahedra, candidates and timings.
    timings
        Wall-clock seconds per stage.
    """

    mis: str | None = None
    mis_status: str | None = None
    mis_bound: int | None = None
    proven_by: str | None = None
    candidates: str | None = None
    iterations: int | None = None
    seed: int | None = None
    valid_quads: int | None = None
    graph_edges: int | None = None
    edge_budget: Mapping[str, Any] | None = None
    triangles: int | None = None
    image: Mapping[str, Any] | None = None
    adjacent: int | None = None
    convex: int | None = None
    tile_size: int | None = None
    halo: float | None = None
    tiles: int | None = None
    classes: int | None = None
    per_tile: tuple[TileStats, ...] | None = None
    seams: SeamStats | None = None
    per_window: tuple[WindowStats, ...] | None = None
    improve: ImproveStats | None = None
    shortcut: str | None = None
    status: str | None = None
    bound: int | None = None
    gap: int | None = None
    full: str | None = None
    start: int | None = None
    proof: Proof | None = None
    certificate: Mapping[str, Any] | None = None
    workers: int | str | None = None
    mis_detail: Mapping[str, Any] | None = None
    per_iteration: tuple[Mapping[str, Any], ...] | None = None
    timings: Mapping[str, float] | None = None

    def with_timings(self, **seconds: float) -> Stats:
        """A copy whose timings have `seconds` added (this record unchanged)."""
        return self.replace(timings={**(self.timings or {}), **seconds})
