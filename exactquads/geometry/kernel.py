"""The exact arithmetic kernel: which number type evaluates a predicate exactly, and why.

The kernel's routes and their proofs
====================================

Every geometric decision in exactquads (does a turn go left, does a point
lie in a quad, do two edges cross, which pair of points is closest) is the
sign or the value of a small integer polynomial in the point coordinates.
:func:`exactquads.geometry.points.as_point_set` puts every input on a
common integer grid with all coordinates ``>= 0``, so the only question left
is which number type computes that polynomial without a wrong digit.  This
module answers it, once, for the whole package; every other module asks it
(:func:`route_for`, :func:`orient2d_route`) instead of carrying its own
threshold.

The bound
---------
Write the polynomial as a sum of at most ``t`` *terms* ``+-f_1 f_2 ... f_d``
(degree ``d``), each *factor* an integer with ``|f| < B``.  A coordinate in
``[0, B)`` is such a factor, and so is the difference of two of them.  Then
``|f_1 ... f_d| <= (B - 1)**d < B**d``, and the value, like every partial
sum and partial product met while evaluating it in any order, has magnitude
below the *value bound* ``t * B**d`` (:func:`value_bound`).  A factor that
is a sum of k such differences (a doubled midpoint minus a doubled vertex)
splits its term into k terms; the sums it passes through stay below
``k * B``, far below the value bound.

Examples of the polynomials in the package, all of degree 2:

==========================================  =====  ======================
polynomial                                  terms  where
==========================================  =====  ======================
orient2d (b - a) x (c - a)                  2      predicates, graph
edge test ex py - ey px >= ex vy - ey vx    2      validity (two sides)
area of 123 as d023 - d013 + d012           6      classification
crossing: (s_f against e) + d_e x d_f       4      graph
midpoint test, doubled midpoint             4      graph.diagonal_cliques
squared distance dx**2 + dy**2              2      closest_pair
==========================================  =====  ======================

The routes
----------
``Route.FLOAT64`` when ``t * B**d <= 2**53``.
    float64 holds every integer of magnitude at most 2**53, and IEEE 754
    rounds every +, - and * correctly: an exact result that is representable
    is returned unchanged.  The coordinates (below B <= 2**53) are exact
    floats, and by induction over the evaluation every intermediate is an
    integer below the value bound, hence representable, hence exact.
    Fastest on current CPUs (float multiplication vectorises, int64 does
    not).

``Route.INT64`` when ``t * B**d <= 2**63``.
    Every intermediate is an integer of magnitude below 2**63, that is at
    most 2**63 - 1: int64 never wraps, so its arithmetic is integer
    arithmetic.  The routes are nested: what FLOAT64 evaluates exactly,
    INT64 does too, so code that only has an int64 path tests
    ``route is not Route.PYTHON``.

``Route.PYTHON`` otherwise.
    Python ints (numpy object arrays): exact at any size, about five to ten
    times slower per operation.

For orientation signs there is a cheaper way past int64: a floating-point
*filter* (:func:`orient2d_filtered`).  The determinant is evaluated in
float64 together with a bound on its rounding error; where ``|det| > bound``
the float sign is the exact sign, and only the undecided triples (nearly
collinear, or overflowing to inf / nan, which never compare as certain) go
to Python ints.

``Route.FILTERED``: coordinates below 2**53, so their float64 copies are exact.
    With ``left = (bx - ax)(cy - ay)`` and ``right = (by - ay)(cx - ax)``
    evaluated in float64, Shewchuk ("Adaptive precision floating-point
    arithmetic and fast robust geometric predicates", DCG 18, 1997) proves
    ``|det_float - det| <= (3 + 16 eps) eps (|left| + |right|)`` with
    ``eps = 2**-53`` (:data:`CCW_ERRBOUND_A`; the bound is itself computed in
    floats, and the constant's slack covers that rounding).

``Route.ROUNDED``: coordinates of any size, their float64 copies rounded to nearest.
    Each copy is off by at most ``u = 2**-53`` times itself.  With
    ``S = bx + ax``, ``T = cy + ay``, ``S' = by + ay``, ``T' = cx + ax`` (all
    ``>= 0``), the float differences are off by at most ``2u(1+u) S`` (and so
    on), each product by ``5u(1+u)**2 S T``, and the final subtraction adds
    ``u(|left| + |right|)``: in all at most ``6u(1+u)**3 (S T + S' T')``,
    which :data:`ROUNDED_ERRBOUND` ``= 8u`` times that sum, computed in
    floats, exceeds.

``Route.ROUNDED`` with scaled copies: coordinates of 2**500 and more.
    Their float64 copies would overflow, or their products would, so the
    copies are ``x / 2**s`` correctly rounded (:func:`scaled_floats`, Python's
    true division of ints rounds correctly), with ``s`` the bits that bring
    the largest coordinate below 2**500.  Scaling by a power of two leaves
    the proof above intact (each copy off by at most ``u`` times itself, the
    determinant that of the scaled points, ``det / 4**s``), but for copies
    that underflow: those are off by at most 2**-1074, which moves each
    product of differences (at most 2**501 each) by less than 2**-570;
    ``ROUNDED_SLACK = 2**-500`` added to the bound covers it.  Products of
    Python ints then run only for the undecided triples (a product of two
    13,000-bit ints costs some 0.5 ms).

The coordinate classes of a point set
-------------------------------------
:class:`~exactquads.geometry.points.PointSet` flags two classes once, when
the points are read, so the hottest predicate needs no scan of the points:

* ``int64_safe``: coordinates below :data:`INT64_COORDINATES` = 2**30.
  ``route_for(2**30, terms=8)`` is INT64 (8 * 2**60 = 2**63), so *every*
  degree-2 polynomial of at most 8 terms is exact in int64 there; orient2d
  (2 terms) takes the int64 route.
* ``float_exact``: coordinates below :data:`FLOAT_COORDINATES` = 2**53, the
  float64 copies are exact: orient2d takes the FILTERED route, else ROUNDED.

The other modules evaluate their own polynomial with the route
``route_for(coordinate_bound(ps.ints), terms)`` gives for its term count.
Every route is exact, so the choice only changes the speed, never an
answer; ``tests/test_kernel.py`` checks each bound at and just past its
threshold against Python ints.

Examples
--------
>>> route_for(2**26, terms=2)  # 2 * 2**52 = 2**53
<Route.FLOAT64: 'float64'>
>>> route_for(2**26 + 1, terms=2)
<Route.INT64: 'int64'>
>>> route_for(2**31 + 1, terms=2)
<Route.PYTHON: 'python'>
>>> import numpy as np
>>> rows = np.array([[0, 0], [4, 0], [1, 1]])
>>> det, bound = orient2d_filtered(*(rows[[i]].astype(float) for i in range(3)), Route.FILTERED)
>>> float(det[0]), bool(abs(det[0]) > bound[0])
(4.0, True)
"""

