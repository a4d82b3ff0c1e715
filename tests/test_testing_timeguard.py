"""exactquads.testing.time_limited: a hang or a crash of the code under test
becomes a failing example with its input, whatever kind of code hangs."""

from __future__ import annotations

import faulthandler
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

from exactquads.errors import InputError
from exactquads.testing import TimeLimitExceeded, time_limited

ROOT = Path(__file__).resolve().parent.parent


def spin(points, *, rounds=1):
    """Pure Python that never returns."""
    while rounds:
        rounds += 1


def backtrack(points):
    """C code that never returns in time and holds the GIL (no signal gets in)."""
    return re.match(r"(a+)+$", "a" * 64 + "b")


def crash(points):
    faulthandler.disable()  # pytest's handler would print this child's stack into the log
    os.kill(os.getpid(), signal.SIGSEGV)


def fail(points):
    raise KeyError(f"no {len(points)}")


def mesh_or_hang(points):
    """Returns on up to 5 points, hangs beyond."""
    if len(points) > 5:
        spin(points)
    return len(points)


@pytest.mark.parametrize("function", [spin, backtrack])
def test_a_hang_is_stopped_and_reported_with_its_input(function):
    points = np.array([[0.1, 1e30]])
    start = time.monotonic()
    with pytest.raises(TimeLimitExceeded) as error:
        time_limited(function, seconds=0.5)(points)
    assert time.monotonic() - start < 5
    text = str(error.value)
    assert text.startswith(f"{function.__name__}(points) did not return within 0.5 s (stopped)")
    assert "points = np.array([[0.1, 1e+30]], dtype=np.float64)" in text
    assert isinstance(error.value, AssertionError)  # hypothesis shrinks it like any failure


def test_the_snippet_repeats_the_call():
    with pytest.raises(TimeLimitExceeded) as error:
        time_limited(spin, seconds=0.3)([(1, 2)], rounds=3)
    snippet = str(error.value).split("Reproduce with:\n", 1)[1]
    assert snippet.endswith("spin(points, rounds=rounds)")
    assert re.search(r"^from (tests\.)?test_testing_timeguard import spin$", snippet, re.M)
    *setup, call = snippet.splitlines()
    pasted = "\n".join([*setup, "print('calling', flush=True)", call])
    env = {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{ROOT / 'tests'}"}
    with pytest.raises(subprocess.TimeoutExpired) as hung:  # pasted, it hangs again
        subprocess.run(
            [sys.executable, "-c", pasted], cwd=ROOT, env=env, timeout=5, capture_output=True
        )
    assert b"calling" in hung.value.stdout


def test_a_crash_is_reported_and_the_suite_goes_on():
    with pytest.raises(TimeLimitExceeded, match=r"crash\(points\) died without returning"):
        time_limited(crash, seconds=5)([(0, 0)])


def test_results_and_exceptions_come_back():
    assert time_limited(sorted, seconds=5)([3, 1, 2]) == [1, 2, 3]
    assert time_limited(np.asarray, seconds=5)([[1.5]]).tolist() == [[1.5]]
    with pytest.raises(KeyError, match="no 2") as error:
        time_limited(fail, seconds=5)([1, 2])
    assert "time-limited child process" in error.value.__notes__[0]


def test_bad_limits():
    with pytest.raises(InputError, match="positive"):
        time_limited(spin, seconds=0)
    with pytest.raises(InputError, match="function"):
        time_limited("spin")


def test_a_hang_under_hypothesis_is_a_failing_example_with_its_input():
    limited = time_limited(mesh_or_hang, seconds=0.2)
    drawn = []

    @settings(max_examples=30, derandomize=True, database=None, phases=[Phase.generate])
    @given(st.lists(st.tuples(st.integers(0, 9), st.integers(0, 9)), max_size=12))
    def test_mesher(points):
        drawn.append(points)
        limited(points)

    with pytest.raises(TimeLimitExceeded) as error:
        test_mesher()
    assert len(drawn[-1]) > 5
    assert f"points = {drawn[-1]!r}" in str(error.value)
