"""The command line: exit codes, one-line errors, outputs written atomically."""

import json
import os
import random
import subprocess
import sys
from pathlib import Path

import pytest

from exactquads import __version__
from exactquads.cli import main

GRID = "".join(f"{x} {y}\n" for x in range(4) for y in range(4))


def run(args, capsys):
    status = main([str(a) for a in args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_version_and_help(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert __version__ in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_info:
        main(["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    for command in ("quadrangulate", "pair", "certify", "intersections", "table1", "demo"):
        assert command in out


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        ("0 0\n1 nan\n", ":2"),
        ("0 0\n1 2 3\n", "expected 2 values"),
        ("0 0\nabc 1\n", "'abc' is not a number"),
        ("", "empty"),
        ("0 0\n1 1\n2 0\n", "at least 4 distinct points"),
        ("0 0\n1 inf\n2 0\n3 3\n", "not a finite number"),
    ],
)
def test_bad_points_exit_2_with_one_line(tmp_path, capsys, content, fragment):
    points = tmp_path / "points.txt"
    points.write_text(content)
    output = tmp_path / "quads.txt"
    status, out, err = run(["quadrangulate", points, "-o", output, "-k", "2"], capsys)
    assert status == 2
    assert err.count("\n") == 1 and fragment in err, err
    assert not output.exists()


def test_binary_garbage_and_missing_file(tmp_path, capsys):
    garbage = tmp_path / "garbage.txt"
    garbage.write_bytes(bytes(range(256)))
    status, _, err = run(["pair", garbage], capsys)
    assert status == 2 and "binary" in err and err.count("\n") == 1
    status, _, err = run(["certify", tmp_path / "nope.txt", garbage], capsys)
    assert status == 2 and "no such file" in err


def test_usage_error_is_one_line(capsys):
    status, _, err = run(["quadrangulate"], capsys)
    assert status == 2 and err.count("\n") == 1
    status, _, err = run(["quadrangulate", "x.txt", "--mis", "magic"], capsys)
    assert status == 2 and err.count("\n") == 1 and "magic" in err


def test_quadrangulate_writes_quads_that_certify(tmp_path, capsys):
    points = tmp_path / "grid.txt"
    points.write_text("# a 4x4 grid\n" + GRID)
    quads = tmp_path / "quads.txt"
    status, out, _ = run(
        ["quadrangulate", points, "-o", quads, "-k", "3", "--seed", "5", "--json"], capsys
    )
    assert status == 0
    report = json.loads(out)
    for key in (
        "n",
        "h",
        "q",
        "quads",
        "rate",
        "mis",
        "mis_status",
        "iterations",
        "seed",
        "timings",
    ):
        assert key in report
    assert report["n"] == 16 and report["h"] == 12 and report["q"] == 9
    rows = [line.split() for line in quads.read_text().splitlines()]
    assert len(rows) == report["quads"] and all(len(r) == 4 for r in rows)
    status, out, _ = run(["certify", points, quads, "--json"], capsys)
    assert status == 0 and json.loads(out)["valid"] is True


def test_certify_rejects_a_wrong_answer(tmp_path, capsys):
    points = tmp_path / "grid.txt"
    points.write_text(GRID)
    quads = tmp_path / "quads.txt"
    quads.write_text("0 2 10 8\n")  # the 3x3 square with points inside
    status, out, _ = run(["certify", points, quads], capsys)
    assert status == 1
    bad = tmp_path / "bad.txt"
    bad.write_text("0 1 2\n")
    status, _, err = run(["certify", points, bad], capsys)
    assert status == 2 and ":1" in err


def test_intersections_command(tmp_path, capsys):
    segments = tmp_path / "segments.txt"
    segments.write_text("0 0 2 2\n0 2 2 0\n0 0 1 0\n5 5 6 6\n")
    status, out, _ = run(["intersections", segments], capsys)
    assert status == 0
    assert out.splitlines() == ["0 1 cross", "0 2 touch"]


def test_entry_point_runs_as_a_module(tmp_path):
    root = str(Path(__file__).resolve().parent.parent)
    environment = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]),
    }
    completed = subprocess.run(
        [sys.executable, "-m", "exactquads", "certify", "missing.txt", "missing.txt"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=environment,
    )
    assert completed.returncode == 2
    assert completed.stderr.count("\n") == 1 and "Traceback" not in completed.stderr


def test_unknown_output_formats_are_refused_before_work(tmp_path, capsys):
    points = tmp_path / "grid.txt"
    points.write_text(GRID)
    quads = tmp_path / "quads.txt"
    for option, name in (("--plot", "out.gif"), ("--mesh", "out.xyz")):
        status, out, err = run(
            ["quadrangulate", points, "-o", quads, option, tmp_path / name], capsys
        )
        assert status == 2 and "unknown" in err and out == ""
        assert not quads.exists()


def test_outputs_respect_the_umask(tmp_path, capsys):
    points = tmp_path / "grid.txt"
    points.write_text(GRID)
    quads = tmp_path / "quads.txt"
    old = os.umask(0o022)
    try:
        assert run(["pair", points, "-o", quads], capsys)[0] == 0
    finally:
        os.umask(old)
    assert quads.stat().st_mode & 0o777 == 0o644


def test_workers_give_the_serial_result(tmp_path, capsys):
    points = tmp_path / "points.txt"
    rng = random.Random(4)
    points.write_text("".join(f"{rng.randrange(1000)} {rng.randrange(1000)}\n" for _ in range(60)))
    outputs = []
    for workers in ("1", "2"):
        quads = tmp_path / f"quads-{workers}.txt"
        status, _, _ = run(
            ["quadrangulate", points, "-o", quads, "-k", "6", "--seed", "3", "--workers", workers],
            capsys,
        )
        assert status == 0
        outputs.append(quads.read_text())
    assert outputs[0] == outputs[1] and outputs[0].strip()
    for bad, why in (("0", "must be at least 1, got 0"), ("two", "expected a number or auto")):
        status, _, err = run(["quadrangulate", points, "--workers", bad], capsys)
        assert status == 2 and len(err.strip().splitlines()) == 1
        assert err.startswith("exactquads: error: ") and "--workers" in err and why in err


def test_auto_workers_only_for_large_lifting_jobs(monkeypatch, tmp_path, capsys):
    from exactquads.cli import executors

    monkeypatch.setattr(executors.os, "sched_getaffinity", lambda pid: {0, 1, 2}, raising=False)
    big = executors.AUTO_WORKERS_FROM
    assert executors.auto_workers(big // 100, 100, "tetra") == 3
    assert executors.auto_workers(big, 2, "both") == 2  # never more processes than liftings
    assert executors.auto_workers(big // 100 - 1, 100, "tetra") == 1  # too small to pay
    assert executors.auto_workers(big, 100, "pairing") == 1  # nothing to lift
    points = tmp_path / "points.txt"
    points.write_text("0 0\n5 0\n0 5\n5 5\n2 3\n")
    status, out, _ = run(["quadrangulate", points, "-k", "3", "--json"], capsys)
    summary = json.loads(out)
    assert status == 0 and summary["workers"] == 1 and summary["timings"]["read"] >= 0


def test_exit_statuses_are_documented():
    from exactquads.cli import status as exit_statuses

    table = (Path(__file__).resolve().parents[1] / "docs" / "cli.md").read_text()
    table = table[table.index("| status | meaning |") :].split("\n\n", 1)[0]
    documented = {line.split("|")[1].strip() for line in table.splitlines()[2:]}
    statuses = {name: getattr(exit_statuses, name) for name in exit_statuses.__all__}
    assert len(set(statuses.values())) == len(statuses)  # distinct meanings
    for name, status in statuses.items():
        shown = "128 + N" if name == "EXIT_SIGNAL_BASE" else str(status)
        assert shown in documented, name


@pytest.mark.parametrize(
    ("blocked", "command"),
    [
        ("CGAL", ["quadrangulate", "P"]),
        ("CGAL", ["quadrangulate", "P", "--mis", "exact", "--candidates", "both"]),
        ("CGAL", ["optimum", "P"]),
        ("CGAL", ["pair", "P"]),
        ("highspy", ["quadrangulate", "P", "--mis", "local", "--candidates", "all"]),
        ("numpy", ["pair", "P"]),  # imported by the commands, inside the boundary
    ],
)
def test_a_missing_dependency_is_one_line_naming_the_install(tmp_path, blocked, command):
    # a Python that cannot import a required package (an install without its
    # dependencies, another interpreter): one line and status 3, not a traceback
    points = tmp_path / "points.txt"  # 16 points whose local search over all quads asks HiGHS
    points.write_text(
        "0 0\n4 0\n4 4\n0 4\n1 2\n3 1\n2 3\n1 1\n3 3\n2 1\n5 2\n2 5\n-1 2\n2 -1\n6 6\n-2 -2\n"
    )
    code = (
        f"import sys; sys.modules[{blocked!r}] = None\n"
        "from exactquads.cli import main\n"
        f"sys.exit(main({[str(points) if a == 'P' else a for a in command]!r}))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 3 and "Traceback" not in done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and f"module {blocked!r}" in lines[0]
    assert sys.executable in lines[0] and "pip install" in lines[0]