from __future__ import annotations

from enum import Enum

import numpy as np

__all__ = [
    "FLOAT_COORDINATES",
    "INT64_COORDINATES",
    "Route",
    "coordinate_bound",
    "orient2d_filtered",
    "orient2d_int64",
    "orient2d_python",
    "orient2d_route",
    "route_for",
    "scaled_floats",
    "sign",
    "value_bound",
]

#: float64 holds every integer of magnitude at most this.
FLOAT64_INTEGERS = 2**53
#: int64 holds every integer of magnitude below this.
INT64_LIMIT = 2**63
#: ``PointSet.int64_safe``: below it every degree-2 polynomial of 8 terms fits int64.
INT64_COORDINATES = 2**30
#: ``PointSet.float_exact``: below it the float64 copies of coordinates are exact.
FLOAT_COORDINATES = FLOAT64_INTEGERS
#: Shewchuk's ccwerrboundA = (3 + 16 eps) eps, eps = 2**-53 (route FILTERED).
CCW_ERRBOUND_A = (3.0 + 16.0 * 2.0**-53) * 2.0**-53
#: Error bound factor when the float copies are themselves rounded (route ROUNDED).
ROUNDED_ERRBOUND = 8.0 * 2.0**-53


class Route(Enum):
    """How a polynomial in the coordinates is evaluated exactly (see the module)."""

    FLOAT64 = "float64"  # exact float64: every value an integer of magnitude <= 2**53
    INT64 = "int64"  # exact int64: every value below 2**63
    FILTERED = "filtered"  # orient2d: exact float copies, Shewchuk's bound, then Python ints
    ROUNDED = "rounded"  # orient2d: rounded float copies, ROUNDED_ERRBOUND, then Python ints
    PYTHON = "python"  # Python ints on object arrays


