"""Extension points through the command line: a solver, a candidate source and a height
law defined outside the package, named as module:function, run end to end and certified."""

from __future__ import annotations

import json
import sys
from itertools import combinations

import numpy as np
import pytest

from exactquads import certify
from exactquads.cli import main
from exactquads.io.quadfile import read_quads
from exactquads.paper import pointsets

PLUGIN = '''
import numpy as np
from exactquads import mis

calls = []

def first_fit(problem):
    """Toy solver: vertices in order, each kept unless a kept neighbour blocks it."""
    calls.append("solver")
    graph = problem.graph
    blocked = np.zeros(graph.n, dtype=bool)
    kept = []
    for v in range(graph.n):
        if not blocked[v]:
            kept.append(v)
            blocked[graph.neighbours(v)] = True
    return kept

def squares(xy, c, rng):
    """Toy height law: c * u**2."""
    calls.append("law")
    return c * rng.random(len(xy)) ** 2

def every_four(ps, lifting):
    """Toy source: every 4-subset (the library keeps only the valid ones)."""
    calls.append("source")
    from itertools import combinations
    return np.array(list(combinations(range(ps.n), 4)), dtype=np.int64).reshape(-1, 4)
'''


@pytest.fixture
def plugin(tmp_path, monkeypatch):
    (tmp_path / "toy_plugin.py").write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.chdir(tmp_path)
    yield __import__("toy_plugin")
    sys.modules.pop("toy_plugin", None)


def _points(tmp_path, n=40):
    path = tmp_path / "points.txt"
    np.savetxt(path, pointsets.random_uniform(n, seed=2), fmt="%d")
    return path


def _run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr().out
    return code, json.loads(out)


def test_solver_and_height_law_by_module_path(plugin, tmp_path, capsys):
    points = _points(tmp_path)
    argv = ["quadrangulate", str(points), "-k", "4", "--seed", "3", "-o", "out.quads", "--json"]
    code, summary = _run(
        argv + ["--mis", "toy_plugin:first_fit", "--heights", "toy_plugin:squares"], capsys
    )
    assert code == 0 and summary["quads"] > 0
    assert plugin.calls.count("solver") == 1 and plugin.calls.count("law") == 4
    quads = read_quads(tmp_path / "out.quads")
    assert certify(str(points), quads).valid
    # the law changed what CGAL was given: a different candidate count than uniform
    code, uniform = _run(argv, capsys)
    assert code == 0 and uniform["valid_quads"] != summary["valid_quads"]


def test_candidate_source_by_module_path(plugin, tmp_path, capsys):
    points = _points(tmp_path, n=9)
    argv = ["quadrangulate", str(points), "--candidates", "toy_plugin:every_four", "--mis", "exact"]
    code, summary = _run(argv + ["--json", "-o", "out.quads"], capsys)
    assert code == 0 and plugin.calls == ["source"]
    assert certify(str(points), read_quads(tmp_path / "out.quads")).valid
    # every valid quad was a candidate: as many as brute force finds valid among all 4-subsets
    assert summary["valid_quads"] == _valid_by_brute_force(np.loadtxt(points, dtype=np.int64))


def _valid_by_brute_force(xy) -> int:
    count = 0
    for quad in combinations(range(len(xy)), 4):
        for order in ((0, 1, 2, 3), (0, 1, 3, 2), (0, 2, 1, 3)):
            rows = [quad[i] for i in order]
            if certify(xy, [rows]).valid:
                count += 1
                break
    return count


@pytest.mark.parametrize(
    "option, value, message",
    [
        ("--mis", "no_such_module:f", "cannot load"),
        ("--mis", "json:nothing_here", "cannot load"),
        ("--mis", "nosuch", "mis must be one of"),
        ("--candidates", "nosuch", "candidates must be one of"),
        ("--heights", "nosuch", "heights must be one of"),
    ],
)
def test_unknown_plugins_are_one_line_errors(tmp_path, capsys, monkeypatch, option, value, message):
    monkeypatch.chdir(tmp_path)
    code = main(["quadrangulate", str(_points(tmp_path)), "-k", "2", option, value])
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1
