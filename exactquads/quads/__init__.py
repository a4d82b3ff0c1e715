"""The pieces of a quadrangulation: liftings, candidates, validity, the graph, metrics.

- :mod:`~exactquads.quads.lifting`: the height laws of the liftings;
- :mod:`~exactquads.quads.closest_pair`: the exact closest pair (their scale);
- :mod:`~exactquads.quads.cgal`: CGAL's triangulations as index arrays (the only
  module importing CGAL), read through :mod:`~exactquads.quads.tdsfile`,
  :mod:`~exactquads.quads.vertex_rows`, :mod:`~exactquads.quads.capped_writes`
  and :mod:`~exactquads.quads.fifo`;
- :mod:`~exactquads.quads.candidates`: the candidate sources behind one registry;
- :mod:`~exactquads.quads.tetra`: the lifting loop (source "tetra");
- :mod:`~exactquads.quads.projection`, :mod:`~exactquads.quads.classification`:
  projected tetrahedra, classified exactly;
- :mod:`~exactquads.quads.quadkeys`, :mod:`~exactquads.quads.distinct`: quad keys
  and the distinct quads of many liftings;
- :mod:`~exactquads.quads.pairs`: unions of adjacent Delaunay triangles;
- :mod:`~exactquads.quads.candidate_result`: what every source gives;
- :mod:`~exactquads.quads.allquads`: every valid quad of a small set;
- :mod:`~exactquads.quads.validity`: exact emptiness and strict convexity;
- :mod:`~exactquads.quads.graph`: the exact intersection graph of quads;
- :mod:`~exactquads.quads.metrics`: q(n, h), rates and shape measurements.
"""

from exactquads._lazy import lazy_modules

__getattr__, __dir__ = lazy_modules(
    __name__,
    (
        "lifting",
        "closest_pair",
        "cgal",
        "tdsfile",
        "vertex_rows",
        "capped_writes",
        "fifo",
        "candidates",
        "tetra",
        "projection",
        "classification",
        "quadkeys",
        "distinct",
        "pairs",
        "candidate_result",
        "allquads",
        "validity",
        "graph",
        "metrics",
    ),
    globals(),
)