def value_bound(bound: int, terms: int, degree: int = 2) -> int:
    """Bound on the magnitude of a sum of `terms` products of `degree` factors,
    each factor an integer of magnitude below `bound` (and of every partial
    sum or product of it)."""
    return terms * bound**degree


def route_for(bound: int, terms: int, degree: int = 2) -> Route:
    """The cheapest exact route (FLOAT64, INT64 or PYTHON) for a polynomial of
    `terms` terms of `degree` factors, each of magnitude below `bound`."""
    top = value_bound(bound, terms, degree)
    if top <= FLOAT64_INTEGERS:
        return Route.FLOAT64
    if top <= INT64_LIMIT:
        return Route.INT64
    return Route.PYTHON


def coordinate_bound(ints: np.ndarray) -> int:
    """Exclusive bound on normalised coordinates (all >= 0): the largest plus one.
    It bounds their differences too."""
    return int(ints.max()) + 1 if ints.size else 1


def orient2d_route(points) -> Route:
    """Route of orientation signs for a PointSet, from its coordinate classes:
    INT64, FILTERED or ROUNDED."""
    if points.int64_safe:
        return Route.INT64
    return Route.FILTERED if points.float_exact else Route.ROUNDED


def sign(values: np.ndarray) -> np.ndarray:
    """Signs (int8) of numeric or object (Python int) values."""
    if values.dtype == object:
        return (values > 0).astype(np.int8) - (values < 0).astype(np.int8)
    return np.sign(values).astype(np.int8)


def orient2d_int64(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """(B - A) x (C - A) of int64 rows (..., 2), exact for coordinates below
    2**31 (2 terms); overwrites B and C to save copies."""
    B -= A
    C -= A
    det = B[..., 0] * C[..., 1]
    det -= B[..., 1] * C[..., 0]
    return det


def orient2d_python(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """(B - A) x (C - A) in the arrays' own arithmetic (Python ints on object rows)."""
    B = B - A
    C = C - A
    return B[..., 0] * C[..., 1] - B[..., 1] * C[..., 0]


#: Scaled float copies keep every coordinate below this (see the module).
SCALED_LIMIT = 2**500
#: Absolute slack of the ROUNDED bound for scaled copies (underflow; see the module).
ROUNDED_SLACK = 2.0**-500


def scaled_floats(ints: np.ndarray) -> np.ndarray:
    """float64 copies of non-negative integer coordinates for route ROUNDED:
    as they are below :data:`SCALED_LIMIT`, else each ``x / 2**s`` correctly
    rounded, ``s`` the bits that bring the largest below it (see the module)."""
    top = int(ints.max()) if ints.size else 0
    shift = max(top.bit_length() - (SCALED_LIMIT.bit_length() - 1), 0)
    if not shift:
        return ints.astype(np.float64)
    scale = 1 << shift
    values = [int(v) / scale for v in ints.ravel().tolist()]
    return np.array(values, dtype=np.float64).reshape(ints.shape)


def filtered_difference(left: np.ndarray, right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``left - right`` and Shewchuk's bound on its error, for float products
    of differences of exact float coordinates (route FILTERED): the sign of
    the result is exact wherever its magnitude exceeds the bound."""
    det = left - right
    bound = np.abs(left)
    bound += np.abs(right)
    bound *= CCW_ERRBOUND_A
    return det, bound


def orient2d_filtered(
    A: np.ndarray, B: np.ndarray, C: np.ndarray, route: Route
) -> tuple[np.ndarray, np.ndarray]:
    """Float determinant (B - A) x (C - A) of float64 rows (..., 2) and a bound
    on its error (route FILTERED or ROUNDED, see the module); overwrites B and
    C.  inf or nan (overflow) never passes ``abs(det) > bound``."""
    if route is Route.FILTERED:
        B -= A
        C -= A
        return filtered_difference(B[..., 0] * C[..., 1], B[..., 1] * C[..., 0])
    with np.errstate(over="ignore", invalid="ignore"):
        S, T = B[..., 0] + A[..., 0], C[..., 1] + A[..., 1]
        S2, T2 = B[..., 1] + A[..., 1], C[..., 0] + A[..., 0]
        bound = S * T
        bound += S2 * T2
        bound *= ROUNDED_ERRBOUND
        bound += ROUNDED_SLACK
        B -= A
        C -= A
        det = B[..., 0] * C[..., 1] - B[..., 1] * C[..., 0]
    return det, bound
