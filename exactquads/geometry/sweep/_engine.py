"""The Bentley–Ottmann loop on integer segments (de Berg et al., section 2.1).

At each event point ``p`` (in x-then-y order) the segments of the status
through ``p`` are found as one contiguous run by a single bisection, taken
out, reported together with the segments starting at ``p`` and the
zero-length segments at ``p``, and those continuing past ``p`` are put back
ordered just after ``p``; then the two new neighbour pairs at the ends of
the run are tested for a proper crossing ahead.  Finding the run from the
status, instead of remembering which pairs were seen to cross, is what
keeps concurrent bundles, endpoints inside other segments and collinear
overlaps right.

Pairs are reported at their first common point in sweep order, exactly once:
a pair of different directions at its only common point; a collinear pair at
the point where the later of the two starts (an overlap, or a touch when the
other ends there).  The work is ``O((s + i) log s + k)`` for ``s`` segments,
``i`` event points and ``k`` reported incidences and pairs.
"""

from __future__ import annotations

from heapq import heappop
from math import gcd

from sortedcontainers import SortedList

from exactquads.geometry.predicates import Relation
from exactquads.geometry.sweep._events import crossing_event, initial_events
from exactquads.geometry.sweep._status import StatusKey, SweepPosition

__all__ = ["sweep"]

CROSS, TOUCH, OVERLAP = Relation.CROSS, Relation.TOUCH, Relation.OVERLAP

# kinds of a segment at an event point
_INTERIOR, _ENDS, _STARTS, _POINT = 0, 1, 2, 3


def sweep(rows: list[tuple[int, int, int, int]]) -> tuple[list, list, dict[str, int]]:
    """Run the sweep over integer segments ``(x1, y1, x2, y2)``.

    Returns
    -------
    points : list of (key, rows)
        Event points on two or more segments, in sweep order, with the sorted
        rows through them; ``key`` is ``(xn, yn, d)``, the point ``(xn / d, yn / d)``.
    pairs : list of (i, j, relation, start, end)
        ``i < j``, sorted; ``relation`` a :class:`~exactquads.geometry.predicates.Relation`
        and ``start``, ``end`` are the keys of the common part's endpoints.
    stats : dict
        ``events`` processed and ``crossings`` queued.
    """
    position = SweepPosition()
    lefts, rights, keys, directions = _segments(rows, position)
    records, heap = initial_events(lefts, rights)
    initial = len(records)

    status = SortedList()
    bisect_left, add, pop = status.bisect_left, status.add, status.pop
    probe = StatusKey(-1, 0, 0, 0, 0, position)
    points: list = []
    pairs: list = []
    append_pair = pairs.append
    stamp = 0
    while heap:
        event = heappop(heap)
        xn, yn, d, starts, zeros = event.xn, event.yn, event.d, event.starts, event.zeros
        key = (xn, yn, d)
        stamp += 1
        position.stamp = probe.stamp = stamp
        position.xn, position.yn, position.d = xn, yn, d

        # the run of status segments through p
        start = bisect_left(probe)
        run: list[StatusKey] = []
        if start < len(status):
            for k in status.islice(start):
                if k.dx * (yn - k.ay * d) - k.dy * (xn - k.ax * d):
                    break
                run.append(k)
            for _ in run:
                pop(start)  # one at a time: slice deletion may re-sort the rest

        # continuing (interior) and ending segments
        if d == 1 and run:
            members = []
            continuing = []
            for k in run:
                if rights[k.index] == key:
                    members.append((k.index, _ENDS))
                else:
                    members.append((k.index, _INTERIOR))
                    continuing.append(k)
        else:
            members = [(k.index, _INTERIOR) for k in run]
            continuing = run
        if starts:
            members.extend((index, _STARTS) for index in starts)
        if zeros:
            members.extend((index, _POINT) for index in zeros)

        count = len(members)
        if count > 1:
            points.append((key, sorted(index for index, _ in members)))
            if len({directions[index] for index, _ in members}) == count:
                # the usual case: no two collinear, every pair meets only here
                for a in range(count - 1):
                    first, first_kind = members[a]
                    for b in range(a + 1, count):
                        second, second_kind = members[b]
                        relation = CROSS if first_kind == second_kind == _INTERIOR else TOUCH
                        if first < second:
                            append_pair((first, second, relation, key, key))
                        else:
                            append_pair((second, first, relation, key, key))
            else:
                _collinear_pairs(members, directions, rights, key, append_pair)

        # put back the continuing segments and insert the starting ones
        inserted = len(continuing) + len(starts)
        for k in continuing:
            k.stamp = stamp
            add(k)
        for index in starts:
            k = keys[index]
            k.stamp = stamp
            add(k)

        # new neighbours at the ends of the run
        size = len(status)
        if inserted:
            if start > 0:
                _check(status[start - 1], status[start], records, heap)
            if start + inserted < size:
                _check(status[start + inserted - 1], status[start + inserted], records, heap)
        elif 0 < start < size:
            _check(status[start - 1], status[start], records, heap)

    pairs.sort()
    stats = {"events": stamp, "crossings": len(records) - initial}
    return points, pairs, stats


