"""Mesh files: a :class:`~exactquads.mesh.Mesh` written and read through meshio.

The format comes from the file's suffix (:data:`MESH_FORMATS`); writes go
through the package's one atomic writer. meshio is the optional extra
``exactquads[mesh]``: without it, writing or reading a mesh is an InputError
that names the extra.

Examples
--------
>>> from exactquads.mesh import complete_mesh
>>> mesh = complete_mesh([(x, y) for y in range(3) for x in range(3)], [[0, 1, 4, 3]])
>>> to_meshio(mesh).cells_dict["quad"].shape
(4, 4)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.io.files import atomic_path
from exactquads.mesh import Mesh, caller_coordinates

__all__ = ["MESH_FORMATS", "mesh_format", "read_mesh", "to_meshio", "write_mesh"]

#: Suffix -> meshio format name, for every format whose mixed triangle + quad
#: cells were checked to round-trip (tests/test_mesh.py).  XDMF is written with
#: its data inline (one self-contained file, so the write stays atomic); Exodus
#: needs netCDF4, CGNS fails and H5M drops quads; OFF, STL, WKT and Dolfin
#: XML keep triangles only; Tecplot turns triangles into quads; UGRID and
#: FLAC3D fail on 2D cells; ``.vol.gz`` is left out because the temporary file
#: of an atomic write ends in ``.gz`` only (gzip a ``.vol`` instead).
_FORMATS: dict[str, str] = {
    ".vtk": "vtk",
    ".vtu": "vtu",
    ".xdmf": "xdmf",
    ".xmf": "xdmf",
    ".obj": "obj",
    ".msh": "gmsh22",
    ".mesh": "medit",
    ".meshb": "medit",
    ".ply": "ply",
    ".su2": "su2",
    ".avs": "avsucd",
    ".inp": "abaqus",
    ".nas": "nastran",
    ".bdf": "nastran",
    ".fem": "nastran",
    ".vol": "netgen",
    ".mdpa": "mdpa",
    ".post": "permas",
    ".dato": "permas",
}
MESH_FORMATS: tuple[str, ...] = tuple(_FORMATS)

#: Gmsh: version 2.2 ASCII (meshio's 4.1 writer wants one entity per cell type).
_GMSH = "gmsh22"
#: Formats whose writer wants 2D points (SU2 fails on 3D points of a 2D mesh).
_PLANAR_POINTS = {"su2"}
#: Formats storing 32-bit indices (meshio warns when given int64).
_INT32_CELLS = {"ply"}
#: Formats that cannot store a mesh without triangles or quads (collinear points):
#: meshio's SU2 writer fails on line cells and its reader on a file with none.
_CELLS_2D_ONLY = {"su2"}
#: Formats without line cells, whose points-only file reads back.
_NO_1D_CELLS = {"obj"}


def _meshio() -> Any:
    """meshio, or an InputError naming the extra that installs it."""
    try:
        import meshio
    except ImportError:
        raise InputError("mesh files need meshio: pip install 'exactquads[mesh]'") from None
    return meshio


def to_meshio(mesh: Mesh, *, dimension: int = 3):
    """`mesh` as a :class:`meshio.Mesh` (caller's points and indices).

    Points are the caller's points (duplicates included, so every caller
    index is a node) as float64, with a zero z column when `dimension` is
    3.  Empty cell blocks are left out.  A mesh without triangles and quads
    (collinear points: its hull is a segment) holds the chain of segments
    between consecutive points along the line as ``line`` cells (one
    ``vertex`` cell for a single point): a file with no cells at all cannot
    be read back in several formats (VTU, VTK, SU2), and :func:`read_mesh`
    skips lines, so the read-back is the points with no quads or triangles.
    """
    meshio = _meshio()

    xy = caller_coordinates(mesh.points)
    if dimension == 3:
        xy = np.column_stack([xy, np.zeros(len(xy))])
    elif dimension != 2:
        raise InputError(f"dimension must be 2 or 3, not {dimension!r}")
    cells = [
        (kind, rows)
        for kind, rows in (("quad", mesh.quads), ("triangle", mesh.triangles))
        if len(rows)
    ]
    return meshio.Mesh(xy, cells or [_chain(mesh)])


def _chain(mesh: Mesh) -> tuple[str, np.ndarray]:
    """The cells of a mesh of collinear points: its distinct points in
    lexicographic order (exact: that is their order along the line) joined by
    segments, as the caller's first row of each."""
    ps = mesh.points
    order = np.lexsort((ps.ints[:, 1], ps.ints[:, 0])) if ps.n else np.zeros(0, dtype=np.int64)
    rows = ps.original[order.astype(np.int64)]
    if len(rows) < 2:
        return "vertex", rows.reshape(-1, 1)
    return "line", np.column_stack([rows[:-1], rows[1:]])


