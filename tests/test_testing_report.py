"""exactquads.testing in someone else's suite: every failure reproduces from its
report (the snippet at the end of a message, the exact draw a strategy notes),
messages quote the caller's values, the kit's own errors name the row, and
importing the kit stays cheap."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import textwrap
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

from exactquads.errors import InputError
from exactquads.geometry.points import as_point_set
from exactquads.testing import (
    assert_segment_intersections,
    assert_valid_mesh,
    assert_valid_quadrangulation,
    assert_valid_triangulation,
    literal,
)
from exactquads.testing import strategies as eqs
from exactquads.testing.reproduce import SNIPPET_ROWS

ROOT = Path(__file__).resolve().parent.parent
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def message(check, *args, **kwargs) -> str:
    with pytest.raises(AssertionError) as error:
        check(*args, **kwargs)
    return str(error.value)


def reproduction(text: str) -> str:
    """The snippet a message ends with."""
    head, marker, code = text.partition("\nReproduce with:\n")
    assert marker, text
    return code


def run_snippets(snippets: list[str]) -> list[str]:
    """Each snippet run in a fresh namespace of one new Python process: the
    message of the AssertionError it raises ('' if none)."""
    program = textwrap.dedent(
        """
        import json, sys
        out = []
        for code in json.load(sys.stdin):
            try:
                exec(code, {})
                out.append("")
            except AssertionError as error:
                out.append(str(error))
        print(json.dumps(out))
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", program],
        input=json.dumps(snippets),
        capture_output=True,
        text=True,
        env=ENV,
        cwd=ROOT,
        check=True,
    )
    return json.loads(done.stdout)


HUGE = np.array([[1e30, 1e30], [1e30 + 2**50, 1e30], [1e30, 1e30 + 2**50], [1e30 - 2**50, 1e30]])
MIXED = [
    (Fraction(1, 3), Decimal("0.5")),
    ("2", sympy.Rational(1, 7)),
    (2.5, 3),
    (0, "1/3"),
    (Fraction(1, 3), Decimal("0.50")),  # a duplicate of point 0, written otherwise
]
FAILURES = [
    (assert_valid_quadrangulation, (HUGE, [[0, 1, 2, 3]]), {}),
    (assert_valid_quadrangulation, (MIXED, [[0, 1, 2, 3], [4, 1, 2, 3]]), {}),
    (assert_valid_quadrangulation, (MIXED, [[0, 1, 2, 3]]), {"strict_duplicates": True}),
    (assert_valid_quadrangulation, (HUGE, [[0, 1, 2]]), {}),
    (assert_valid_quadrangulation, (HUGE, [[0, 1, 2, 3], [0, 1]]), {}),
    (assert_valid_quadrangulation, (HUGE, [[0, 1, 2, 2.5]]), {}),
    (assert_valid_quadrangulation, (HUGE, np.array([[0, 1, 2, 7]])), {}),
    (assert_valid_quadrangulation, (HUGE, None), {}),
    (assert_valid_mesh, (HUGE, [], [[0, 1, 2]]), {}),
    (assert_valid_mesh, ([(0, 0), (2, 0), (1, 1)], [[0, 1, 2, 2]], [[0, 1, 2], [0, 1, 2]]), {}),
    (assert_valid_triangulation, (HUGE, np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1]])), {}),
    (assert_valid_triangulation, ([(0, 0), (1, 1), (2, 2)], [[0, 1, 2]]), {}),
    (assert_segment_intersections, (HUGE.reshape(2, 4), [(0, 1, "cross")]), {}),
    (assert_segment_intersections, ([[0, 0, 2, 2], [0, 2, 2, 0.5]], [(0, 1), "x"]), {}),
]


def test_every_message_ends_with_a_snippet_that_fails_the_same_way():
    messages = [message(check, *args, **kwargs) for check, args, kwargs in FAILURES]
    again = run_snippets([reproduction(text) for text in messages])
    assert again == messages


def test_the_snippet_passes_once_the_answer_is_right():
    text = message(assert_valid_quadrangulation, HUGE, [[0, 1, 2, 3]])
    fixed = reproduction(text).replace("quads = [[0, 1, 2, 3]]", "quads = []")
    assert run_snippets([fixed]) == [""]


def test_messages_quote_the_callers_values():
    text = message(assert_valid_quadrangulation, HUGE, [[0, 1, 2, 3]])
    assert "(1e+30, 1e+30)" in text and "(1.0000000000000011e+30, 1e+30)" in text
    assert "999999999999999" not in text  # no exact integers for the caller's floats
    text = message(assert_valid_quadrangulation, MIXED, [[0, 1, 2, 3]])
    assert "(1/3, 0.5) (2, 1/7) (2.5, 3) (0, 1/3)" in text
    text = message(assert_segment_intersections, [[0.0, 0, 2, 2], [0, 2, 2, 0]], [])
    assert "cross at (1.0, 1.0)" in text and "segment 0 = (0.0, 0)-(2, 2)" in text
    text = message(assert_segment_intersections, [[0, 0, 1, 3], [0, 1, 1, 0]], [])
    assert "cross at (1/4, 3/4)" in text


