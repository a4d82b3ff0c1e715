"""The plugin boundary (exactquads.plugins): every hostile plugin of
tests/hostile_plugins.py, through the API (an InputError naming the plugin,
what it returned and what was expected) and the command line (exit 2, one
line, no traceback; with --workers 2 where the plugin runs in the workers);
a solver's claim is labelled as its own; executors are checked too."""

from __future__ import annotations

import json
import sys
from concurrent.futures import ThreadPoolExecutor

import hostile_plugins as hostile
import networkx as nx
import numpy as np
import pytest

import exactquads
from exactquads import InputError, mis
from exactquads.cli import main
from exactquads.optimum import maximum_quadrangulation
from exactquads.paper import pointsets
from exactquads.quads import tetra

POINTS = pointsets.random_uniform(40, seed=2)

#: (option, plugin, what the one line says besides the plugin's name)
CASES = [
    ("mis", "solver_raises", "raised Boom: the solver blew up"),
    ("mis", "solver_none", "returned None; expected an MISResult or the vertices"),
    ("mis", "solver_int", "returned int 3; expected"),
    ("mis", "solver_float_vertices", "(dtype float64)"),
    ("mis", "solver_strings", "returned str '0 1'; expected"),
    ("mis", "solver_out_of_range", "of a graph on 0.."),
    ("mis", "solver_negative", "(vertex -1 of a graph"),
    ("mis", "solver_duplicates", "(vertex 0 twice)"),
    ("mis", "solver_two_dimensional", "(shape (2, 1))"),
    ("mis", "solver_not_independent", "are adjacent)"),
    ("mis", "solver_bad_result", "(status 'proven')"),
    ("mis", "solver_treacherous", "_Treacherous (its repr raised); expected"),
    ("candidates", "source_raises", "raised Boom: the source blew up"),
    ("candidates", "source_none", "returned None; expected an (m, 4) integer array"),
    ("candidates", "source_garbage", "returned str 'garbage'"),
    ("candidates", "source_float_rows", "got dtype float64"),
    ("candidates", "source_out_of_range", "index 43 is outside 0..39"),
    ("candidates", "source_wrong_shape", "got shape (1, 3)"),
    ("candidates", "source_ragged", "not an array of point indices"),
    ("candidates", "source_fake_result", "are not distinct valid quads"),
    ("candidates", "source_treacherous", "reading it raised Boom: cannot"),
    ("heights", "law_raises", "raised Boom: the law blew up"),
    ("heights", "law_none", "returned None; expected 40 finite real heights"),
    ("heights", "law_complex", "(dtype complex128)"),
    ("heights", "law_nan", "(nan at row 0)"),
    ("heights", "law_wrong_shape", "(shape (40, 2))"),
    ("heights", "law_strings", "(dtype <U4)"),
    ("heights", "law_treacherous", "reading it raised Boom: cannot convert me"),
]
KIND = {"mis": "solver", "candidates": "candidate source", "heights": "height law"}


@pytest.fixture
def points_file(tmp_path):
    path = tmp_path / "points.txt"
    np.savetxt(path, POINTS, fmt="%d")
    return path


def one_line(status, err, *fragments):
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in err, err


@pytest.mark.parametrize("option, name, says", CASES)
def test_every_hostile_plugin_is_a_named_input_error(option, name, says):
    plugin = getattr(hostile, name)
    with pytest.raises(InputError) as caught:
        exactquads.quadrangulate(POINTS, iterations=3, seed=1, **{option: plugin})
    message = str(caught.value)
    assert message.startswith(f"{KIND[option]} 'hostile_plugins:{name}' ")
    assert says in message and "\n" not in message and "EXACTQUADS_TRACEBACK" not in message


