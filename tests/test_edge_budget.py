"""The intersection graph's edge budget: dense inputs keep their first candidates."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from exactquads import certify, quadrangulate
from exactquads.geometry.points import as_point_set
from exactquads.paper import pointsets
from exactquads.quads import budget
from exactquads.quads.candidates import candidate_quads
from exactquads.quads.graph import intersection_graph
from exactquads.tiling import tiled_quadrangulate


@pytest.fixture
def double_circle():
    return pointsets.FAMILIES["DoubleCircle"].generate(40, seed=0)


def test_a_dense_input_is_cut_to_the_budget_and_stays_certified(monkeypatch, double_circle):
    full = quadrangulate(double_circle, iterations=20, seed=1)
    assert "edge_budget" not in full.stats  # 40 points: far below the real budget
    monkeypatch.setattr(budget, "EDGE_BUDGET", full.stats["graph_edges"] // 10)
    monkeypatch.setattr(budget, "EDGES_PER_POINT", 0)
    cut = quadrangulate(double_circle, iterations=20, seed=1)
    info = cut.stats["edge_budget"]
    assert info["of"] == full.stats["valid_quads"] and info["kept"] == cut.stats["valid_quads"]
    assert info["kept"] < info["of"]
    # the sampled estimate of the full graph, against the full graph itself
    true_edges = full.stats["graph_edges"]
    assert abs(info["estimated_edges"] - true_edges) < 0.25 * true_edges
    assert cut.stats["graph_edges"] <= 2 * info["budget"]
    assert certify(double_circle, cut.quads).valid and len(cut.quads) > 0


def test_the_kept_candidates_are_the_first_in_lifting_order(monkeypatch, double_circle):
    ps = as_point_set(double_circle)
    found = candidate_quads(ps, iterations=20, seed=1)
    edges = intersection_graph(ps, found.quads).m
    monkeypatch.setattr(budget, "EDGE_BUDGET", edges // 4)
    monkeypatch.setattr(budget, "EDGES_PER_POINT", 0)
    kept, info = budget.within_edge_budget(ps, found.quads, found.first_iteration, seed=1)
    kept = replace(found, quads=found.quads[kept], first_iteration=found.first_iteration[kept])
    rows = {tuple(r) for r in kept.quads.tolist()}
    pairs = zip(found.quads.tolist(), found.first_iteration, strict=True)
    dropped = [first for quad, first in pairs if tuple(quad) not in rows]
    assert len(rows) == info["kept"] and dropped
    assert max(kept.first_iteration) <= min(dropped)  # a prefix of the liftings' order
    assert (np.lexsort(kept.quads.T[::-1]) == np.arange(len(kept.quads))).all()  # still sorted


def test_ordinary_inputs_are_untouched(monkeypatch):
    xy = np.random.default_rng(5).integers(0, 2**20, size=(400, 2))
    default = quadrangulate(xy, iterations=10, seed=2)
    monkeypatch.setattr(budget, "EDGE_BUDGET", 10**18)
    unlimited = quadrangulate(xy, iterations=10, seed=2)
    assert "edge_budget" not in default.stats
    assert default.quads.tolist() == unlimited.quads.tolist()


def test_a_dense_tile_is_cut_to_the_budget_and_the_union_stays_certified(monkeypatch):
    # A double circle split in tiles: each tile's graph is capped on its own.
    points = pointsets.FAMILIES["DoubleCircle"].generate(120, seed=0)
    full = tiled_quadrangulate(points, tile_size=40, iterations=10, seed=3, seams=False)
    assert not any("edge_budget" in t for t in full.stats["per_tile"])
    most = max(t["edges"] for t in full.stats["per_tile"])
    monkeypatch.setattr(budget, "EDGE_BUDGET", most // 8)
    monkeypatch.setattr(budget, "EDGES_PER_POINT", 0)
    cut = tiled_quadrangulate(points, tile_size=40, iterations=10, seed=3)
    capped = [t for t in cut.stats["per_tile"] if "edge_budget" in t]
    assert capped
    for tile in capped:
        info = tile["edge_budget"]
        assert info["kept"] < info["of"] and tile["kept"] <= info["kept"]
        assert tile["edges"] <= 3 * info["budget"]
    assert certify(points, cut.quads).valid and len(cut.quads) > 0