@pytest.mark.parametrize(
    "quads, row",
    [
        ([[0, 1, 2]], "bad_shape: quad row 0 does not have 4 point indices"),
        ([[0, 1, 2, 3], [0, 1, 2, 3, 4]], "bad_shape: quad row 1 does not have 4"),
        ([[0, 1, 2, 3], [0, 1]], "quad row 1 = [0, 1]: (1e+30, 1e+30)"),
        ([[0, 1, 2, "3"]], "quads row 0: '3' is not an integer point index"),
        ([[0, 1, 2, 0.5]], "quads row 0: 0.5 is not an integer point index"),
        ([[0, 1, 2, None]], "quads row 0: None is not an integer point index"),
        ([5], "quads row 0: 5 is not a row of point indices"),
        ([[0, 1, 2, 9]], "index_out_of_range: quad row 0 = [0, 1, 2, 9]"),
        (None, "quads must be a sequence of index rows"),
    ],
)
def test_a_bad_answer_fails_the_assertion_naming_the_row(quads, row):
    assert row in message(assert_valid_quadrangulation, HUGE, quads)


def test_ragged_and_short_rows_in_every_assertion():
    assert "triangle row 1 does not have 3" in message(
        assert_valid_mesh, HUGE, [], [[0, 1, 2], [0, 1]]
    )
    assert "quad row 0 does not have 4" in message(assert_valid_mesh, HUGE, [[0, 1, 2]], [])
    assert "triangle row 0 does not have 3" in message(
        assert_valid_triangulation, HUGE, np.array([[0, 1, 2, 3]])
    )
    text = message(assert_segment_intersections, [[0, 0, 1, 1]], [(0,), (0, 1, 2, 3)])
    assert "bad_claim: claim row 0 = (0,)" in text and "bad_claim: claim row 1" in text


def test_a_bad_call_raises_input_error():
    for points in ([(0, 0), ("x", 1)], [(0, 0, 0)], [], 5):
        with pytest.raises(InputError):
            assert_valid_quadrangulation(points, [])
    with pytest.raises(InputError, match="strict_duplicates must be True or False"):
        assert_valid_quadrangulation(HUGE, [], strict_duplicates="yes")
    with pytest.raises(InputError, match="needs triangles"):
        assert_valid_mesh(HUGE, [], None)
    with pytest.raises(InputError, match="shape"):
        assert_segment_intersections([[0, 0, 1]], [])


def test_answers_given_once_are_read_once():
    rows = (row for row in [[0, 1, 2, 3]])
    text = message(assert_valid_quadrangulation, iter(map(tuple, HUGE.tolist())), rows)
    assert "quads = [[0, 1, 2, 3]]" in text and "points = [(1e+30, 1e+30)," in text


# ------------------------------------------------------------ strategy notes


def draw_and_note(strategy) -> tuple[object, list[str]]:
    """One draw of `strategy` inside a failing hypothesis test, and the notes
    of the failure report."""
    drawn = []

    @settings(max_examples=1, database=None, derandomize=True, phases=[Phase.generate])
    @given(strategy)
    def fail(value):
        drawn.append(value)
        raise AssertionError("fail")

    with pytest.raises(AssertionError) as error:
        fail()
    return drawn[-1], getattr(error.value, "__notes__", [])


