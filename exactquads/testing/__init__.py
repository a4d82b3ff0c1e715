"""Test helpers for code that quadrangulates, meshes, triangulates or intersects segments.

The exact checkers of exactquads as assertions, in the style of
:mod:`numpy.testing`: each passes silently on a right answer and raises
:class:`AssertionError` naming the first problems (their kind, the rows of
the answer and the points or segments involved, quoted as the caller passed
them) and ending with a snippet that rebuilds the input exactly and re-runs
the check (docs/testing.md).

- :func:`assert_valid_quadrangulation`: a partial convex quadrangulation
  (:func:`exactquads.certify`);
- :func:`assert_valid_mesh`: quads and triangles forming a conforming mesh of
  the convex hull (:func:`exactquads.certify` in mesh mode);
- :func:`assert_valid_triangulation`: a triangulation of the points;
- :func:`assert_segment_intersections`: a list of intersecting segment pairs
  and their relations (the exact sweep :mod:`exactquads.geometry.sweep`);
- :func:`convex_hull`: the exact hull, as indices into the points;
- :func:`time_limited`: the code under test run with a time limit, so a hang
  fails (:mod:`exactquads.testing.timeguard`).

:mod:`exactquads.testing.strategies` holds hypothesis strategies for the
inputs that break float64 code (it needs the extra ``exactquads[testing]``;
importing this module does not import hypothesis, CGAL or the pipeline).

A wrong answer (including rows that are not index rows, ragged or of the
wrong length) fails the assertion, naming the row; points or segments that
cannot be read raise :class:`~exactquads.errors.InputError`, since then the
test, not the answer, is wrong.  Flat and tiny sets: see
:mod:`exactquads.testing.assertions`.

Examples
--------
>>> square = [(0, 0), (4, 0), (4, 4), (0, 4), (1, 2)]
>>> assert_valid_quadrangulation(square, [[0, 1, 2, 4]])
>>> assert_valid_quadrangulation(square, [[0, 1, 2, 3]])
Traceback (most recent call last):
...
AssertionError: Not a valid partial convex quadrangulation of 5 points (1 quad)
1 problem: point_inside 1
 point_inside: point 4 is inside quad row 0
    quad row 0 = [0, 1, 2, 3]: (0, 0) (4, 0) (4, 4) (0, 4)
    point 4 = (1, 2)
Reproduce with:
from exactquads.testing import assert_valid_quadrangulation
points = [(0, 0), (4, 0), (4, 4), (0, 4), (1, 2)]
quads = [[0, 1, 2, 3]]
assert_valid_quadrangulation(points, quads)
>>> assert_valid_quadrangulation(square, [[0, 1, 2]])
Traceback (most recent call last):
...
AssertionError: Not a valid partial convex quadrangulation of 5 points (1 quad)
1 problem: bad_shape 1
 bad_shape: quad row 0 does not have 4 point indices
    quad row 0 = [0, 1, 2]: (0, 0) (4, 0) (4, 4)
...
>>> segments = [[0, 0, 2, 2], [0, 2, 2, 0]]
>>> assert_segment_intersections(segments, [(0, 1, "cross")])
>>> assert_segment_intersections(segments, [(0, 1, "touch")])
Traceback (most recent call last):
...
AssertionError: Wrong intersections of 2 segments (the exact sweep finds 1 pair, 1 claimed)
1 problem: wrong_relation 1
 wrong_relation: claim row 0 says segments 0 and 1 touch; they cross at (1, 1)
    segment 0 = (0, 0)-(2, 2)
    segment 1 = (0, 2)-(2, 0)
...
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from exactquads.testing.assertions import (
    SHOWN,
    assert_segment_intersections,
    assert_valid_mesh,
    assert_valid_quadrangulation,
    assert_valid_triangulation,
    convex_hull,
)
from exactquads.testing.reproduce import literal
from exactquads.testing.timeguard import TimeLimitExceeded, time_limited

__all__ = [
    "SHOWN",
    "TimeLimitExceeded",
    "assert_segment_intersections",
    "assert_valid_mesh",
    "assert_valid_quadrangulation",
    "assert_valid_triangulation",
    "convex_hull",
    "literal",
    "time_limited",
]


def __getattr__(name: str) -> Any:
    if name == "strategies":  # hypothesis only when asked for
        return import_module("exactquads.testing.strategies")
    raise AttributeError(f"module 'exactquads.testing' has no attribute {name!r}")
