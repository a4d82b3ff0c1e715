"""The float64 image of a point set that CGAL sees, for inputs of any magnitude.

CGAL only *proposes* candidates (tetrahedra, triangles); every one is re-checked
exactly on the integer coordinates of :class:`~exactquads.geometry.points.PointSet`.
So CGAL may see any image of the points, as long as distinct points stay
distinct (a merged vertex loses its row) and the image is close enough to the
real geometry to propose good candidates. Four images, tried in order:

- ``"exact"``: every integer coordinate is below 2**53, so its float64 is the
  integer itself and CGAL sees the true points;
- ``"rounded"``: the nearest float64 of each coordinate, if all are below
  2**200 and no two distinct points round to the same pair (each is within a
  relative 2**-53 of the point).  The bound keeps every float CGAL and the
  lifting derive from the image finite and in its fast range: heights of the
  size of the closest-pair distance, and lifted predicates of degree up to 5
  (2**1000 < 2**1024); coordinates of 2**600 used to give an infinite height
  interval;
- ``"scaled"``: the coordinates shifted right by the k bits that bring the
  largest below 2**53 (``x >> k``, exact on integers): the points up to a
  rounding of 2**k, if no two distinct points collide;
- ``"ranks"``: each coordinate replaced by its rank among the distinct values
  of that axis. Always injective (distinct points differ in some coordinate),
  order-preserving along each axis, but not shape-preserving: the candidates
  are still valid (re-checked exactly), only fewer or different.

Every image is a float64 array of integers (below 2**53 but for "rounded",
whose floats of 2**53 and more are integers too), so CGAL's vertices map back
to rows by exact integer keys.

Examples
--------
>>> from exactquads.geometry.points import as_point_set
>>> image = float_image(as_point_set([(0, 0), (2**60, 0), (2**60 + 1, 0), (0, 2**60)]))
>>> image.kind, image.coordinates.tolist()  # 2**60 + 1 rounds to 2**60 as a double
('ranks', [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0]])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from exactquads.geometry.kernel import FLOAT_COORDINATES
from exactquads.geometry.points import PointSet

__all__ = ["ROUNDED_LIMIT", "FloatImage", "float_image"]

ImageKind = Literal["exact", "rounded", "scaled", "ranks"]
#: The "rounded" image only below this (see the module).
ROUNDED_LIMIT = 2.0**200


@dataclass(frozen=True, eq=False)
class FloatImage:
    """What CGAL triangulates: (n, 2) float64 integers, one row per point.

    ``kind`` says how faithful it is ("exact", "rounded", "scaled" or "ranks",
    see the module); ``shift`` is the k of "scaled" (the image is the grid
    shifted right by k bits), 0 for the others.
    """

    coordinates: np.ndarray
    kind: ImageKind
    shift: int = 0

    @property
    def exact(self) -> bool:
        """True iff CGAL sees the true points (its predicates then decide on them)."""
        return self.kind == "exact"


def float_image(ps: PointSet) -> FloatImage:
    """The most faithful injective float64 image of `ps` (see the module)."""
    if ps.float_exact:
        return FloatImage(ps.floats, "exact")
    if (
        np.abs(ps.floats).max(initial=0.0) < ROUNDED_LIMIT
        and len(np.unique(ps.floats, axis=0)) == ps.n
    ):
        return FloatImage(ps.floats, "rounded")
    top = max(int(ps.ints[:, 0].max()), int(ps.ints[:, 1].max())) if ps.n else 0
    shift = max(top.bit_length() - (FLOAT_COORDINATES.bit_length() - 1), 0)
    if ps.ints.dtype == object:
        scaled = np.array([[x >> shift, y >> shift] for x, y in ps.ints.tolist()], dtype=np.int64)
    else:
        scaled = ps.ints >> shift
    scaled = scaled.reshape(-1, 2)
    if len(np.unique(scaled, axis=0)) == ps.n:
        return FloatImage(scaled.astype(np.float64), "scaled", shift)
    ranks = np.column_stack([np.unique(column, return_inverse=True)[1] for column in ps.ints.T])
    return FloatImage(ranks.reshape(-1, 2).astype(np.float64), "ranks")