def same(a, b) -> bool:
    """Equal values of equal types, all the way down (arrays: dtype too)."""
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and a.tolist() == b.tolist()
    if isinstance(a, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(map(same, a, b))
    return type(a) is type(b) and a == b and str(a) == str(b)


NOTED = [
    ("near_degenerate", {}),
    ("huge", {}),
    ("tiny", {"form": "mixed"}),
    ("point_sets", {"form": "mixed"}),
    ("with_duplicates", {"form": "str"}),
    ("grids", {"form": "int"}),
    ("rationals", {}),
    ("collinear", {"form": "fraction", "flat": "only"}),
    ("segments", {}),
]


@pytest.mark.parametrize("name, options", NOTED)
def test_every_draw_is_noted_in_a_form_that_rebuilds_it_exactly(name, options):
    for seed in range(3):
        strategy = getattr(eqs, name)(**options)
        value, notes = draw_and_note(st.just(seed).flatmap(lambda _, s=strategy: s))
        noted = [n for n in notes if n.startswith(f"{name}() drew: ")]
        assert len(noted) == 1, notes
        source, _, imports = noted[0].removeprefix(f"{name}() drew: ").partition("  # ")
        namespace: dict = {}
        exec(imports.replace("; ", "\n"), namespace)
        assert same(value, eval(source, namespace))


@settings(max_examples=30)
@given(eqs.point_sets(form="mixed"))
def test_literal_rebuilds_any_input_exactly(points):
    source, imports = literal(points)
    namespace: dict = {}
    exec("\n".join(imports), namespace)
    assert same(points, eval(source, namespace))


def test_literal_forms():
    assert literal(np.float32(0.1))[0] == "np.float32(0.10000000149011612)"  # exact
    assert literal([float("nan"), float("-inf")])[0] == "[float('nan'), float('-inf')]"
    assert literal((1,))[0] == "(1,)"
    assert literal(np.array([[1, 2]]))[0] == "np.array([[1, 2]], dtype=np.int64)"
    assert literal(sympy.Integer(3))[0] == "sympy.Rational(3, 1)"


# ------------------------------------------------- done when: paste a report

USER_TESTS = """
import numpy as np
from hypothesis import given, settings
from scipy.spatial import Delaunay, QhullError
from exactquads.testing import assert_valid_triangulation
from exactquads.testing import strategies as eqs


def float_triangulation(points):
    try:
        return Delaunay(np.asarray(points, dtype=np.float64)).simplices.tolist()
    except QhullError:
        return []


@settings(max_examples=100, derandomize=True, database=None, deadline=None)
@given(eqs.near_degenerate(flat="forbid"))
def test_float_triangulation(points):
    assert_valid_triangulation(points, float_triangulation(points))
"""


def pytest_run(directory: Path, name: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pytest", name, "-q", "--tb=native", "-p", "no:cacheprovider"],
        cwd=directory,
        capture_output=True,
        text=True,
        env=ENV,
    )


def failure_text(output: str) -> str:
    """The AssertionError message in a native traceback (up to the snippet)."""
    start = output.index("AssertionError: Not a valid")
    return output[start : output.index("Reproduce with:", start)]


def test_a_failing_report_pasted_into_a_new_test_fails_the_same_way(tmp_path):
    (tmp_path / "test_user.py").write_text(USER_TESTS)
    first = pytest_run(tmp_path, "test_user.py")
    assert first.returncode == 1, first.stdout + first.stderr
    report = first.stdout
    # the strategy's note: the exact input, pasted into a new test of the same code
    drawn = re.search(r"near_degenerate\(\) drew: (.*?)  # import numpy as np\n", report)
    assert drawn, report
    (tmp_path / "test_pasted.py").write_text(
        "import numpy as np\n"
        "from exactquads.testing import assert_valid_triangulation\n"
        "from test_user import float_triangulation\n\n\n"
        "def test_pasted():\n"
        f"    points = {drawn.group(1)}\n"
        "    assert_valid_triangulation(points, float_triangulation(points))\n"
    )
    again = pytest_run(tmp_path, "test_pasted.py")
    assert again.returncode == 1
    assert failure_text(again.stdout) == failure_text(report)
    # the message's snippet, pasted into a new Python process
    snippet = report[report.index("Reproduce with:\n") :].split("\n", 1)[1]
    snippet = snippet[: snippet.index("assert_valid_triangulation(points, triangles)")]
    snippet += "assert_valid_triangulation(points, triangles)\n"
    pasted = subprocess.run(
        [sys.executable, "-c", snippet], capture_output=True, text=True, env=ENV, cwd=tmp_path
    )
    assert pasted.returncode == 1
    assert failure_text(pasted.stderr) == failure_text(report)


# -------------------------------------------------------------- import cost


def test_importing_the_kit_is_cheap():
    code = textwrap.dedent(
        """
        import sys
        import exactquads.testing as kit
        heavy = ("CGAL", "scipy", "matplotlib", "networkx", "highspy", "exactquads.pipeline",
                 "exactquads.quads", "exactquads.mesh")
        loaded = [m for m in (*heavy, "hypothesis") if m in sys.modules]
        assert not loaded, loaded
        kit.strategies
        assert "hypothesis" in sys.modules
        loaded = [m for m in heavy if m in sys.modules]
        assert not loaded, loaded
        """
    )
    subprocess.run([sys.executable, "-c", code], check=True, env=ENV, cwd=ROOT)


def test_the_testing_extra_needs_only_hypothesis():
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extra = project["optional-dependencies"]["testing"]
    assert [re.split(r"[<>=!~ \[]", d)[0] for d in extra] == ["hypothesis"]


def test_caller_points_of_a_point_set_and_a_file(tmp_path):
    path = tmp_path / "points.txt"
    path.write_text("0 0\n4 0\n4 4\n0 4\n1 2\n")
    for points in (path, str(path), as_point_set(path)):
        text = message(assert_valid_quadrangulation, points, [[0, 1, 2, 3]])
        assert "point 4 = (1, 2)" in text
    again = run_snippets(
        [reproduction(message(assert_valid_quadrangulation, path, [[0, 1, 2, 3]]))]
    )
    assert "point 4 = (1, 2)" in again[0]


def test_inputs_beyond_the_snippet_limit_are_not_written_out():
    points = [(x, x * x) for x in range(SNIPPET_ROWS + 1)]
    text = message(assert_valid_quadrangulation, points, [[0, 1, 2, 2]])
    assert f"points = ...  # {SNIPPET_ROWS + 1} rows: too many to write out here" in text
    assert "quads = [[0, 1, 2, 2]]" in text
