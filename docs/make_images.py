"""Render the pictures of docs/ into docs/images/ (run from the repository root).

    python docs/make_images.py                  # every picture
    python docs/make_images.py --cgshop DIR     # also the CG:SHOP rop0000101 picture

Every picture is computed from the same seeded inputs as the doctests of the
page that shows it, so the numbers in the text and the pictures agree.
Library pictures come from :mod:`exactquads.io.plot`; the step-by-step panels
are drawn here with matplotlib (Agg canvas, no pyplot).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # the checkout, not an install

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure

from exactquads import mis, quadrangulate
from exactquads.geometry.points import as_point_set
from exactquads.io import plot
from exactquads.mesh import complete_mesh
from exactquads.paper import pointsets
from exactquads.paper.experiments import demo_points
from exactquads.quads import cgal, closest_pair, graph, lifting
from exactquads.quads.classification import Projection
from exactquads.quads.projection import project_tetrahedra
from exactquads.quads.tetra import tetra_candidates
from exactquads.quads.validity import valid_mask

IMAGES = Path(__file__).resolve().parent / "images"
DPI = 100

# the tutorial's inputs (docs/tutorial.md uses the same)
TUTORIAL_N, TUTORIAL_SEED, TUTORIAL_K, LIFT_SEED = 40, 3, 20, 1


def _figure(width: int, height: int, panels: int = 1):
    figure = Figure(figsize=(width / DPI, height / DPI), dpi=DPI)
    FigureCanvasAgg(figure)
    axes = [figure.add_subplot(1, panels, k + 1) for k in range(panels)]
    return figure, axes


def _plane(axes, xy, title):
    axes.set_aspect("equal", adjustable="box")
    axes.set_axis_off()
    axes.scatter(xy[:, 0], xy[:, 1], s=9, c="black", zorder=3, linewidths=0)
    axes.set_title(title, fontsize=9)


def _polygons(axes, xy, rows, face, edge, alpha=1.0, width=0.6, zorder=2):
    if len(rows):
        axes.add_collection(
            PolyCollection(
                xy[rows],
                facecolors=face,
                edgecolors=edge,
                linewidths=width,
                alpha=alpha,
                zorder=zorder,
            )
        )


def _save(figure, name: str) -> None:
    path = IMAGES / name
    figure.savefig(path, dpi=DPI)
    figure.clear()
    print(f"{path.relative_to(IMAGES.parent.parent)}  {path.stat().st_size // 1024} kB")


# ------------------------------------------------------------------ tutorial


def tutorial() -> None:
    points = pointsets.random_uniform(TUTORIAL_N, seed=TUTORIAL_SEED)
    ps = as_point_set(points)
    xy = ps.floats

    plot.plot_points(
        ps,
        IMAGES / "tutorial-1-points.png",
        labels=True,
        size=(520, 520),
        title="S: 40 points (random_uniform, seed 3)",
    )
    print("docs/images/tutorial-1-points.png")

    # step 1, one lifting: the same heights as iteration 0 of tetra_candidates(seed=1)
    child = np.random.SeedSequence(LIFT_SEED).spawn(1)[0]
    c = closest_pair.closest_pair_distance(ps.ints)
    heights = lifting.random_heights(ps.n, c, np.random.default_rng(child))
    tetrahedra = cgal.delaunay_tetrahedra(np.column_stack([ps.floats, heights]))
    kinds, quads = project_tetrahedra(ps, tetrahedra)
    valid = valid_mask(ps, quads)
    triangle_rows = tetrahedra[kinds == Projection.TRIANGLE]
    figure, axes = _figure(1200, 400, 3)
    for ax, rows, name, face, edge in (
        (axes[0], triangle_rows, "project to a triangle", "#fde3c8", "#c0501a"),
        (axes[1], quads[~valid], "to a quad with points inside", "#d9d9d9", "#555555"),
        (axes[2], quads[valid], "to a valid quad", "#b9d3ee", "#1f3b5c"),
    ):
        if rows is triangle_rows:
            # a triangle projection: the hull of the 4 points is the triangle of 3 of them
            outer = [_outer_triangle(ps, row) for row in rows]
            rows = np.array(outer, dtype=np.int64).reshape(-1, 3)
        _plane(ax, xy, f"{len(rows)} {name}")
        _polygons(ax, xy, rows, face, edge, alpha=0.25)
    figure.suptitle(f"one lifting: {len(tetrahedra)} Delaunay tetrahedra, projected", fontsize=10)
    figure.subplots_adjust(left=0.01, right=0.99, bottom=0.02, top=0.86, wspace=0.05)
    _save(figure, "tutorial-2-lifting.png")

    found = tetra_candidates(ps, iterations=TUTORIAL_K, seed=LIFT_SEED)
    plot.plot_density(
        ps,
        ps.original[found.quads],
        IMAGES / "tutorial-3-density.png",
        size=(560, 520),
        title=f"{len(found.quads)} valid candidates after K = {TUTORIAL_K} liftings",
    )
    print("docs/images/tutorial-3-density.png")
    figure, (ax,) = _figure(520, 300)
    new = np.array([it["new_valid"] for it in found.per_iteration])
    each = np.array([it["valid"] for it in found.per_iteration])
    k = np.arange(1, len(new) + 1)
    ax.plot(k, np.cumsum(new), "o-", color="#1f3b5c", label="distinct valid quads so far")
    ax.plot(k, each, "s--", color="#c0501a", label="valid quads in this lifting")
    ax.set_xlabel("lifting")
    ax.set_ylabel("quads")
    ax.set_xticks(k[::2])
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    figure.tight_layout()
    _save(figure, "tutorial-3-iterations.png")

    g = graph.intersection_graph(ps, found.quads)
    degrees = g.degrees()
    node = int(np.argsort(degrees, kind="stable")[len(degrees) // 2])  # a median-degree quad
    neighbours = g.indices[g.indptr[node] : g.indptr[node + 1]]
    figure, axes = _figure(1000, 460, 2)
    _plane(axes[0], xy, f"quad {node} and its {len(neighbours)} neighbours in G")
    _polygons(axes[0], xy, found.quads[neighbours], "none", "#1f3b5c", width=0.5)
    _polygons(
        axes[0], xy, found.quads[[node]], "#e06666", "#990000", alpha=0.8, width=1.2, zorder=2.5
    )
    axes[1].hist(degrees, bins=20, color="#b9d3ee", edgecolor="#1f3b5c")
    axes[1].set_xlabel("degree in the intersection graph")
    axes[1].set_ylabel("quads")
    axes[1].set_title(f"G: {g.n} nodes, {g.m} edges", fontsize=9)
    figure.tight_layout()
    _save(figure, "tutorial-4-graph.png")

    for solver in ("greedy", "exact"):
        result = quadrangulate(points, iterations=TUTORIAL_K, seed=LIFT_SEED, mis=solver)
        plot.plot_result(
            result,
            IMAGES / f"tutorial-5-{solver}.png",
            labels=True,
            size=(480, 480),
            title=f"mis={solver!r}: {len(result.quads)} quads, rate {result.rate:.2f}%",
        )
        print(f"docs/images/tutorial-5-{solver}.png")
    mesh = complete_mesh(result)
    plot.plot_result(mesh, IMAGES / "tutorial-6-mesh.png", size=(480, 480))
    print("docs/images/tutorial-6-mesh.png")
    assert mis.greedy(g).size <= mis.milp(g).size


def _outer_triangle(ps, row):
    """The 3 of 4 points whose triangle contains the fourth (a TRIANGLE projection)."""
    from exactquads.geometry.predicates import locate_in_convex_exact, orient2d_exact

    exact = ps.exact_ints()
    for k in range(4):
        rest = [int(v) for j, v in enumerate(row) if j != k]
        a, b, c = (exact[v] for v in rest)
        if orient2d_exact(a, b, c) < 0:
            rest = rest[::-1]
        if locate_in_convex_exact([exact[v] for v in rest], exact[int(row[k])]) > 0:
            return rest
    raise AssertionError("not a triangle projection")


# ------------------------------------------------------------------ why exact


def why_exact() -> None:
    u = 2.0**-53
    q, r = (12.0, 12.0), (24.0, 24.0)
    steps = np.arange(256)
    X, Y = np.meshgrid(0.5 + steps * u, 0.5 + steps * u)
    naive = np.sign((q[0] - X) * (r[1] - Y) - (q[1] - Y) * (r[0] - X))
    P = np.column_stack([X.ravel(), Y.ravel()])
    ps = as_point_set(np.vstack([P, [q, r]]))
    n = len(P)
    from exactquads.geometry.predicates import orient2d

    exact = orient2d(ps, np.arange(n), np.full(n, n), np.full(n, n + 1)).reshape(X.shape)
    from matplotlib.colors import ListedColormap

    cmap = ListedColormap(["#c0501a", "#f2f2f2", "#1f3b5c"])
    figure, axes = _figure(1100, 420, 3)
    for ax, values, title in (
        (axes[0], naive, "float64 (b-a)x(c-a)"),
        (axes[1], exact, "exactquads.geometry.predicates.orient2d"),
        (axes[2], np.where(naive == exact, 0, 1), "where float64 is wrong"),
    ):
        cm = cmap if ax is not axes[2] else ListedColormap(["#f2f2f2", "#990000"])
        ax.imshow(
            values,
            origin="lower",
            cmap=cm,
            interpolation="nearest",
            vmin=-1 if ax is not axes[2] else 0,
            vmax=1,
        )
        ax.set_xlabel("x = 0.5 + i * 2**-53")
        ax.set_ylabel("y = 0.5 + j * 2**-53")
        ax.set_title(title, fontsize=9)
    figure.suptitle(
        "orient(p, (12, 12), (24, 24)) for 256 x 256 points p near (0.5, 0.5): "
        "blue +1, grey 0, orange -1",
        fontsize=10,
    )
    figure.tight_layout()
    _save(figure, "why-exact-orient.png")

    p = (0.5 + 48 * u, 0.5 + 41 * u)
    points = [p, q, r, (10.0, 24.0), (0.0, 12.0)]
    xy = np.array(points)
    figure, (ax,) = _figure(460, 460)
    _plane(ax, xy, "quad [0, 2, 3, 4]: float64 says q = point 1 is outside")
    _polygons(ax, xy, np.array([[0, 2, 3, 4]]), "#b9d3ee", "#1f3b5c", alpha=0.6)
    for k, (x, y) in enumerate(points):
        ax.annotate(str(k), (x + 0.4, y - 1.2), fontsize=10)
    ax.annotate(
        "point 1 is 2.8e-16 inside (exactly);\nfloat64 puts it outside",
        (12, 12),
        (14, 4),
        fontsize=8,
        arrowprops={"arrowstyle": "->"},
    )
    _save(figure, "why-exact-quad.png")


# ------------------------------------------------------------------ gallery


def gallery_inputs():
    """(name, points) of the gallery, in its order (docs/gallery.md uses the same)."""
    return [
        ("grid", pointsets.grid(36)),
        ("few_lines", pointsets.few_lines(30, seed=0)),
        ("cocircular", pointsets.cocircular(20, seed=0)),
        ("duplicated", pointsets.duplicated(30, seed=0)),
        ("huge", pointsets.huge(30, seed=0)),
        ("tiny", pointsets.tiny(30, seed=0)),
        ("thirds", pointsets.thirds(30, seed=0)),
        ("double_circle", pointsets.double_circle(20)),
        ("extreme", pointsets.extreme(30)),
        ("cross", pointsets.cross(40, seed=0)),
    ]


def gallery(cgshop: Path | None) -> None:
    for name, points in gallery_inputs():
        result = quadrangulate(points, iterations=10, seed=1)
        mesh = complete_mesh(result)
        # no title: at this size plot_result pushes a long title off the top edge;
        # the page's captions say what each picture is
        plot.plot_result(mesh, IMAGES / f"gallery-{name}.png", size=(320, 320), title="")
        print(f"docs/images/gallery-{name}.png")
    if cgshop is not None:
        result = quadrangulate(cgshop / "rop0000101.txt", iterations=100, seed=1)
        plot.plot_result(result, IMAGES / "gallery-rop0000101.png", size=(420, 420), title="")
        print("docs/images/gallery-rop0000101.png")


# ------------------------------------------------------------------ README


def readme() -> None:
    points = demo_points()
    result = quadrangulate(points, iterations=100, seed=1)  # the demo's "paper" row
    plot.plot_result(
        result,
        IMAGES / "readme-paris.png",
        size=(760, 440),
        title=f"paris-0001000 (CG:SHOP), QUADs with 100 liftings: "
        f"{len(result.quads)} certified quads, rate {result.rate:.2f}%",
    )
    print("docs/images/readme-paris.png")


def shrink(path: Path, colors: int = 96) -> None:
    """Re-save a PNG with an adaptive palette (pictures of flat colours lose nothing visible)."""
    from PIL import Image

    with Image.open(path) as image:
        small = image.convert("RGB").quantize(colors=colors, dither=Image.Dither.NONE)
    small.save(path, optimize=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cgshop", type=Path, default=None, help="folder with rop0000101.txt")
    args = parser.parse_args()
    IMAGES.mkdir(exist_ok=True)
    tutorial()
    why_exact()
    gallery(args.cgshop)
    readme()
    for path in sorted(IMAGES.glob("*.png")):
        shrink(path)
        print(f"{path.name}: {path.stat().st_size // 1024} kB")


if __name__ == "__main__":
    main()
