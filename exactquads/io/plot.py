"""Pictures of point sets, partial quadrangulations, meshes and candidate density.

Pictures are measurements, so floats are fine here.  Figures are built with
:class:`matplotlib.figure.Figure` on the Agg canvas (no pyplot, no global
state, nothing shown); the file type comes from the suffix (``.png``,
``.svg``, ``.pdf``), the pixel size from `size` (width, height at 100 dpi), and
every write is atomic.

Examples
--------
>>> import tempfile, pathlib
>>> grid = [(x, y) for y in range(3) for x in range(3)]
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> plot_points(grid, folder / "grid.png", size=(200, 150))
>>> from matplotlib.image import imread
>>> imread(folder / "grid.png").shape[:2]
(150, 200)
"""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.image import float_image
from exactquads.geometry.points import PointSet, as_point_set, index_rows
from exactquads.io.files import atomic_path
from exactquads.io.frame import caller_floats

__all__ = ["PLOT_FORMATS", "density_grid", "plot_density", "plot_points", "plot_result"]

PLOT_FORMATS = (".png", ".svg", ".pdf")
_DPI = 100
_QUAD_FACE = "#b9d3ee"
_QUAD_EDGE = "#1f3b5c"
_ADDED_FACE = "#d5e8c4"
_TRIANGLE_FACE = "#fde3c8"
_TRIANGLE_EDGE = "#c0501a"
#: Smallest spread and largest size of caller floats drawn as they are.
_DRAWABLE = (2.0**-1000, 2.0**1000)


# ------------------------------------------------------------------ public API


def plot_points(
    points: Any,
    path: str | Path,
    *,
    labels: bool = False,
    title: str | None = None,
    size: tuple[int, int] = (800, 800),
) -> None:
    """Draw the points alone (optionally with their caller indices)."""
    ps = as_point_set(points)
    figure, axes, xy = _figure(ps, size)
    _draw_points(axes, ps, xy, labels=labels)
    _finish(figure, axes, path, title if title is not None else f"{ps.n} points")


def plot_result(
    result_or_mesh: Any,
    path: str | Path,
    *,
    labels: bool = False,
    triangles: Any = None,
    density: Any = None,
    title: str | None = None,
    size: tuple[int, int] = (800, 800),
) -> None:
    """Draw a partial quadrangulation or a mesh: quads shaded, triangles outlined.

    Parameters
    ----------
    result_or_mesh
        A :class:`~exactquads.result.Quadrangulation` or a
        :class:`~exactquads.mesh.Mesh` (its triangles are drawn, and the quads
        added by pairing get a second shade).
    path
        Output file; ``.png``, ``.svg`` or ``.pdf``.
    labels
        Write each point's caller index beside it.
    triangles
        (t, 3) caller indices of leftover triangles to outline (for a result;
        a mesh brings its own).
    density
        (k, 4) caller indices of candidate quads: shade each region by how many
        of them cover it (the paper's Fig. 8), under the quads.
    title
        Default: method or mesh counts and the rate.
    size
        (width, height) in pixels.
    """
    ps = result_or_mesh.points
    quads = np.asarray(result_or_mesh.quads, dtype=np.int64).reshape(-1, 4)
    added = int(getattr(result_or_mesh, "added_quads", 0))
    if triangles is None:
        triangles = getattr(result_or_mesh, "triangles", None)
    triangles = _rows(triangles, 3, ps)
    figure, axes, xy = _figure(ps, size)
    if density is not None:
        _draw_density(figure, axes, ps, xy, _rows(density, 4, ps))
    alpha = 0.55 if density is not None else 1.0
    _draw_polygons(axes, xy, quads[: len(quads) - added], _QUAD_FACE, _QUAD_EDGE, alpha, ps.n)
    if added:
        _draw_polygons(axes, xy, quads[len(quads) - added :], _ADDED_FACE, _QUAD_EDGE, alpha, ps.n)
    if len(triangles):
        _draw_polygons(axes, xy, triangles, _TRIANGLE_FACE, _TRIANGLE_EDGE, alpha, ps.n)
    _draw_points(axes, ps, xy, labels=labels)
    if title is None:
        title = _default_title(result_or_mesh, len(quads), added, len(triangles))
    _finish(figure, axes, path, title)


def plot_density(
    points: Any,
    candidate_quads: Any,
    path: str | Path,
    *,
    title: str | None = None,
    size: tuple[int, int] = (800, 800),
) -> None:
    """Overlap density of candidate quads (caller indices), like the paper's Fig. 8."""
    ps = as_point_set(points)
    quads = _rows(candidate_quads, 4, ps)
    figure, axes, xy = _figure(ps, size)
    _draw_density(figure, axes, ps, xy, quads)
    _draw_points(axes, ps, xy, labels=False)
    _finish(figure, axes, path, title if title is not None else f"{len(quads)} candidate quads")


