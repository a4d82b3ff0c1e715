"""``exactquads optimum``: the proven maximum partial quadrangulation from the shell."""

from __future__ import annotations

import json

import numpy as np

from exactquads import certify
from exactquads.cli import main
from exactquads.io.quadfile import read_quads
from exactquads.paper import pointsets


def test_optimum_of_a_grid_is_the_counting_bound(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    points = tmp_path / "grid.txt"
    np.savetxt(points, [(x, y) for x in range(4) for y in range(4)], fmt="%d")
    assert main(["optimum", str(points), "-o", "best.quads", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    # n = 16, h = 12: q = 16 - 6 - 1 = 9 quads, and a 3 x 3 grid of unit squares has 9
    assert summary["quads"] == 9 and summary["status"] == "optimal"
    assert summary["bound"] == 9 and summary["bound_scope"] == "points"
    assert summary["gap"] == 0 and "proof" in summary
    assert certify(str(points), read_quads("best.quads")).valid


def test_optimum_text_names_status_and_bound(tmp_path, capsys):
    points = tmp_path / "square.txt"
    points.write_text("0 0\n2 0\n2 2\n0 2\n1 3\n")
    assert main(["optimum", str(points)]) == 0
    out = capsys.readouterr().out
    assert "optimal: at most 1 quads over all valid quads" in out


def test_optimum_refuses_a_bad_time_limit(tmp_path, capsys):
    points = tmp_path / "square.txt"
    points.write_text("0 0\n2 0\n2 2\n0 2\n")
    for value in ("-1", "nan", "inf"):
        assert main(["optimum", str(points), "--time-limit", value]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "time" in err


def test_certificate_round_trip_and_tampering(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    np.savetxt("points.txt", pointsets.random_uniform(12, seed=7), fmt="%d")
    assert main(["optimum", "points.txt", "-o", "best.quads", "--certificate", "b.json"]) == 0
    capsys.readouterr()
    assert main(["certify", "points.txt", "best.quads", "--bound-certificate", "b.json"]) == 0
    out = capsys.readouterr().out
    assert "bound certificate: proven: at most" in out and "; optimal:" in out
    data = json.loads((tmp_path / "b.json").read_text())
    data["side_duals"][0][2] += 3 * data["scale"]
    (tmp_path / "bad.json").write_text(json.dumps(data))
    argv = ["certify", "points.txt", "best.quads", "--bound-certificate", "bad.json", "--json"]
    assert main(argv) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["valid"] and not report["bound_certificate"]["valid"]
    (tmp_path / "junk.json").write_text("{}")
    assert main(["certify", "points.txt", "best.quads", "--bound-certificate", "junk.json"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
