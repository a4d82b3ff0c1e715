"""Reproducing the paper: point-set families, Table 1, figures, the demo.

- :mod:`~exactquads.paper.pointsets`: the paper's families and degenerate sets;
- :mod:`~exactquads.paper.experiments`: Table 1, figures, demo, bench.
"""

from exactquads._lazy import lazy_modules

__getattr__, __dir__ = lazy_modules(__name__, ("pointsets", "experiments"), globals())
