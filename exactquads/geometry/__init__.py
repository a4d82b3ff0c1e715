"""Exact plane geometry: points, the exact kernel, predicates, the exact sweep.

The bottom layer: it imports nothing else of the package but
:mod:`exactquads.errors`, and never CGAL.

- :mod:`~exactquads.geometry.points`: parsing and exact normalisation
  (:class:`~exactquads.geometry.points.PointSet`), caller <-> row indices;
- :mod:`~exactquads.geometry.kernel`: the arithmetic routes and their proofs;
- :mod:`~exactquads.geometry.image`: the float64 image CGAL sees, for any magnitude;
- :mod:`~exactquads.geometry.predicates`: orientation, convex position,
  segment relation, on the exact kernel;
- :mod:`~exactquads.geometry.hull`: the exact convex hull and its boundary count;
- :mod:`~exactquads.geometry.sweep`: exact Bentley-Ottmann over segments;
- :mod:`~exactquads.geometry.triangulation`: an exact constrained triangulation.
"""

from exactquads._lazy import lazy_modules

__getattr__, __dir__ = lazy_modules(
    __name__,
    ("points", "kernel", "image", "predicates", "hull", "sweep", "triangulation"),
    globals(),
)
