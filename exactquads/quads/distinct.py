"""The distinct quads of many liftings: batches of projected quads merged into
one set, each new quad checked for validity once, exactly, with per-lifting
tallies (valid, holding points, first valid sightings).  Memory stays about
twice the distinct set, not K times a lifting."""

from __future__ import annotations

import time
from concurrent.futures import Executor

import numpy as np

from exactquads.geometry.points import PointSet
from exactquads.quads.quadkeys import keyed, lex_keyed, lex_rows, quad_keys, row_keys
from exactquads.quads.validity import empty_mask

__all__ = ["distinct_quads"]

#: Distinct quads per validity task when an executor is given.
_VALIDITY_CHUNK = 1 << 18
#: Smallest batch of rows merged into the distinct set.
_MERGE_ROWS = 1 << 20
#: Bound on ``n**4 * K`` for packing the iteration into the key (int64 range).
_PACKED_LIMIT = 2**63


def distinct_quads(ps: PointSet, iterations: int, executor: Executor | None):
    """An empty set of the distinct quads of `iterations` liftings of `ps`: with
    one int64 key a quad up to :data:`~exactquads.quads.quadkeys.SET_KEY_POINTS`
    points, else in lexicographic row order.  Its ``add(iteration, quads)``,
    ``flush()`` and ``result()`` are :class:`_Distinct`'s."""
    return (_DistinctQuads if keyed(ps.n) else _LexDistinctQuads)(ps, iterations, executor)


