"""A certificate anyone can check: no partial convex quadrangulation of S has more than B quads.

:func:`exactquads.optimum.maximum_quadrangulation` proves its bound with
rational duals of the face formulation (its module docstring is the proof);
with ``certificate=True`` it returns them as a JSON-able dict
(:func:`bound_certificate`; ``exactquads optimum --certificate FILE`` writes
it) and :func:`check_bound_certificate` checks them without any solver: it
enumerates every closed-empty triangle and valid quad of S itself
(:func:`exactquads.quads.allquads.empty_faces`) and evaluates the bound in
integers.

The statement checked (:data:`FORMULATION`): every partial convex
quadrangulation of S extends to a tiling x of conv(S) (one 0/1 per face F,
closed-empty triangles and valid quads, every point of S a vertex); every
tiling meets, for every segment a -> b, (faces left of a -> b) - (faces right
of it) = b_ab, which is 1 if a -> b is a counter-clockwise hull edge, -1 if
b -> a is, else 0; and 2 (quads) + (triangles) = 2q = 2n - h - 2.  So for any
duals y (per segment) and mu (the count), with c_F = 1 for quads, 0 for
triangles and w_F = 2 for quads, 1 for triangles,

    quads = sum_F c_F x_F <= sum_ab y_ab b_ab + 2q mu + sum_F max(0, c_F - y.A_F - mu w_F) = B,

A_F holding +1 for each side a -> b of F with F on its left (counter-clockwise
sides).  The certificate stores ``scale`` S and the integers S y, S mu, the
faces of positive reduced cost with S times it, and ``total`` = S B; the
checker recomputes every face's reduced cost, rejects a certificate whose
list or total is not exactly right, and proves floor(B).

Where the optimum's claim rests on a solver's verdict (``proven_by="milp"``:
a larger target declared infeasible by HiGHS), the duals still prove their
own floor(B), which may exceed the claimed bound: the certificate says which
part is not checkable.

Examples
--------
>>> from exactquads.optimum import maximum_quadrangulation
>>> grid = [(x, y) for x in range(3) for y in range(4)]
>>> result = maximum_quadrangulation(grid, start=[], time_limit=30, certificate=True)
>>> check = check_bound_certificate(grid, result.stats["certificate"])
>>> check.valid, check.bound, check.claimed, len(result.quads)
(True, 6, 6, 6)
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.hull import hull
from exactquads.geometry.points import as_point_set

__all__ = [
    "FORMAT",
    "FORMULATION",
    "BoundCheck",
    "bound_certificate",
    "check_bound_certificate",
]

FORMAT = "exactquads bound certificate"
FORMULATION = (
    "Faces F: every closed-empty triangle and valid quad of S (distinct points). Every partial "
    "convex quadrangulation extends to a tiling x in {0,1}^F of conv(S). Every tiling meets, "
    "per segment a->b, sum of x_F over faces left of a->b minus those right of it = b_ab "
    "(1 if a->b is a counter-clockwise hull edge, -1 if b->a is, else 0), and 2 quads + "
    "triangles = 2q = 2n - h - 2. For duals y_ab = side_duals/scale and mu = count_dual/scale, "
    "with c_F = 1 (quad) or 0 (triangle), w_F = 2 or 1 and reduced cost r_F = c_F - "
    "sum over the counter-clockwise sides a->b of F of y_ab - mu w_F: quads <= B = sum y_ab "
    "b_ab + 2q mu + sum_F max(0, r_F); total = scale B, positive_faces lists every face with "
    "r_F > 0 and scale r_F."
)


@dataclass(frozen=True)
class BoundCheck:
    """What :func:`check_bound_certificate` found.

    ``valid``: every statement of the certificate is exactly right and its
    duals prove ``bound`` <= ``claimed``; ``bound`` = floor(B) (None if the
    certificate is malformed or lies); ``checkable``: False where the claim
    rests on a solver's verdict; ``message``: one line saying why.
    """

    valid: bool
    bound: int | None
    claimed: int | None
    checkable: bool
    message: str


def bound_certificate(result: Any, duals: Any = None) -> dict[str, Any]:
    """The certificate of an optimum's bound as a JSON-able dict.

    `result` is :func:`~exactquads.optimum.maximum_quadrangulation`'s answer;
    `duals` the ``(faces, DualBound)`` its bound rests on, or None
    where the bound is floor(q) (then y = 0 and mu = 1/2: every reduced cost
    is at most 0 and B = q).
    """
    ps = result.points
    stats = result.stats
    basis = stats["proof"].get("bound_by", "counting-bound")
    data: dict[str, Any] = {
        "format": FORMAT,
        "version": 1,
        "formulation": FORMULATION,
        "n": ps.n,
        "h": result.h,
        "two_q": 2 * ps.n - result.h - 2,
        "claim": {"quads": len(result.quads), "bound": result.bound, "proven_by": basis},
        "checkable": basis != "milp",
        "not_checkable": None,
        "scale": 2,
        "count_dual": 1,
        "side_duals": [],
        "positive_faces": [],
        "total": 2 * ps.n - result.h - 2,
    }
    if basis == "milp":
        data["not_checkable"] = (
            "the claimed bound rests on HiGHS declaring a larger target infeasible (floating "
            "point, its tolerances); these duals prove only floor(total / scale)"
        )
    if duals is not None:
        faces, dual = duals
        sides = np.flatnonzero(dual.duals[:-1])
        a, b = np.divmod(faces.sides[sides], faces.n)
        positive = np.flatnonzero(dual.reduced > 0)  # triangles' columns first, then quads'
        t = len(faces.triangles)
        rows = ps.original[faces.triangles[positive[positive < t]]].tolist()
        rows += ps.original[faces.quads[positive[positive >= t] - t]].tolist()
        data.update(
            scale=int(dual.scale),
            count_dual=int(dual.duals[-1]),
            side_duals=np.column_stack(
                [ps.original[a], ps.original[b], dual.duals[sides]]
            ).tolist(),
            positive_faces=[
                [*row, r] for row, r in zip(rows, dual.reduced[positive].tolist(), strict=True)
            ],
            total=int(dual.total),
        )
    return data


def check_bound_certificate(points: Any, certificate: Any) -> BoundCheck:
    """Check a bound certificate against the points, exactly and without a solver.

    `certificate` is a dict (:func:`bound_certificate`) or a path to its
    JSON file.  Raises InputError if it is not a certificate at all.
    """
    data = _load(certificate)
    ps = as_point_set(points)
    vertices, boundary = hull(ps)
    claimed, checkable = data["claim"]["bound"], data["checkable"]
    if len(vertices) < 3 or ps.n < 4:
        return BoundCheck(claimed >= 0, 0, claimed, checkable, "no quads: collinear or n < 4")
    two_q = 2 * ps.n - len(boundary) - 2
    if data["two_q"] != two_q:
        return BoundCheck(False, None, claimed, checkable, f"2q is {two_q}, not {data['two_q']}")
    scale, mu = data["scale"], data["count_dual"]
    keys, duals = _side_duals(ps, data["side_duals"])
    total = mu * two_q + _hull_sum(ps.n, boundary, keys, duals)
    listed = _listed(ps, data.get("positive_faces", []))
    if len(keys) or 2 * mu < scale:  # else every c_F - mu w_F <= 0: no face to price
        found = _positive_faces(ps, keys, duals, scale, mu)
        if found != listed:
            missing = sorted(set(found) - set(listed))
            what = f"face {missing[0]} is left out" if missing else "a face's reduced cost is wrong"
            return BoundCheck(False, None, claimed, checkable, f"positive_faces: {what}")
        total += sum(found.values())
    elif listed:
        return BoundCheck(False, None, claimed, checkable, "positive_faces: no face is positive")
    if total != data["total"]:
        return BoundCheck(False, None, claimed, checkable, f"total is {total}, not {data['total']}")
    bound = total // scale
    if bound <= claimed:
        return BoundCheck(True, bound, claimed, checkable, f"proven: at most {bound} quads")
    return BoundCheck(
        False, bound, claimed, checkable,
        f"the duals prove at most {bound} quads, not the claimed {claimed}"
        + ("" if checkable else f" ({data['not_checkable']})"),
    )  # fmt: skip


def _load(certificate: Any) -> dict[str, Any]:
    if isinstance(certificate, dict):
        data = certificate
    else:
        try:
            data = json.loads(Path(certificate).read_text())
        except (OSError, ValueError) as error:
            raise InputError(f"bound certificate {certificate}: {error}") from None
    wanted = ("claim", "checkable", "two_q", "scale", "count_dual", "side_duals")
    if (
        not isinstance(data, dict)
        or data.get("format") != FORMAT
        or any(k not in data for k in wanted)
    ):
        raise InputError(f"not an {FORMAT} (format, {', '.join(wanted)})")
    if not isinstance(data["scale"], int) or data["scale"] <= 0:
        raise InputError(
            f"bound certificate: scale must be a positive integer, got {data['scale']!r}"
        )
    claim = data["claim"]
    if not isinstance(claim, dict) or not isinstance(claim.get("bound"), int):
        raise InputError(f"bound certificate: claim must hold an integer bound, got {claim!r}")
    return data


def _listed(ps, rows) -> dict[tuple[int, ...], int]:
    """The certificate's positive faces: sorted distinct vertices -> scale * r_F."""
    listed = {}
    for row in rows:
        if len(row) not in (4, 5) or not all(isinstance(v, int) for v in row):
            raise InputError(
                f"bound certificate: a positive face is [vertices..., integer], got {row!r}"
            )
        if not all(0 <= v < ps.n_input for v in row[:-1]):
            raise InputError(f"bound certificate: face {row[:-1]} names no points of these")
        listed[tuple(sorted(int(ps.inverse[v]) for v in row[:-1]))] = row[-1]
    return listed


