"""The bound certificate's check as an assertion (:mod:`exactquads.bound_certificate`).

>>> grid = [(x, y) for x in range(3) for y in range(3)]
>>> certificate = {
...     "format": "exactquads bound certificate", "claim": {"bound": 4}, "checkable": True,
...     "two_q": 8, "scale": 2, "count_dual": 1, "side_duals": [], "positive_faces": [],
...     "total": 8,
... }  # y = 0, mu = 1/2: B = q = 4
>>> assert_bound_certificate(grid, certificate)
>>> assert_bound_certificate(grid, {**certificate, "total": 6})
Traceback (most recent call last):
...
AssertionError: the bound certificate does not hold: total is 8, not 6
"""

from __future__ import annotations

from typing import Any

__all__ = ["assert_bound_certificate"]


def assert_bound_certificate(points: Any, certificate: Any, *, at_most: int | None = None) -> None:
    """Pass silently iff `certificate` (a dict or a JSON file) proves, exactly
    and without a solver, that no partial convex quadrangulation of `points`
    has more quads than it claims (and at most `at_most`, if given)."""
    from exactquads.bound_certificate import check_bound_certificate

    check = check_bound_certificate(points, certificate)
    if not check.valid:
        raise AssertionError(f"the bound certificate does not hold: {check.message}")
    if at_most is not None and check.bound > at_most:
        raise AssertionError(f"the certificate proves at most {check.bound} quads, not {at_most}")
