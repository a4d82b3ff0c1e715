"""Mesh files at every scale: a file never merges or moves points.

For every format of MESH_FORMATS and point sets at 2**60, 2**1100 and
2**-1100 scales, rationals and floats: the write either raises an InputError
naming the format that can hold the points, or the file, read back by meshio
itself, holds exactly the coordinates written; those are the caller's exact
coordinates (directly, or through the frame a VTU file records), or their
nearest float64s when the rounded points still carry the same valid mesh
(checked by the independent oracle of tests/test_mesh.py).
"""

from __future__ import annotations

import warnings
from fractions import Fraction

import meshio
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_mesh import assert_valid_mesh

from exactquads.errors import InputError
from exactquads.io.meshfile import (
    MESH_FORMATS,
    file_coordinates,
    mesh_format,
    read_mesh,
    to_meshio,
    write_mesh,
)
from exactquads.mesh import complete_mesh

GRID = [(x, y) for y in range(3) for x in range(3)]


def _shifted(points, offset=0, scale=1):
    return [(offset + scale * x, offset + scale * y) for x, y in points]


CASES = {
    "grid at 2**60": _shifted(GRID, 2**60),
    "grid at 2**1100": _shifted(GRID, 2**1100),
    "grid at -2**1100": _shifted(GRID, -(2**1100)),
    "grid of step 2**-1100": _shifted(GRID, 0, Fraction(1, 2**1100)),
    "grid of step 2**1100": _shifted(GRID, 0, 2**1100),
    "grid of step 2**-1100 at 1": _shifted(GRID, 1, Fraction(1, 2**1100)),
    "thirds at 1/7": _shifted(GRID, Fraction(1, 7), Fraction(1, 3)),
    "decimals": [(f"{x}.1", f"{y}.3") for x, y in GRID],
    "floats": np.random.default_rng(3).random((12, 2)).tolist(),
    "integers": _shifted(GRID + [(5, 7), (-3, 2)], 0, 1000),
}
#: Points whose integer grid reaches 2**60 and whose float64s merge two of
#: them: no float64 file holds them (2**60 + 1 rounds to 2**60).
BEYOND = [(0, 0), (1, 0), (0, 1), (2**60, 2**60), (2**60 + 1, 2**60)]


def _exact_rows(points) -> list[tuple[Fraction, Fraction]]:
    return [(Fraction(x), Fraction(y)) for x, y in np.asarray(points)[:, :2].tolist()]


def _caller_rows(mesh) -> list[tuple[Fraction, Fraction]]:
    ps = mesh.points
    return [ps.to_exact(k) for k in ps.inverse.tolist()]


def _meshio_points(path) -> np.ndarray:
    """The file's points as meshio's own reader gives them."""
    kind = mesh_format(path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        data = meshio.read(str(path), file_format="gmsh" if kind == "gmsh22" else kind)
    return np.asarray(data.points, dtype=np.float64)


def _check_written(path, mesh) -> None:
    """The file holds what was written, and that is the caller's points or their
    float64s still carrying the same valid mesh; nothing merged."""
    written, frame = file_coordinates(mesh)
    assert np.array_equal(_meshio_points(path)[:, :2], written)
    points, quads, triangles = read_mesh(path)
    rows = _exact_rows(points)
    assert len(set(rows)) == mesh.points.n  # no two distinct points merged
    caller = _caller_rows(mesh)
    if rows != caller:  # rounded to float64: each to the nearest, the mesh still valid
        assert frame is None
        assert [(float(x), float(y)) for x, y in caller] == [tuple(map(float, r)) for r in rows]
        assert_valid_mesh(rows, mesh)
    assert np.array_equal(quads, mesh.quads) and np.array_equal(triangles, mesh.triangles)


@pytest.mark.parametrize("suffix", MESH_FORMATS)
@pytest.mark.parametrize("case", sorted(CASES))
def test_every_format_writes_exactly_or_refuses_naming_vtu(tmp_path, case, suffix):
    mesh = complete_mesh(CASES[case], [], pair=True)
    path = tmp_path / f"mesh{suffix}"
    kind = mesh_format(path)
    try:
        write_mesh(path, mesh)
    except InputError as error:
        assert not path.exists()
        assert kind in str(error) and (".vtu" in str(error) or ".msh" in str(error))
        assert kind != "vtu"  # VTU holds any grid below 2**53 through its frame
        return
    _check_written(path, mesh)


def test_vtu_records_the_frame_and_reads_back_the_exact_points(tmp_path):
    for case in ("grid at 2**60", "grid at 2**1100", "grid of step 2**-1100 at 1"):
        mesh = complete_mesh(CASES[case], [])
        assert to_meshio(mesh).field_data  # the frame travels with the meshio mesh
        write_mesh(tmp_path / "frame.vtu", mesh)
        text = (tmp_path / "frame.vtu").read_text()
        assert "exactquads_frame" in text and "<FieldData>" in text
        points, _, _ = read_mesh(tmp_path / "frame.vtu")
        assert points.dtype == object and _exact_rows(points) == _caller_rows(mesh)


def test_the_grid_at_2_60_no_longer_collapses():
    # the case: 9 points at one float location before
    mesh = complete_mesh(CASES["grid at 2**60"], [[0, 1, 4, 3]])
    written, frame = file_coordinates(mesh)
    assert frame is not None and len(np.unique(written, axis=0)) == 9


@pytest.mark.parametrize("suffix", [".vtu", ".msh", ".vtk", ".obj"])
def test_points_no_float64_frame_holds_are_refused_everywhere(tmp_path, suffix):
    mesh = complete_mesh(BEYOND, [])
    with pytest.raises(InputError, match="no mesh file holds these points exactly.*QUADS"):
        write_mesh(tmp_path / f"mesh{suffix}", mesh)
    assert list(tmp_path.iterdir()) == []


def test_nastran_refuses_what_its_twelve_digits_cannot_hold(tmp_path):
    mesh = complete_mesh(CASES["floats"], [])
    with pytest.raises(InputError, match=r"nastran files keep 12 significant digits.*\.vtu"):
        write_mesh(tmp_path / "mesh.nas", mesh)
    small = complete_mesh(CASES["integers"], [])
    write_mesh(tmp_path / "mesh.nas", small)  # integers fit
    _check_written(tmp_path / "mesh.nas", small)


@settings(max_examples=30, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(-4, 4), st.integers(-4, 4)), min_size=1, max_size=9, unique=True
    ),
    st.integers(-1100, 1100),
    st.integers(-1100, 1100),
    st.sampled_from([1, 3, 10]),
    st.sampled_from([".vtu", ".msh"]),
)
def test_any_scale_and_offset_round_trips(tmp_path_factory, points, scale, offset, den, suffix):
    unit = Fraction(2) ** scale / den
    mesh = complete_mesh(_shifted(points, Fraction(2) ** offset, unit), [])
    path = tmp_path_factory.mktemp("scale") / f"mesh{suffix}"
    try:
        write_mesh(path, mesh)
    except InputError as error:
        assert suffix != ".vtu" and "write .vtu" in str(error)
        return
    _check_written(path, mesh)