def _segments(rows: list[tuple[int, int, int, int]], position: SweepPosition) -> tuple:
    """Per segment, left to right: its left and right endpoints (homogeneous, d = 1),
    its status key, and a direction id shared exactly by parallel segments (a
    zero-length segment gets one of its own: it is collinear with nothing)."""
    lefts: list[tuple[int, int, int]] = []
    rights: list[tuple[int, int, int]] = []
    keys: list[StatusKey] = []
    directions: list[int] = []
    direction_ids: dict[tuple[int, int], int] = {}
    for index, (x1, y1, x2, y2) in enumerate(rows):
        if (x2, y2) < (x1, y1):
            x1, y1, x2, y2 = x2, y2, x1, y1
        lefts.append((x1, y1, 1))
        rights.append((x2, y2, 1))
        dx, dy = x2 - x1, y2 - y1
        if dx == 0 and dy == 0:
            directions.append(-1 - index)
        else:
            common = gcd(dx, dy)
            directions.append(direction_ids.setdefault((dx // common, dy // common), index))
        keys.append(StatusKey(index, x1, y1, dx, dy, position))
    return lefts, rights, keys, directions


def _check(below: StatusKey, above: StatusKey, records: dict, heap: list) -> None:
    """Queue the proper crossing of two neighbours if it lies ahead of the sweep."""
    adx, ady, bdx, bdy = below.dx, below.dy, above.dx, above.dy
    turn = adx * bdy - ady * bdx
    if turn >= 0:  # parallel, or diverging to the right: any crossing is behind
        return
    ax, ay = below.ax, below.ay
    ex, ey = above.ax - ax, above.ay - ay
    # side of above's left endpoint w.r.t. below, and of below's left w.r.t. above
    side = adx * ey - ady * ex
    if not 0 < side < -turn:
        return
    along = bdy * ex - bdx * ey  # cross(above.left - below.left, above direction)
    if not turn < along < 0:
        return
    # the point below.left + (along / turn) * below.direction
    den, num = -turn, -along
    crossing_event(records, heap, ax * den + num * adx, ay * den + num * ady, den)


def _collinear_pairs(members, directions, rights, key, append_pair) -> None:
    """Pairs at an event point where some segments through it are collinear."""
    groups: dict[int, list] = {}
    for member in members:
        groups.setdefault(directions[member[0]], []).append(member)
    lines = list(groups.values())
    for g, group in enumerate(lines):
        for other_group in lines[g + 1 :]:
            for first, first_kind in group:
                for second, second_kind in other_group:
                    relation = CROSS if first_kind == second_kind == _INTERIOR else TOUCH
                    if first < second:
                        append_pair((first, second, relation, key, key))
                    else:
                        append_pair((second, first, relation, key, key))
        if len(group) < 2:
            continue
        # on one line, a pair is new here only if one of the two starts here
        starting = [member for member in group if member[1] == _STARTS]
        for s, (first, _) in enumerate(starting):
            later = starting[s + 1 :]
            for second, second_kind in later + [m for m in group if m[1] != _STARTS]:
                if second_kind == _ENDS:
                    pair = (key, key)
                    relation = TOUCH
                else:
                    pair = (key, min(rights[first], rights[second]))
                    relation = OVERLAP
                if first < second:
                    append_pair((first, second, relation, *pair))
                else:
                    append_pair((second, first, relation, *pair))