@pytest.mark.parametrize("option, name, says", CASES)
def test_every_hostile_plugin_is_one_line_on_the_command_line(
    option, name, says, points_file, capsys
):
    status = main(
        ["quadrangulate", str(points_file), "-k", "3", f"--{option}", f"hostile_plugins:{name}"]
    )
    out, err = capsys.readouterr()
    one_line(status, err, f"exactquads: error: {KIND[option]} 'hostile_plugins:{name}'", says)
    assert out == "" and ("EXACTQUADS_TRACEBACK=1 for its traceback" in err) == says.startswith(
        "raised"
    )


@pytest.mark.parametrize("name, says", [("law_raises", "raised Boom"), ("law_nan", "nan at row 0")])
def test_a_law_failing_in_worker_processes_is_one_line(name, says, points_file, capsys):
    argv = ["quadrangulate", str(points_file), "-k", "4", "--workers", "2", "--heights"]
    status = main([*argv, f"hostile_plugins:{name}"])
    one_line(status, capsys.readouterr().err, f"height law 'hostile_plugins:{name}'", says)


def test_a_law_failing_in_tiles_on_worker_processes_is_one_line(tmp_path, capsys):
    path = tmp_path / "many.txt"
    np.savetxt(path, pointsets.random_uniform(1500, seed=4), fmt="%d")
    argv = ["quadrangulate", str(path), "-k", "2", "--tile-size", "500", "--workers", "2"]
    status = main([*argv, "--heights", "hostile_plugins:law_complex"])
    one_line(status, capsys.readouterr().err, "law 'hostile_plugins:law_complex'", "complex128")


def test_the_traceback_is_printed_on_request(points_file, capsys, monkeypatch):
    monkeypatch.setenv("EXACTQUADS_TRACEBACK", "1")
    argv = ["quadrangulate", str(points_file), "-k", "2", "--workers", "2"]
    status = main([*argv, "--heights", "hostile_plugins:law_raises"])
    err = capsys.readouterr().err
    assert status == 2 and err.startswith("Traceback") and "in law_raises" in err
    assert err.strip().splitlines()[-1] == (
        "exactquads: error: height law 'hostile_plugins:law_raises' raised Boom: the law blew up"
    )


