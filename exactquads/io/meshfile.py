"""Mesh files: a :class:`~exactquads.mesh.Mesh` written and read through meshio.

The format comes from the file's suffix (:data:`MESH_FORMATS`); writes go
through the package's one atomic writer. meshio is the optional extra
``exactquads[mesh]``: without it, writing or reading a mesh is an InputError
that names the extra.

A file never merges or moves points.  It holds the caller's coordinates
rounded to float64 when that rounding is exact, or keeps the points distinct
and the mesh valid on the rounded points (checked exactly by the
certificate: decimals such as 0.1 are written as their nearest float64).
Otherwise (a grid offset by 2**60, coordinates beyond the float64 range or
below it) a VTU file holds the point set's integer grid X, exact in float64,
with the frame ``caller = offset + unit * X`` recorded in its FieldData
(``exactquads_frame``), which :func:`read_mesh` applies; the other formats
have no place for a frame and refuse such points with an InputError naming
.vtu.  Nastran keeps 12 significant digits and refuses coordinates needing
more.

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

from exactquads.certificate import certify
from exactquads.errors import InputError
from exactquads.io.files import atomic_path
from exactquads.io.frame import Frame, caller_floats, floats_are_exact, grid_floats
from exactquads.mesh import Mesh

__all__ = [
    "MESH_FORMATS",
    "file_coordinates",
    "mesh_format",
    "read_mesh",
    "to_meshio",
    "write_mesh",
]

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
#: Formats that record a frame: VTU, in a FieldData array of this name (the
#: frame's JSON text as UInt8 codes), added to meshio's file (its writer drops
#: field data).
_FRAMED = {"vtu"}
_FRAME_NAME = "exactquads_frame"
#: Significant decimal digits a format keeps of a float64 (the others keep all
#: 17): Nastran's 16-character fields, exponent included.
_DIGITS = {"nastran": 12}


def _meshio() -> Any:
    """meshio, or an InputError naming the extra that installs it."""
    try:
        import meshio
    except ImportError:
        raise InputError("mesh files need meshio: pip install 'exactquads[mesh]'") from None
    return meshio


def file_coordinates(mesh: Mesh) -> tuple[np.ndarray, Frame | None]:
    """The (N, 2) float64 coordinates a mesh file holds, and their frame.

    The caller's coordinates rounded to float64 (frame None) when that
    rounding merges and moves nothing the mesh depends on (see the module);
    else the integer grid with its exact :class:`~exactquads.io.frame.Frame`.
    InputError when neither holds the points (a grid of 2**53 or more).
    """
    ps = mesh.points
    xy = caller_floats(ps)
    problem = _rounding_problem(mesh, xy)
    if problem is None:
        return xy, None
    grid = grid_floats(ps)
    if grid is None:
        bits = max(int(v).bit_length() for v in ps.ints.ravel().tolist())
        raise InputError(
            f"no mesh file holds these points exactly: {problem}, and their integer grid "
            f"needs {bits} bits where float64 keeps 53; the points file with a QUADS file "
            "(write_quads, --output) holds them"
        )
    return grid


def _rounding_problem(mesh: Mesh, xy: np.ndarray) -> str | None:
    """Why the rounded caller coordinates `xy` cannot stand for the mesh's points
    (None when they can: exact, or distinct and still a valid mesh)."""
    ps = mesh.points
    if floats_are_exact(ps, xy):
        return None
    if not np.isfinite(xy).all():
        return "some coordinates are beyond the float64 range, about 1.8e308"
    distinct = xy[ps.original]
    if len(np.unique(distinct, axis=0)) < ps.n:
        return "distinct points round to one float64 point"
    if len(mesh.quads) or len(mesh.triangles):
        if not certify(xy, mesh.quads, triangles=mesh.triangles, max_problems=0).mesh_valid:
            return "rounded to float64 they no longer carry this mesh (an element flips or fills)"
    return None


def to_meshio(mesh: Mesh, *, dimension: int = 3):
    """`mesh` as a :class:`meshio.Mesh` (the caller's indices).

    Points are :func:`file_coordinates` (duplicates included, so every
    caller index is a node), with a zero z column when `dimension` is 3;
    a frame, when one is needed, is the field data ``exactquads_frame``
    (its JSON text as uint8 codes).  Empty cell blocks are left out.  A mesh
    without triangles and quads (collinear points: its hull is a segment)
    holds the chain of segments between consecutive points along the line
    as ``line`` cells (one ``vertex`` cell for a single point): a file with no
    cells at all cannot be read back in several formats (VTU, VTK, SU2), and
    :func:`read_mesh` skips lines, so the read-back is the points with no
    quads or triangles.
    """
    meshio = _meshio()

    xy, frame = file_coordinates(mesh)
    if dimension == 3:
        xy = np.column_stack([xy, np.zeros(len(xy))])
    elif dimension != 2:
        raise InputError(f"dimension must be 2 or 3, not {dimension!r}")
    cells = [
        (kind, rows)
        for kind, rows in (("quad", mesh.quads), ("triangle", mesh.triangles))
        if len(rows)
    ]
    field_data = {} if frame is None else {_FRAME_NAME: _frame_codes(frame)}
    return meshio.Mesh(xy, cells or [_chain(mesh)], field_data=field_data)


def _frame_codes(frame: Frame) -> np.ndarray:
    return np.frombuffer(frame.to_text().encode("ascii"), dtype=np.uint8).copy()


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

    Raises InputError for a suffix not in :data:`MESH_FORMATS`, and for
    points the format cannot hold exactly (see the module): the message names
    the format that can.
    """
    meshio = _meshio()

    path = Path(path)
    kind = mesh_format(path)
    data = to_meshio(mesh, dimension=2 if kind in _PLANAR_POINTS else 3)
    framed = _FRAME_NAME in data.field_data
    if framed and kind not in _FRAMED:
        raise InputError(
            f"{path}: {kind} files hold float64 coordinates and no frame, and these points do "
            f"not fit: {_rounding_problem(mesh, caller_floats(mesh.points))}; write .vtu, "
            "which records an exact frame (caller = offset + unit * stored)"
        )
    if kind in _DIGITS:
        _check_digits(path, kind, data.points)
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
        if framed:
            _record_frame(temporary, data.field_data[_FRAME_NAME])


def _check_digits(path: Path, kind: str, points: np.ndarray) -> None:
    """InputError unless every coordinate survives the format's decimal digits."""
    digits = _DIGITS[kind]
    for value in np.unique(points).tolist():
        text = np.format_float_scientific(value, exp_digits=1, precision=digits - 1)
        if float(text) != value or len(text) > 16:
            raise InputError(
                f"{path}: {kind} files keep {digits} significant digits, and the coordinate "
                f"{value!r} needs more; write .vtu, .vtk or .msh (they keep every float64)"
            )


def _record_frame(path: Path, codes: np.ndarray) -> None:
    """Add the frame to meshio's VTU file: a FieldData element before the Piece
    (where VTK readers and meshio's reader look for it), and a comment saying it."""
    text = path.read_text(encoding="ascii")
    frame = bytes(codes.tolist()).decode("ascii")
    element = (
        f"<!-- exactquads frame: caller (x, y) = (x0 + unit X, y0 + unit Y), {frame} -->"
        f'<FieldData><DataArray type="UInt8" Name="{_FRAME_NAME}" '
        f'NumberOfTuples="{len(codes)}" format="ascii">'
        f"{' '.join(map(str, codes.tolist()))}</DataArray></FieldData>"
    )
    path.write_text(text.replace("<Piece", element + "<Piece", 1), encoding="ascii")


def read_mesh(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read a mesh file written in one of :data:`MESH_FORMATS`.

    Returns
    -------
    points, quads, triangles
        (N, 2) float64 coordinates as stored (an (N, 2) object array of exact
        Fractions, the caller's coordinates, when the file records an
        exactquads frame), (m, 4) and (t, 3) int64 point indices as stored.
        Cells other than quads and triangles (lines, vertices) are ignored.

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
    if _FRAME_NAME in data.field_data:
        text = bytes(np.asarray(data.field_data[_FRAME_NAME], dtype=np.uint8).tolist())
        points = Frame.from_text(text.decode("ascii", "replace")).caller(points)
    blocks: dict[str, list[np.ndarray]] = {"quad": [], "triangle": []}
    for block in data.cells:
        if block.type in blocks:
            blocks[block.type].append(np.asarray(block.data, dtype=np.int64))
    quads = np.vstack(blocks["quad"]) if blocks["quad"] else np.zeros((0, 4), dtype=np.int64)
    triangles = (
        np.vstack(blocks["triangle"]) if blocks["triangle"] else np.zeros((0, 3), dtype=np.int64)
    )
    return points, quads, triangles