def density_grid(
    xy: np.ndarray,
    quads: np.ndarray,
    extent: tuple[float, float, float, float],
    shape: tuple[int, int],
) -> np.ndarray:
    """How many of the convex CCW polygons ``xy[quads]`` cover each pixel centre.

    Returns an int32 array of `shape` (rows from the bottom, ``extent`` =
    (x0, x1, y0, y1)).  A pixel centre counts when it is inside or on a
    polygon (float test: this is a picture).
    """
    rows, columns = shape
    x0, x1, y0, y1 = extent
    dx, dy = (x1 - x0) / columns or 1.0, (y1 - y0) / rows or 1.0
    corners = np.asarray(xy, dtype=np.float64)[np.asarray(quads, dtype=np.int64)]
    if not len(corners):
        return np.zeros(shape, dtype=np.int32)
    # scanlines: every (polygon, pixel row whose centre line may cross it)
    first = np.ceil((corners[:, :, 1].min(axis=1) - y0) / dy - 0.5).astype(np.int64)
    last = np.floor((corners[:, :, 1].max(axis=1) - y0) / dy - 0.5).astype(np.int64)
    first, last = np.maximum(first, 0), np.minimum(last, rows - 1)
    spans = np.maximum(last - first + 1, 0)
    polygon = np.repeat(np.arange(len(corners)), spans)
    row = np.arange(spans.sum()) - np.repeat(np.cumsum(spans) - spans, spans) + first[polygon]
    y = y0 + (row + 0.5) * dy
    # on the row, edge (a, b) keeps x with (bx - ax)(y - ay) - (by - ay)(x - ax) >= 0
    a = corners[polygon]
    b = np.roll(a, -1, axis=1)
    slope = -(b[:, :, 1] - a[:, :, 1])
    offset = (b[:, :, 0] - a[:, :, 0]) * (y[:, None] - a[:, :, 1]) - slope * a[:, :, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = -offset / slope
    low = np.where(slope > 0, bound, -np.inf).max(axis=1)
    high = np.where(slope < 0, bound, np.inf).min(axis=1)
    blocked = ((slope == 0) & (offset < 0)).any(axis=1)
    start = np.maximum(np.ceil((low - x0) / dx - 0.5), 0)
    stop = np.minimum(np.floor((high - x0) / dx - 0.5), columns - 1)
    keep = ~blocked & (start <= stop)
    # difference array along each row, then a running sum
    width = columns + 1
    r = row[keep] * width
    size = rows * width
    difference = np.bincount(r + start[keep].astype(np.int64), minlength=size) - np.bincount(
        r + stop[keep].astype(np.int64) + 1, minlength=size
    )
    difference = difference.reshape(rows, width)
    return np.cumsum(difference[:, :-1], axis=1, dtype=np.int32)


# ------------------------------------------------------------------ drawing


def _rows(rows: Any, width: int, ps: PointSet) -> np.ndarray:
    """Caller-index rows (None for none), checked against the caller's points."""
    if rows is None:
        return np.zeros((0, width), dtype=np.int64)
    return index_rows(rows, width, count=ps.n_input, what="row")


def _coordinates(ps: PointSet) -> tuple[np.ndarray, str | None]:
    """What the picture draws for every input point, and a caption naming the
    frame when it is not the caller's.

    The caller's coordinates as floats when they are distinct and of a size
    matplotlib draws (between 2**-1000 and 2**1000); else the point set's
    float image (:func:`~exactquads.geometry.image.float_image`: its integer
    grid, shifted right by k bits or replaced by ranks when needed), scaled
    by a power of two below 2**53: a translated and scaled copy of the points.
    """
    xy = caller_floats(ps)
    distinct = xy[ps.original]
    drawable = np.isfinite(distinct).all() and np.abs(distinct).max(initial=0.0) < _DRAWABLE[1]
    if drawable and ps.n:
        spans = np.ptp(distinct, axis=0).tolist()
        drawable = all(span == 0 or span > _DRAWABLE[0] for span in spans)
    if drawable and len(np.unique(distinct, axis=0)) == ps.n:
        return xy, None
    image = float_image(ps)
    grid = image.coordinates
    bits = max(int(np.frexp(grid.max(initial=0.0))[1]) - 53, 0)
    grid = grid * 2.0**-bits  # exact: the grid is integers >= 1 or 0
    if image.kind == "ranks":
        return grid[ps.inverse], "drawn at the ranks of the coordinates (order, not distance)"
    bits += image.shift
    unit = _approximate(ps.unit * Fraction(2) ** bits)
    x0, y0 = (_approximate(v) for v in ps.offset)
    return grid[ps.inverse], f"drawn in the frame x = {x0} + {unit} X, y = {y0} + {unit} Y"


def _approximate(value: Fraction) -> str:
    """A short decimal of an exact number of any size (for a caption)."""
    if value == 0:
        return "0"
    if value.denominator == 1 and abs(value) < 10**6:
        return str(value)
    return f"{Decimal(value.numerator) / Decimal(value.denominator):.4g}"


def _figure(ps: PointSet, size: tuple[int, int]):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    width, height = (int(v) for v in size)
    if width < 50 or height < 50:
        raise InputError(f"plot size must be at least 50 x 50 pixels, got {size}")
    figure = Figure(figsize=(width / _DPI, height / _DPI), dpi=_DPI)
    FigureCanvasAgg(figure)
    axes = figure.add_axes((0.04, 0.04, 0.92, 0.88))
    axes.set_aspect("equal", adjustable="box")
    axes.set_axis_off()
    xy, caption = _coordinates(ps)
    if caption is not None:
        figure.text(0.5, 0.005, caption, ha="center", va="bottom", fontsize=7, wrap=True)
    return figure, axes, xy


def _scale(n: int) -> dict[str, float]:
    """Marker size, line width and font size readable from 10 to 10,000 points."""
    n = max(n, 1)
    return {
        "marker": float(np.clip(300.0 / np.sqrt(n), 1.0, 30.0)),
        "line": float(np.clip(6.0 / np.sqrt(n), 0.25, 1.5)),
        "font": float(np.clip(60.0 / np.sqrt(n), 3.0, 10.0)),
    }


def _draw_points(axes, ps: PointSet, xy: np.ndarray, *, labels: bool) -> None:
    scale = _scale(ps.n)
    distinct = xy[ps.original]
    axes.scatter(
        distinct[:, 0], distinct[:, 1], s=scale["marker"], c="black", zorder=3, linewidths=0
    )
    if labels:
        # one label per distinct point: its caller indices ("3=7" for merged duplicates)
        names = {k: str(int(i)) for k, i in enumerate(ps.original)}
        for group in ps.merged:
            names[int(ps.inverse[group[0]])] = "=".join(str(i) for i in group)
        span = float(np.ptp(distinct, axis=0).max()) or 1.0
        shift = 0.006 * span
        for k, (x, y) in enumerate(distinct.tolist()):
            axes.annotate(
                names[k], (x + shift, y + shift), fontsize=scale["font"], zorder=4, color="#303030"
            )
    low, high = distinct.min(axis=0), distinct.max(axis=0)
    pad = 0.03 * (float((high - low).max()) or 1.0)
    axes.set_xlim(low[0] - pad, high[0] + pad)
    axes.set_ylim(low[1] - pad, high[1] + pad)


def _draw_polygons(axes, xy, rows, face, edge, alpha, n) -> None:
    from matplotlib.collections import PolyCollection

    if not len(rows):
        return
    collection = PolyCollection(
        xy[rows],
        facecolors=face,
        edgecolors=edge,
        linewidths=_scale(n)["line"],
        alpha=alpha,
        zorder=2,
    )
    axes.add_collection(collection)


def _draw_density(figure, axes, ps: PointSet, xy: np.ndarray, quads: np.ndarray) -> None:
    distinct = xy[ps.original]
    low, high = distinct.min(axis=0), distinct.max(axis=0)
    span = np.maximum(high - low, 1e-300)
    width_px = figure.get_figwidth() * figure.dpi
    columns = int(np.clip(width_px, 50, 1200))
    rows = int(np.clip(columns * span[1] / span[0], 1, 1200)) if span[0] > 0 else columns
    extent = (float(low[0]), float(high[0]), float(low[1]), float(high[1]))
    counts = density_grid(xy, quads, extent, (rows, columns))
    shown = np.ma.masked_equal(counts, 0)
    image = axes.imshow(
        shown,
        origin="lower",
        extent=extent,
        cmap="Greys",
        interpolation="nearest",
        vmin=0,
        vmax=max(int(counts.max()), 1),
        zorder=1,
        aspect="equal",
    )
    bar = figure.colorbar(image, ax=axes, fraction=0.035, pad=0.01)
    bar.set_label("candidate quads covering")


def _default_title(result, quads: int, added: int, triangles: int) -> str:
    method = getattr(result, "method", None)
    rate = getattr(result, "rate", None)
    if method is not None:
        shown = "undefined" if rate is None else f"{rate:.2f}%"
        return f"{method}: {quads} quads on {result.points.n} points, rate {shown}"
    return f"mesh: {quads} quads ({added} added by pairing), {triangles} triangles"


def _picture_format(path: str | Path) -> str:
    """The matplotlib format of `path` from its suffix; InputError if not in PLOT_FORMATS."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in PLOT_FORMATS:
        raise InputError(
            f"{path}: unknown picture format {path.suffix or '(no suffix)'!r}; "
            f"supported: {', '.join(PLOT_FORMATS)}"
        )
    return suffix[1:]


def _finish(figure, axes, path: str | Path, title: str | None) -> None:
    kind = _picture_format(path)
    if title:  # at the figure's top edge, so it is never clipped (axes titles can be)
        figure.suptitle(title, fontsize=10, y=0.995, va="top")
    with atomic_path(path) as temporary:
        figure.savefig(temporary, format=kind, dpi=_DPI)
    figure.clear()
