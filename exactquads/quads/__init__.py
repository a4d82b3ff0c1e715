"""The pieces of a quadrangulation: liftings, candidates, validity, the graph, metrics.

- :mod:`~exactquads.quads.lifting`: random heights and CGAL (the only module
  importing CGAL);
- :mod:`~exactquads.quads.candidates`: candidate sources (projected tetrahedra,
  Delaunay pairs, all valid quads);
- :mod:`~exactquads.quads.allquads`: every valid quad of a small set;
- :mod:`~exactquads.quads.validity`: exact emptiness and strict convexity;
- :mod:`~exactquads.quads.graph`: the exact intersection graph of quads;
- :mod:`~exactquads.quads.metrics`: q(n, h), rates and shape measurements.
"""

from exactquads._lazy import lazy_modules

__getattr__, __dir__ = lazy_modules(
    __name__, ("lifting", "candidates", "allquads", "validity", "graph", "metrics"), globals()
)