def mesh_format(path: Path) -> str:
    """meshio's format name for `path`'s suffix; InputError if not in :data:`MESH_FORMATS`."""
    name = path.name.lower()
    for suffix in sorted(_FORMATS, key=len, reverse=True):
        if name.endswith(suffix):
            return _FORMATS[suffix]
    raise InputError(
        f"{path}: unknown mesh format {path.suffix or '(no suffix)'!r}; "
        f"supported: {', '.join(MESH_FORMATS)}"
    )


def write_mesh(path: str | Path, mesh: Mesh) -> None:
    """Write `mesh` through meshio, atomically; the format comes from the suffix.

    Raises InputError for a suffix not in :data:`MESH_FORMATS`.
    """
    meshio = _meshio()

    path = Path(path)
    kind = mesh_format(path)
    data = to_meshio(mesh, dimension=2 if kind in _PLANAR_POINTS else 3)
    if not (len(mesh.quads) or len(mesh.triangles)):
        if kind in _CELLS_2D_ONLY:
            raise InputError(
                f"{path}: {kind} files need triangles or quads, and this mesh has none "
                "(collinear points); use .vtu, .vtk, .xdmf or .msh"
            )
        if kind in _NO_1D_CELLS:
            data = meshio.Mesh(data.points, [])  # a points-only file reads back there
    if kind in _INT32_CELLS:
        data = meshio.Mesh(
            data.points, [(block.type, block.data.astype(np.int32)) for block in data.cells]
        )
    options: dict[str, Any] = {}
    if kind == _GMSH:
        ones = [np.ones(len(block.data), dtype=np.int64) for block in data.cells]
        data.cell_data = {"gmsh:physical": ones, "gmsh:geometrical": ones}
        options["binary"] = False
    if kind == "xdmf":
        options["data_format"] = "XML"
    with atomic_path(path) as temporary:
        meshio.write(temporary, data, file_format=kind, **options)


def read_mesh(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read a mesh file written in one of :data:`MESH_FORMATS`.

    Returns
    -------
    points, quads, triangles
        (N, 2) float64 coordinates, (m, 4) and (t, 3) int64 point indices as
        stored.  Cells other than quads and triangles (lines, vertices) are
        ignored.

    Raises
    ------
    InputError
        Unknown suffix, unreadable file, or points that are not planar (z != 0).
    """
    meshio = _meshio()

    path = Path(path)
    kind = mesh_format(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    try:
        # the format's own reader: meshio.read prints and exits on a bad file
        reader = getattr(meshio, "gmsh" if kind == _GMSH else kind).read
        data = reader(str(path))
    except Exception as error:  # meshio raises many types on a bad file
        raise InputError(f"{path}: cannot read as {kind} ({error})") from None
    points = np.asarray(data.points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise InputError(f"{path}: points of shape {points.shape} are not planar")
    if points.shape[1] == 3:
        if np.any(points[:, 2] != 0):
            raise InputError(f"{path}: points with z != 0 are not a planar mesh")
        points = points[:, :2]
    blocks: dict[str, list[np.ndarray]] = {"quad": [], "triangle": []}
    for block in data.cells:
        if block.type in blocks:
            blocks[block.type].append(np.asarray(block.data, dtype=np.int64))
    quads = np.vstack(blocks["quad"]) if blocks["quad"] else np.zeros((0, 4), dtype=np.int64)
    triangles = (
        np.vstack(blocks["triangle"]) if blocks["triangle"] else np.zeros((0, 3), dtype=np.int64)
    )
    return points, quads, triangles