def _side_duals(ps, rows) -> tuple[np.ndarray, list[int]]:
    """Sorted segment keys low * n + high (distinct points) and each one's dual
    for the orientation low -> high (Python ints)."""
    merged: dict[int, int] = {}
    for row in rows:
        if len(row) != 3 or not all(isinstance(v, int) for v in row):
            raise InputError(f"bound certificate: a side dual is [a, b, integer], got {row!r}")
        a, b = (int(ps.inverse[v]) if 0 <= v < ps.n_input else -1 for v in row[:2])
        if a < 0 or b < 0 or a == b:
            raise InputError(f"bound certificate: side {row[:2]} is not a segment of the points")
        key = min(a, b) * ps.n + max(a, b)
        merged[key] = merged.get(key, 0) + (row[2] if a < b else -row[2])
    keys = np.array(sorted(merged), dtype=np.int64)
    return keys, [merged[k] for k in keys.tolist()]


def _hull_sum(n: int, boundary: np.ndarray, keys: np.ndarray, duals: list[int]) -> int:
    """sum_ab y_ab b_ab: the duals of the counter-clockwise hull edges."""
    total = 0
    for a, b in zip(boundary.tolist(), np.roll(boundary, -1).tolist(), strict=True):
        where = int(np.searchsorted(keys, min(a, b) * n + max(a, b)))
        if where < len(keys) and keys[where] == min(a, b) * n + max(a, b):
            total += duals[where] if a < b else -duals[where]
    return total


def _positive_faces(ps, keys, duals, scale, mu) -> dict[tuple[int, ...], int]:
    """Every face whose reduced cost scale * r_F is positive, by sorted vertices."""
    from exactquads.quads.allquads import empty_faces

    found: dict[tuple[int, ...], int] = {}
    small = max([abs(v) for v in duals] + [abs(mu), scale]) < 2**58  # 4 sides + 2 terms < 2**63
    values = np.array(duals + [0], dtype=np.int64 if small else object)  # else Python ints
    for faces, gain in zip(empty_faces(ps.distinct_view, max_points=ps.n), (0, 1), strict=True):
        ahead = np.roll(faces, -1, axis=1)
        key = np.minimum(faces, ahead) * ps.n + np.maximum(faces, ahead)
        where = np.searchsorted(keys, key).clip(0, len(keys))
        known = where < len(keys)
        known[known] = keys[where[known]] == key[known]
        where[~known] = len(keys)  # the appended 0
        signed = values[where] * np.where(faces < ahead, 1, -1)
        reduced = scale * gain - signed.sum(axis=1) - mu * (1 + gain)
        for k in np.flatnonzero(reduced > 0).tolist():
            found[tuple(sorted(faces[k].tolist()))] = int(reduced[k])
    return found