def test_a_module_that_raises_on_import_is_one_line(points_file, tmp_path, capsys, monkeypatch):
    (tmp_path / "broken_plugin.py").write_text("raise RuntimeError('no import for you')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        status = main(["quadrangulate", str(points_file), "--mis", "broken_plugin:solve"])
    finally:
        sys.modules.pop("broken_plugin", None)
    one_line(status, capsys.readouterr().err, "cannot load", "RuntimeError: no import for you")


def test_complex_heights_given_as_values_are_refused_not_cast():
    heights = np.full(len(POINTS), 0.5) + 0.25j
    with pytest.raises(InputError, match="not an array of real numbers"):
        tetra.tetra_candidates(POINTS, heights=heights)


# ---------------------------------------------------------------- claims


def test_a_false_optimal_claim_is_labelled_and_not_called_proven(points_file, capsys):
    result = exactquads.quadrangulate(POINTS, iterations=3, mis=hostile.solver_false_optimal)
    name = "hostile_plugins:solver_false_optimal"
    assert len(result.quads) == 1 and result.status == "feasible"
    assert result.bound == result.stats.mis_bound == 35  # floor(q), the library's bound
    assert result.stats.mis_status == "feasible"
    assert result.stats.proven_by == f"claim of solver {name!r}"
    claim = {"solver": name, "status": "optimal", "bound": 1, "checked": False}
    assert result.stats.mis_detail["claim"] == claim
    assert f"solver {name!r} claims optimal, bound 1: its claim, not checked" in result.summary()
    status = main(["quadrangulate", str(points_file), "-k", "3", "--mis", name])
    out = capsys.readouterr().out
    assert status == 0 and "feasible: at most 35 quads" in out and "optimal:" not in out
    assert "its claim, not checked" in out
    status = main(["quadrangulate", str(points_file), "-k", "3", "--mis", name, "--json"])
    summary = json.loads(capsys.readouterr().out)
    assert (summary["status"], summary["mis_status"], summary["mis_bound"]) == ("feasible",) * 2 + (
        35,
    )
    assert summary["proven_by"] == f"claim of solver {name!r}"
    assert summary["mis_detail"]["claim"] == claim


def test_a_claim_the_library_can_check_is_proven_by_counting():
    points = pointsets.random_uniform(14, seed=2)  # greedy 8 quads, the optimum 9 = floor(q)
    result = exactquads.quadrangulate(points, iterations=10, seed=1, mis=hostile.solver_exact_claim)
    assert len(result.quads) == 9 and result.status == "optimal"
    assert result.stats.proven_by == "counting-bound"
    assert result.stats.mis_detail["claim"]["checked"] is True
    assert "its claim" not in result.summary()


def test_claims_on_a_graph_are_checked_only_against_the_callers_bound():
    def cold(problem):  # no start: the claim is all there is
        return hostile.solver_start(problem) if problem.start is not None else [0, 2, 4, 6]

    mis.register_solver("claimer", cold, warm_start=False)
    try:
        unchecked = mis.solve(nx.cycle_graph(9), "claimer")
        checked = mis.solve(nx.cycle_graph(9), "claimer", upper_bound=4)
    finally:
        del mis.SOLVERS["claimer"]
    assert unchecked.status == "feasible" and unchecked.bound is None
    assert checked.status == "optimal" and checked.bound == 4
    false = mis.solve(nx.cycle_graph(9), hostile.solver_false_optimal)
    assert false.status == "feasible" and false.bound is None and false.size == 1
    assert false.log["claim"] == {
        "solver": "hostile_plugins:solver_false_optimal",
        "status": "optimal",
        "bound": 1,
        "checked": False,
    }
    with pytest.raises(InputError, match="bound 0 below its own set"):
        mis.solve(
            nx.cycle_graph(9),
            lambda problem: hostile.MISResult(np.array([0]), 1, "x", "feasible", 0, 0.0),
        )


# ---------------------------------------------------------------- executors


@pytest.mark.parametrize("function", [exactquads.quadrangulate, maximum_quadrangulation])
@pytest.mark.parametrize(
    "executor, says",
    [
        ("pool", "executor must be a concurrent.futures.Executor .* got str 'pool'"),
        (3, "got int 3"),
        (hostile.ExecutorRaises(2), "executor 'hostile_plugins:ExecutorRaises' raised Boom"),
        (hostile.ExecutorDrops(2), "map returned 2 results for 3 tasks"),
    ],
)
def test_a_bad_executor_is_a_named_input_error(function, executor, says):
    with pytest.raises(InputError, match=says):
        function(POINTS, iterations=3, executor=executor, time_limit=5)


def test_a_good_executor_gives_the_serial_answer():
    serial = exactquads.quadrangulate(POINTS, iterations=4, seed=3)
    with ThreadPoolExecutor(2) as pool:
        pooled = exactquads.quadrangulate(POINTS, iterations=4, seed=3, executor=pool)
    assert np.array_equal(serial.quads, pooled.quads)


@pytest.mark.parametrize(
    "option, name",
    [("mis", "solver_vandal"), ("candidates", "source_vandal"), ("heights", "law_vandal")],
)
def test_a_plugin_cannot_change_the_librarys_data(option, name):
    """What a plugin is handed is read-only: writing into it is the plugin's error."""
    with pytest.raises(
        InputError, match=f"'hostile_plugins:{name}' raised ValueError: .*read-only"
    ):
        exactquads.quadrangulate(POINTS, iterations=3, **{option: getattr(hostile, name)})


def test_plugins_that_call_the_library_on_read_only_data_give_its_answer():
    points = pointsets.random_uniform(200, seed=5)
    base = exactquads.quadrangulate(points, iterations=4, seed=2, candidates="both")
    for options in (
        {"candidates": hostile.source_delegate},
        {"candidates": "both", "heights": hostile.law_delegate},
    ):
        result = exactquads.quadrangulate(points, iterations=4, seed=2, **options)
        assert np.array_equal(result.quads, base.quads) and result.certified
