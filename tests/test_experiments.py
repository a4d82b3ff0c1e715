"""Table 1, the figures and the demo run and report what they claim."""

import json

import pytest
from matplotlib.image import imread

from exactquads.cli import main
from exactquads.errors import InputError
from exactquads.paper import experiments
from exactquads.paper.pointsets import PAPER_TABLE1


def test_table1_rows_and_markdown():
    rows = experiments.table1(
        runs=3,
        random_sets=1,
        iterations=3,
        improved=True,
        local_time=1.0,
        exact=True,
        exact_time=2.0,
        families=["Extreme", "DoubleCircle"],
    )
    assert [row["family"] for row in rows] == ["Extreme", "DoubleCircle"]
    for row in rows:
        assert row["paper"] == PAPER_TABLE1[row["family"]].to_json()
        for method in ("quads", "pairing", "local_both", "exact_both"):
            assert 0 < row[method]["rate"] <= 100
            assert 0 < row[method]["f"] <= 1 and row[method]["alpha"] >= 90 >= row[method]["beta"]
        # local search over tetra + pairing candidates starts from greedy on a superset
        assert row["local_both"]["quads"] >= row["pairing"]["quads"]
        assert row["exact_both"]["quads"] >= row["pairing"]["quads"]
    table = experiments.format_table1(rows)
    lines = table.splitlines()
    assert "local+both rate" in lines[0] and "exact+both rate" in lines[0]
    assert all(line.count("|") == lines[0].count("|") for line in lines)
    assert len(lines) == 2 + len(rows)
    assert "| Extreme | 100 |" in lines[2] and "75.00" in lines[2] and "50.00" in lines[2]


def test_table1_optimum_column():
    rows = experiments.table1(
        runs=1, iterations=3, optimum=True, optimum_time=60.0, families=["DoubleCircle"]
    )
    (row,) = rows
    proven = row["optimum"]
    (one,) = proven["sets"]
    assert proven["bound"] == one["bound"] >= one["quads"] == proven["quads"]
    assert proven["proof"] == one["bound_by"] and proven["optimal"] == (one["status"] == "optimal")
    for method in ("quads", "pairing"):  # the optimum never has fewer; gaps to its bound
        assert one["quads"] >= row[method]["quads"]
        assert proven["gaps"][method] == proven["bound"] - row[method]["quads"]
    lines = experiments.format_table1(rows).splitlines()
    assert "optimum (quads/bound)" in lines[0] and "gap pairing" in lines[0]
    assert lines[2].count("|") == lines[0].count("|") and proven["proof"] in lines[2]


def test_table1_rejects_unknown_families():
    with pytest.raises(InputError, match="unknown Table 1 families Foo"):
        experiments.table1(families=["Foo", "Random"])


def test_median_by_rate_picks_the_middle_run():
    runs = [{"rate": r} for r in (97.0, 95.0, 96.0, 94.0, 98.0)]
    assert experiments._median_by_rate(runs)["rate"] == 96.0


@pytest.mark.parametrize(
    ("make", "kwargs", "names"),
    [
        (experiments.figure5, {"samples": 1}, ["fig5.png", "fig5.json"]),
        (experiments.figure6, {"sizes": [60, 120]}, ["fig6.png", "fig6.json"]),
        (experiments.figure7, {"iterations": 3}, ["fig7.png", "fig7.json"]),
        (
            experiments.figure8,
            {"iterations": 2},
            ["fig8-random.png", "fig8-graph.png", "fig8.json"],
        ),
        (experiments.figure9, {"samples": 1}, ["fig9.png", "fig9.json"]),
    ],
)
def test_figures_write_pictures_and_data(tmp_path, make, kwargs, names):
    paths = make(tmp_path, seed=0, **kwargs)
    assert [p.name for p in paths] == names
    for path in paths:
        if path.suffix == ".png":
            image = imread(path)
            assert image.shape[0] > 100 and image.shape[1] > 100 and image.std() > 0
        else:
            assert json.loads(path.read_text())
    if make is experiments.figure7:
        data = json.loads((tmp_path / "fig7.json").read_text())
        valid = data["Random"]["valid_per_point"]
        assert valid == sorted(valid)  # candidates only accumulate over liftings


def test_demo_certifies_and_draws(tmp_path, capsys):
    picture = tmp_path / "demo.png"
    assert main(["demo", "--plot", str(picture)]) == 0
    out = capsys.readouterr().out
    assert out.count("| valid |") == 3 and "INVALID" not in out
    assert imread(picture).shape[:2] == (800, 800)


def test_bench_reports_every_stage():
    text = experiments.bench([300], iterations=2)
    for stage in ("cgal", "graph", "mis", "certify", "total"):
        assert stage in text