def _runs(ordered: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and length of each run of equal values in a sorted array."""
    head = np.ones(len(ordered), dtype=bool)
    np.not_equal(ordered[1:], ordered[:-1], out=head[1:])
    starts = np.flatnonzero(head)
    return starts, np.diff(starts, append=len(ordered))


class _Distinct:
    """What both distinct-quad sets share: the arrays, the pending batch and the
    per-iteration tallies; subclasses merge a batch in ``flush``."""

    def __init__(self, ps: PointSet, iterations: int, executor: Executor | None) -> None:
        self.ps, self.executor = ps, executor
        self.dtype = np.int32 if ps.n < 2**31 else np.int64
        self.quads = np.zeros((0, 4), dtype=self.dtype)
        self.first = np.zeros(0, dtype=np.int32)
        self.valid = np.zeros(0, dtype=bool)
        self.tallies = {
            name: np.zeros(iterations, dtype=np.int64)
            for name in ("valid", "quads_with_points", "new_valid")
        }
        self.pending: list[tuple[int, np.ndarray]] = []
        self.pending_rows = 0
        self.seconds_dedup = self.seconds_validity = 0.0

    def add(self, iteration: int, quads: np.ndarray) -> None:
        self.pending.append((iteration, quads.astype(self.dtype, copy=False)))
        self.pending_rows += len(quads)
        if self.pending_rows >= max(len(self.quads), _MERGE_ROWS):
            self.flush()

    def flush(self) -> None:
        raise NotImplementedError

    def _tally(self, valid_labels, invalid_labels, new_labels) -> None:
        """Count rows per iteration: valid, holding points, and first valid sightings."""
        count = len(self.tallies["valid"])
        self.tallies["valid"] += np.bincount(valid_labels, minlength=count)
        self.tallies["quads_with_points"] += np.bincount(invalid_labels, minlength=count)
        self.tallies["new_valid"] += np.bincount(new_labels, minlength=count)


class _DistinctQuads(_Distinct):
    """The distinct quads seen so far, each with its first iteration and
    validity, merged from batches of iterations (in iteration order).

    Every quad has one int64 key (:func:`quad_keys`, up to
    :data:`SET_KEY_POINTS` points; beyond, :class:`_LexDistinctQuads`).  The
    rows, first iterations and validity are stored in order of discovery
    (appended); ``keys`` is kept sorted, with ``slot[i]`` the stored row of
    ``keys[i]``, so a merge inserts 12 bytes per new quad, not its row.  A
    batch is merged once it holds as many rows as the distinct set (so memory
    stays about twice the distinct set, not K times an iteration): the batch
    alone is sorted, its distinct keys are looked up in the set by binary
    search, only the new ones are checked for validity (once each, exactly)
    and stored.  Rows and iterations are stored as int32 (point indices below
    2**31): the distinct set, mostly invalid quads, is the largest array of
    the stage.  ``result()`` gives the valid quads in lexicographic row order.
    """

    def __init__(self, ps: PointSet, iterations: int, executor: Executor | None) -> None:
        super().__init__(ps, iterations, executor)
        self.keys = np.zeros(0, dtype=np.int64)
        self.slot = np.zeros(0, dtype=np.int64)
        self.iterations = iterations
        # key * K + iteration fits in int64: one plain sort does the batch
        self.packed = lex_keyed(ps.n) and ps.n**4 * max(iterations, 1) < _PACKED_LIMIT

    def flush(self) -> None:
        if not self.pending:
            return
        if self.packed:
            self._flush_packed()
            return
        clock = time.perf_counter()
        rows = np.concatenate([q for _, q in self.pending])
        label = np.concatenate([np.full(len(q), i, dtype=np.int32) for i, q in self.pending])
        self.pending, self.pending_rows = [], 0
        keys = quad_keys(rows, self.ps.n)
        order = np.argsort(keys)
        ordered = keys[order]
        del keys
        starts, sizes = _runs(ordered)
        # earliest row of each group: rows are in iteration order
        earliest = np.minimum.reduceat(order, starts) if len(order) else order
        distinct = ordered[starts]
        del ordered, starts
        sorted_label = label[order]  # labels in key order, as the groups
        del order
        at, known = self._lookup(distinct)
        self.seconds_dedup += time.perf_counter() - clock
        self._store(
            distinct, at, known, sizes, sorted_label, label[earliest], rows[earliest[~known]]
        )

    def _flush_packed(self) -> None:
        """:meth:`flush` when ``key * K + iteration`` fits in int64 (lexicographic
        keys, n**4 K < 2**63): the batch is one sorted int64 array, without an
        argsort or gathers.  A canonical row is a function of its vertex set
        (one strictly convex cyclic order), so a quad seen in several
        iterations has the same key each time, its smallest packed value holds
        its first iteration, and its row is decoded from the key."""
        clock = time.perf_counter()
        count, n = self.iterations, self.ps.n
        packed = np.concatenate(
            [quad_keys(q, n) * count + i for i, q in self.pending if len(q)]
            or [np.zeros(0, dtype=np.int64)]
        )
        self.pending, self.pending_rows = [], 0
        packed.sort()
        keys = packed // count
        label = (packed - keys * count).astype(np.int32)  # iterations, in key order
        del packed
        starts, sizes = _runs(keys)
        distinct = keys[starts]
        earliest = label[starts]  # first iteration of each distinct key
        del keys, starts
        at, known = self._lookup(distinct)
        rows = lex_rows(distinct[~known], n, self.dtype)
        self.seconds_dedup += time.perf_counter() - clock
        self._store(distinct, at, known, sizes, label, earliest, rows)

    def _lookup(self, distinct: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Where the sorted distinct batch keys go in ``keys``, and which are there."""
        at = np.searchsorted(self.keys, distinct)
        known = np.zeros(len(distinct), dtype=bool)
        inside = at < len(self.keys)
        known[inside] = self.keys[at[inside]] == distinct[inside]
        return at, known

    def _store(
        self,
        distinct: np.ndarray,
        at: np.ndarray,
        known: np.ndarray,
        sizes: np.ndarray,
        key_label: np.ndarray,
        first: np.ndarray,
        rows: np.ndarray,
    ) -> None:
        """Merge a batch of distinct keys: validity of the new ones (``rows``,
        exactly), tallies and storage.  ``sizes``: batch rows per distinct key;
        ``key_label``: the iteration of every batch row, in key order;
        ``first``: the first iteration of each distinct key."""
        clock = time.perf_counter()
        fresh = ~known
        valid = np.empty(len(distinct), dtype=bool)
        valid[known] = self.valid[self.slot[at[known]]]
        valid[fresh] = _empty_all(self.ps, rows, self.executor)
        self.seconds_validity += time.perf_counter() - clock

        clock = time.perf_counter()
        row_valid = np.repeat(valid, sizes)
        self._tally(key_label[row_valid], key_label[~row_valid], first[fresh & valid])
        del row_valid
        where = at[fresh]  # sorted: the new keys are sorted and absent from the set
        stored = len(self.quads)
        new_slots = np.arange(stored, stored + len(where), dtype=np.int64)
        self.keys, self.slot = _merge_sorted(
            (self.keys, self.slot), where, (distinct[fresh], new_slots)
        )
        self.quads = np.concatenate([self.quads, rows])
        self.first = np.concatenate([self.first, first[fresh]])
        self.valid = np.concatenate([self.valid, valid[fresh]])
        self.seconds_dedup += time.perf_counter() - clock

    def result(self) -> tuple[np.ndarray, np.ndarray]:
        """The valid quads (int64, rows in lexicographic order) and their first
        iterations."""
        slot = self.slot[self.valid[self.slot]]  # valid ones, in key order
        quads = self.quads[slot].astype(np.int64)
        first = self.first[slot].astype(np.int64)
        if not lex_keyed(self.ps.n):  # set keys: not in row order
            hi, lo = row_keys(quads, self.ps.n)
            order = np.lexsort((lo, hi))
            quads, first = quads[order], first[order]
        return quads, first


def _merge_sorted(
    arrays: tuple[np.ndarray, ...], where: np.ndarray, values: tuple[np.ndarray, ...]
) -> tuple[np.ndarray, ...]:
    """``np.insert(array, where, value)`` for aligned arrays, positions computed once
    (`where` sorted, as from ``searchsorted``)."""
    old = len(arrays[0])
    total = old + len(where)
    new_positions = where + np.arange(len(where), dtype=np.int64)
    is_new = np.zeros(total, dtype=bool)
    is_new[new_positions] = True
    is_old = ~is_new
    merged = []
    for array, value in zip(arrays, values, strict=True):
        out = np.empty(total, dtype=array.dtype)
        out[new_positions] = value
        out[is_old] = array
        merged.append(out)
    return tuple(merged)


class _LexDistinctQuads(_Distinct):
    """:class:`_DistinctQuads` for point sets too large for an int64 quad key:
    the set is kept in lexicographic row order and re-sorted with each batch.

    A batch is merged once it holds as many rows as the distinct set (so the
    sorting work stays proportional to the rows seen, amortised) and memory
    stays about twice the distinct set, not K times an iteration.  Each new
    distinct quad is checked for validity once, when its batch is merged.
    Rows and iterations are stored as int32 (point indices below 2**31): the
    distinct set, mostly invalid quads, is the largest array of the stage.
    """

    def flush(self) -> None:
        if not self.pending:
            return
        clock = time.perf_counter()
        old = len(self.quads)
        rows = np.concatenate([self.quads] + [q for _, q in self.pending])
        label = np.concatenate(
            [self.first] + [np.full(len(q), i, dtype=np.int32) for i, q in self.pending]
        )
        self.pending, self.pending_rows = [], 0
        hi, lo = row_keys(rows, self.ps.n)
        # stable: known quads (earlier iterations) first, then batch rows in iteration order
        order = np.lexsort((lo, hi))
        hi, lo = hi[order], lo[order]
        head = np.ones(len(order), dtype=bool)
        head[1:] = (hi[1:] != hi[:-1]) | (lo[1:] != lo[:-1])
        del hi, lo
        group = np.cumsum(head, dtype=np.int64) - 1
        heads = order[head]
        known = heads < old
        self.seconds_dedup += time.perf_counter() - clock

        clock = time.perf_counter()
        valid = np.empty(len(heads), dtype=bool)
        valid[known] = self.valid[heads[known]]
        valid[~known] = _empty_all(self.ps, rows[heads[~known]], self.executor)
        self.seconds_validity += time.perf_counter() - clock

        clock = time.perf_counter()
        batch = order >= old  # sorted positions holding rows of this batch
        row_valid = valid[group[batch]]
        row_label = label[order[batch]]
        row_new = head[batch] & row_valid  # first appearance (heads of new groups)
        self._tally(row_label[row_valid], row_label[~row_valid], row_label[row_new])
        self.quads, self.first, self.valid = rows[heads], label[heads], valid
        self.seconds_dedup += time.perf_counter() - clock

    def result(self) -> tuple[np.ndarray, np.ndarray]:
        """The valid quads (int64, rows in lexicographic order) and their first
        iterations."""
        return self.quads[self.valid].astype(np.int64), self.first[self.valid].astype(np.int64)


def _empty_all(ps: PointSet, quads: np.ndarray, executor: Executor | None) -> np.ndarray:
    """Exact emptiness of distinct quads, in chunks through `executor` if given."""
    if executor is None or len(quads) <= _VALIDITY_CHUNK:
        return empty_mask(ps, quads)
    chunks = [(ps, quads[k : k + _VALIDITY_CHUNK]) for k in range(0, len(quads), _VALIDITY_CHUNK)]
    return np.concatenate(list(executor.map(_empty_task, chunks)))


def _empty_task(task: tuple) -> np.ndarray:
    ps, quads = task
    return empty_mask(ps, quads)
