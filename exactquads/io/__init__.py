"""The edge of the package: files in and out, pictures.

- :mod:`~exactquads.io.files`: the one atomic output writer;
- :mod:`~exactquads.io.quadfile`: QUADS text files;
- :mod:`~exactquads.io.meshfile`: mesh files through meshio (extra ``mesh``);
- :mod:`~exactquads.io.segmentfile`: segment files for `exactquads intersections`;
- :mod:`~exactquads.io.plot`: pictures (matplotlib).
"""

from exactquads._lazy import lazy_modules

__getattr__, __dir__ = lazy_modules(
    __name__, ("files", "quadfile", "meshfile", "plot", "segmentfile"), globals()
)
