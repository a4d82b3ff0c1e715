"""Pictures: written atomically, of the requested size, showing what they claim."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from matplotlib.image import imread
from matplotlib.path import Path as MplPath

from exactquads.errors import InputError
from exactquads.geometry.points import as_point_set
from exactquads.io.plot import density_grid, plot_density, plot_points, plot_result
from exactquads.result import Quadrangulation

GRID = [(x, y) for y in range(4) for x in range(5)]  # caller index = 5 y + x
GRID_QUADS = np.array([[0, 1, 6, 5], [2, 3, 8, 7], [11, 12, 17, 16]])


def _result(points=GRID, quads=GRID_QUADS) -> Quadrangulation:
    return Quadrangulation(
        points=as_point_set(points),
        quads=np.asarray(quads),
        method="quads",
        h=14,
        collinear=False,
    )


def _has_colour(image: np.ndarray, rgb: str, tolerance: float = 0.03) -> bool:
    target = np.array([int(rgb[i : i + 2], 16) / 255 for i in (1, 3, 5)])
    return bool((np.abs(image[:, :, :3] - target).max(axis=2) < tolerance).any())


def test_points_png_has_the_requested_size(tmp_path):
    path = tmp_path / "points.png"
    plot_points(GRID, path, labels=True, size=(300, 200))
    image = imread(path)
    assert image.shape[:2] == (200, 300)
    assert image[:, :, :3].min() < 0.2  # black points were drawn
    assert [p.name for p in tmp_path.iterdir()] == ["points.png"]


def test_result_shows_quads_and_triangles(tmp_path):
    path = tmp_path / "result.png"
    plot_result(_result(), path, triangles=[[3, 4, 9]], size=(400, 320), title="t")
    image = imread(path)
    assert image.shape[:2] == (320, 400)
    assert _has_colour(image, "#b9d3ee")  # quad shade
    assert _has_colour(image, "#fde3c8")  # triangle shade
    plain = tmp_path / "plain.png"
    plot_result(_result(quads=np.zeros((0, 4), int)), plain, size=(400, 320))
    assert not _has_colour(imread(plain), "#b9d3ee")


def test_mesh_picture_with_added_quads(tmp_path):
    from exactquads.mesh import complete_mesh

    mesh = complete_mesh(GRID, GRID_QUADS[:1])
    assert mesh.added_quads > 0
    path = tmp_path / "mesh.png"
    plot_result(mesh, path, labels=True, size=(500, 400))
    image = imread(path)
    assert image.shape[:2] == (400, 500)
    assert _has_colour(image, "#d5e8c4")  # the quads added by pairing


def test_svg_and_pdf(tmp_path):
    svg = tmp_path / "result.svg"
    plot_result(_result(), svg, size=(300, 200))
    text = svg.read_text()
    assert "<svg" in text and 'width="216pt"' in text and 'height="144pt"' in text  # 72 pt/inch
    pdf = tmp_path / "result.pdf"
    plot_result(_result(), pdf)
    assert pdf.read_bytes().startswith(b"%PDF")


def test_density_picture_and_grid(tmp_path):
    path = tmp_path / "density.png"
    candidates = np.array([[0, 2, 12, 10], [1, 3, 13, 11], [6, 8, 18, 16], [0, 1, 6, 5]])
    plot_density(GRID, candidates, path, size=(360, 300))
    image = imread(path)
    assert image.shape[:2] == (300, 360)
    grey = np.abs(image[:, :, 0] - image[:, :, 1]) < 0.01
    assert (grey & (image[:, :, 0] > 0.3) & (image[:, :, 0] < 0.9)).any()  # shades of grey
    plot_result(_result(), tmp_path / "over.png", density=candidates, size=(360, 300))
    assert imread(tmp_path / "over.png").shape[:2] == (300, 360)


def test_density_grid_counts_like_matplotlib_paths():
    rng = np.random.default_rng(5)
    xy = rng.integers(0, 1000, (30, 2)) / 100
    quads = rng.integers(0, 30, (2000, 4))
    centre = xy[quads].mean(axis=1)
    angle = np.arctan2(
        xy[quads][..., 1] - centre[:, None, 1], xy[quads][..., 0] - centre[:, None, 0]
    )
    quads = np.take_along_axis(quads, np.argsort(angle, axis=1), axis=1)
    a, b, c = xy[quads], np.roll(xy[quads], -1, axis=1), np.roll(xy[quads], -2, axis=1)
    turn = (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (
        c[..., 0] - a[..., 0]
    )
    quads = quads[(turn > 0).all(axis=1)]
    assert len(quads) > 100
    shape = (37, 53)
    counts = density_grid(xy, quads, (0.0, 10.0, 0.0, 10.0), shape)
    cx = (np.arange(shape[1]) + 0.5) * 10 / shape[1]
    cy = (np.arange(shape[0]) + 0.5) * 10 / shape[0]
    centres = np.column_stack([g.ravel() for g in np.meshgrid(cx, cy)])
    expected = sum(MplPath(xy[q]).contains_points(centres).reshape(shape) for q in quads)
    assert np.array_equal(counts, expected)


def test_huge_offset_tiny_spread_still_draws_distinct_points(tmp_path):
    base = Fraction(10**17)
    points = [(base + x, base + y) for x, y in [(0, 0), (1, 0), (1, 1), (0, 1), (3, 2)]]
    path = tmp_path / "huge.png"
    plot_result(_result(points, [[0, 1, 2, 3]]), path, labels=True, size=(200, 200))
    assert imread(path).shape[:2] == (200, 200)


def test_bad_requests_are_input_errors(tmp_path):
    for name in ("picture.jpg", "picture"):
        with pytest.raises(InputError, match="supported: .png"):
            plot_points(GRID, tmp_path / name)
    with pytest.raises(InputError):
        plot_points(GRID, tmp_path / "small.png", size=(10, 10))
    with pytest.raises(InputError):
        plot_result(_result(), tmp_path / "bad.png", triangles=[[0, 1, 99]])
    assert list(tmp_path.iterdir()) == []


def test_long_titles_stay_inside_small_pictures(tmp_path):
    from matplotlib.image import imread

    from exactquads.io.plot import plot_result
    from exactquads.mesh import complete_mesh

    mesh = complete_mesh([(x, y) for x in range(4) for y in range(4)], [[0, 4, 5, 1]])
    path = tmp_path / "small.png"
    plot_result(mesh, path, size=(320, 345), title="abcdefghijklmnopqrst")
    grey = imread(path)[..., :3].mean(axis=2)
    assert grey[0].min() > 0.9  # nothing drawn on the top pixel row
    assert grey[1:20].min() < 0.5  # but the title is there, just below it


@pytest.mark.parametrize(
    "offset, step",
    [
        (2**60, 1),
        (2**1100, 1),
        (-(2**1100), 3),
        (0, Fraction(1, 2**1100)),
        (1, Fraction(1, 2**1100)),
        (0, 2**1100),
        (Fraction(1, 7), Fraction(1, 3)),
    ],
)
def test_any_magnitude_draws_distinct_points_in_a_stated_frame(tmp_path, offset, step):
    from exactquads.io.plot import _coordinates

    points = [(offset + step * x, offset + step * y) for x, y in GRID]
    ps = as_point_set(points)
    xy, caption = _coordinates(ps)
    distinct = xy[ps.original]
    assert np.isfinite(distinct).all() and len(np.unique(distinct, axis=0)) == ps.n
    if offset == Fraction(1, 7):  # distinct float64s: the caller's points, rounded
        assert caption is None
        assert xy.tolist() == [[float(x), float(y)] for x, y in points]
    else:  # a translated, uniformly scaled copy: equal x steps, equal y steps
        assert caption.startswith("drawn in the frame x = ")
        steps = np.diff(np.unique(distinct[:, 0]))
        assert np.all(steps == steps[0]) and np.all(np.diff(np.unique(distinct[:, 1])) == steps[0])
    path = tmp_path / "huge.png"
    plot_result(_result(points), path, labels=True, density=GRID_QUADS, size=(200, 200))
    assert imread(path).shape[:2] == (200, 200)


def test_points_beyond_a_float64_frame_are_drawn_by_rank(tmp_path):
    from exactquads.io.plot import _coordinates

    points = [(0, 0), (1, 0), (0, 1), (2**60, 2**60), (2**60 + 1, 2**60), (2**1100, 5)]
    ps = as_point_set(points)
    xy, caption = _coordinates(ps)
    assert len(np.unique(xy[ps.original], axis=0)) == ps.n
    assert caption is not None
    plot_points(points, tmp_path / "ranks.svg", labels=True)
    assert (tmp_path / "ranks.svg").stat().st_size > 0
