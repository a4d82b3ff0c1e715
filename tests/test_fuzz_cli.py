"""The CLI's doors under fire: hostile files, arguments and environments.

Every run must end with a documented exit status (docs/cli.md), exactly one
line ``exactquads: error: ...`` on stderr when it fails, inputs byte-for-byte
untouched, and outputs that are certified, all of them or none.  The CLI runs
in-process (``exactquads.cli.main``) except where signals, pipes or a whole
interpreter's exit are the point.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import io
import json
import math
import os
import signal
import stat
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exactquads import certify
from exactquads.cli import main
from exactquads.io.meshfile import MESH_FORMATS
from exactquads.io.quadfile import read_quads

GRID = "".join(f"{x} {y}\n" for x in range(4) for y in range(4))
ROOT = Path(__file__).resolve().parents[1]
#: The documented exit statuses (docs/cli.md).
EXIT_BAD_INPUT, EXIT_SYSTEM, EXIT_STDOUT_CLOSED = 2, 3, 141
FUZZ = settings(max_examples=25, suppress_health_check=[HealthCheck.function_scoped_fixture])


def run(*argv) -> tuple[int, str, str]:
    """main(argv) in-process: (status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in argv])
    return status, out.getvalue(), err.getvalue()


def one_error_line(err: str) -> bool:
    lines = err.splitlines()
    return len(lines) == 1 and lines[0].startswith("exactquads: error: ")


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def leftovers(folder: Path) -> list[str]:
    """Temporary files of the writer left in `folder` (there must be none)."""
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def device(folder: Path, name: str, minor: int) -> Path:
    """A private copy of /dev/null (minor 3) or /dev/full (minor 7): a test that
    fails must not replace the machine's own."""
    path = folder / name
    try:
        os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, minor))
    except (PermissionError, AttributeError):
        pytest.skip("cannot create device nodes here")
    return path


def subprocess_env(unbuffered: bool = False) -> dict[str, str]:
    # buffered stdout, as for most users, unless asked (PYTHONUNBUFFERED=1, as CI
    # and containers often set: there a write cut by a closing pipe must still
    # end the run with 141)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    if unbuffered:
        env["PYTHONUNBUFFERED"] = "1"
    return {**env, "PYTHONPATH": str(ROOT)}


@pytest.fixture
def grid(tmp_path) -> Path:
    points = tmp_path / "points.txt"
    points.write_text(GRID)
    return points


def assert_certified(points: Path, quads: Path) -> None:
    assert certify(points, read_quads(quads)).valid


# ------------------------------------------------------------------ output targets


def test_device_output_is_written_to_not_replaced(tmp_path, grid):
    null = device(tmp_path, "null", 3)
    status, _, err = run("quadrangulate", grid, "-k", "2", "--seed", "1", "-o", null)
    assert status == 0, err
    assert stat.S_ISCHR(os.stat(null).st_mode)
    assert leftovers(tmp_path) == []


def test_full_device_output_is_one_line_exit_3(tmp_path, grid):
    full = device(tmp_path, "full", 7)
    before = digest(grid)
    status, _, err = run("quadrangulate", grid, "-k", "2", "--seed", "1", "-o", full)
    assert status == EXIT_SYSTEM and one_error_line(err), err
    assert "No space left on device" in err and str(full) in err
    assert stat.S_ISCHR(os.stat(full).st_mode) and digest(grid) == before
    assert leftovers(tmp_path) == [] and not list(Path(tempfile.gettempdir()).glob(".full.*"))


def test_fifo_output_gets_the_quads(tmp_path, grid):
    fifo = tmp_path / "quads.fifo"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # so the writer's open does not block
    try:
        status, _, err = run("quadrangulate", grid, "-k", "2", "--seed", "1", "-o", fifo)
        assert status == 0, err
        data = os.read(reader, 1 << 16).decode()
    finally:
        os.close(reader)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    copy = tmp_path / "copy.txt"
    copy.write_text(data)
    assert data.count("\n") >= 1
    assert_certified(grid, copy)


def test_symlink_output_replaces_its_target(tmp_path, grid):
    target = tmp_path / "real" / "quads.txt"
    target.parent.mkdir()
    target.write_text("stale\n")
    target.chmod(0o640)
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    status, _, err = run("quadrangulate", grid, "-k", "2", "--seed", "1", "-o", link)
    assert status == 0, err
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text() != "stale\n"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert_certified(grid, target)
    assert leftovers(tmp_path) == [] and leftovers(target.parent) == []


@pytest.mark.parametrize("how", ["same", "symlink", "hardlink"])
def test_output_equal_to_input_is_refused_before_work(tmp_path, grid, how, monkeypatch):
    import exactquads.routes

    def no_work(*args, **kwargs):
        raise AssertionError("the output was checked only after the work")

    monkeypatch.setattr(exactquads.routes, "quadrangulate", no_work)
    output = grid
    if how == "symlink":
        output = tmp_path / "link.txt"
        output.symlink_to(grid)
    elif how == "hardlink":
        output = tmp_path / "hard.txt"
        os.link(grid, output)
    before = digest(grid)
    status, _, err = run("quadrangulate", grid, "-o", output)
    assert status == EXIT_BAD_INPUT and one_error_line(err), err
    assert "input file" in err and digest(grid) == before


def test_directory_and_missing_folder_outputs(tmp_path, grid):
    for output, fragment in ((tmp_path, "is a directory"), (tmp_path / "no" / "q.txt", "folder")):
        status, _, err = run("quadrangulate", grid, "-k", "2", "-o", output)
        assert status == EXIT_BAD_INPUT and one_error_line(err) and fragment in err, err
    (tmp_path / "picture.png").mkdir()
    status, _, err = run("quadrangulate", grid, "-k", "2", "--plot", tmp_path / "picture.png")
    assert status == EXIT_BAD_INPUT and "is a directory" in err


def test_outputs_checked_before_work(tmp_path, grid, monkeypatch):
    import exactquads.pairing
    import exactquads.paper.experiments

    def no_work(*args, **kwargs):
        raise AssertionError("the outputs were checked only after the work")

    monkeypatch.setattr(exactquads.paper.experiments, "quadrangulate", no_work)
    monkeypatch.setattr(exactquads.paper.experiments, "pair_triangles", no_work)
    monkeypatch.setattr(exactquads.pairing, "pairing_candidates", no_work)
    for argv in (
        ["demo", "--plot", tmp_path / "missing" / "demo.png"],
        ["demo", "--plot", tmp_path],
        ["pair", grid, "--mesh", tmp_path / "missing" / "m.vtu"],
        ["pair", grid, "-o", tmp_path / "same.png", "--plot", tmp_path / "same.png"],
    ):
        status, _, err = run(*argv)
        assert status == EXIT_BAD_INPUT and one_error_line(err), (argv, err)


# ------------------------------------------------------------- all outputs or none


def _enospc(*args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.mark.parametrize("failing", ["quads", "plot", "mesh"])
def test_a_failed_write_leaves_no_output(tmp_path, grid, monkeypatch, failing):
    import exactquads.io.meshfile
    import exactquads.io.plot
    import exactquads.io.quadfile
    import exactquads.mesh

    module, name = {
        "quads": (exactquads.io.quadfile, "write_quads"),
        "plot": (exactquads.io.plot, "plot_result"),
        "mesh": (exactquads.io.meshfile, "write_mesh"),
    }[failing]
    monkeypatch.setattr(module, name, _enospc)
    outputs = [tmp_path / "q.txt", tmp_path / "p.svg", tmp_path / "m.vtu"]
    argv = ["quadrangulate", grid, "-k", "2", "--seed", "1", "-o", outputs[0]]
    status, _, err = run(*argv, "--plot", outputs[1], "--mesh", outputs[2])
    assert status == EXIT_SYSTEM and one_error_line(err), err
    assert "No space left on device" in err
    assert not any(p.exists() for p in outputs) and leftovers(tmp_path) == []


def test_enospc_while_writing_names_the_file(tmp_path, grid, monkeypatch):
    real = Path.write_text

    def full(self, *args, **kwargs):
        if self.parent == tmp_path:
            _enospc()
        return real(self, *args, **kwargs)

    monkeypatch.setattr(Path, "write_text", full)
    status, _, err = run("quadrangulate", grid, "-k", "2", "-o", tmp_path / "q.txt")
    assert status == EXIT_SYSTEM and one_error_line(err) and "q.txt" in err, err
    assert leftovers(tmp_path) == [] and not (tmp_path / "q.txt").exists()


def test_table1_json_out_goes_through_the_writer(tmp_path, monkeypatch):
    import exactquads.paper.experiments

    monkeypatch.setattr(exactquads.paper.experiments, "table1", lambda **kwargs: [])
    status, _, err = run("table1", "-o", tmp_path)
    assert status == EXIT_BAD_INPUT and one_error_line(err) and "is a directory" in err


# -------------------------------------------------------------- stdout and signals


def _cli(*argv, unbuffered: bool = False, **kwargs) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "exactquads", *map(str, argv)],
        env=subprocess_env(unbuffered),
        stderr=subprocess.PIPE,
        **kwargs,
    )


@pytest.mark.parametrize("unbuffered", [False, True])
def test_closed_stdout_is_quiet(tmp_path, unbuffered):
    segments = tmp_path / "segments.txt"  # 400 segments through one region: 79,800 crossings
    segments.write_text("".join(f"0 {k} 1000 {400 - k}\n" for k in range(400)))
    process = _cli("intersections", segments, stdout=subprocess.PIPE, unbuffered=unbuffered)
    assert process.stdout.readline()
    process.stdout.close()  # | head -1
    _, err = process.communicate(timeout=60)
    assert process.returncode == EXIT_STDOUT_CLOSED and err == b"", err


def test_unbuffered_stdout_is_complete(tmp_path):
    segments = tmp_path / "segments.txt"
    segments.write_text("".join(f"0 {k} 1000 {100 - k}\n" for k in range(100)))
    outputs = []
    for unbuffered in (False, True):
        process = _cli("intersections", segments, stdout=subprocess.PIPE, unbuffered=unbuffered)
        out, err = process.communicate(timeout=60)
        assert process.returncode == 0 and err == b"", err
        outputs.append(out)
    assert outputs[0] == outputs[1] and outputs[0].count(b"\n") == 100 * 99 // 2


def test_stdout_on_a_full_device_is_one_line(grid):
    with open("/dev/full", "wb") as full:
        process = _cli("quadrangulate", grid, "-k", "2", "--seed", "1", stdout=full)
        _, err = process.communicate(timeout=60)
    assert process.returncode == EXIT_SYSTEM, err
    assert one_error_line(err.decode()) and b"standard output" in err, err


def _descendants(pid: int) -> set[int]:
    found, todo = set(), [pid]
    while todo:
        for task in Path(f"/proc/{todo.pop()}/task").glob("*"):
            with contextlib.suppress(OSError):
                children = {int(c) for c in (task / "children").read_text().split()}
                todo.extend(children - found)
                found |= children
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs /proc")
@pytest.mark.parametrize(
    ("signum", "followers"),
    [(signal.SIGTERM, [1]), (signal.SIGHUP, [0, 2]), (signal.SIGINT, [1]), (signal.SIGKILL, [0])],
)
def test_workers_end_with_the_run(tmp_path, signum, followers):
    # one run per entry of `followers`, signalled at a random moment once its pool
    # is up and then sent that many more signals (a second Ctrl-C, a SIGTERM after
    # a SIGHUP): it ends well before the watchdog would (10 s), with the first
    # signal's status
    import random

    rng = random.Random(signum)
    points = tmp_path / "points.txt"
    points.write_text(
        "".join(f"{rng.randrange(10**6)} {rng.randrange(10**6)}\n" for _ in range(3000))
    )
    output = tmp_path / "q.txt"
    for count in followers:
        process = _cli("quadrangulate", points, "-k", "400", "--workers", "2", "-q", "-o", output)
        deadline = time.monotonic() + 60
        workers: set[int] = set()
        while len(workers) < 2 and time.monotonic() < deadline and process.poll() is None:
            time.sleep(0.2)
            workers = _descendants(process.pid)
        assert len(workers) >= 2, "the pool did not start"
        time.sleep(rng.uniform(0, 1.5))
        later = [rng.choice([signal.SIGTERM, signal.SIGHUP, signal.SIGINT]) for _ in range(count)]
        clock = time.monotonic()
        for s in [signum, *later]:
            process.send_signal(s)
            time.sleep(rng.uniform(0, 0.05))
        _, err = process.communicate(timeout=30)
        assert time.monotonic() - clock < 8, "the run did not unwind (the watchdog ended it)"
        deadline = time.monotonic() + 10
        while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(_alive(pid) for pid in workers), "a worker outlived the run"
        assert not output.exists() and leftovers(tmp_path) == []
        if signum != signal.SIGKILL:  # SIGKILL: the workers die with their parent
            # the first signal Python handles (of signals pending together, the
            # lowest-numbered) gives the status; the others change nothing
            assert process.returncode - 128 in {signum, *later}, err
            name = signal.Signals(process.returncode - 128).name
            assert err.decode() == f"exactquads: error: interrupted by {name}\n", err


# ----------------------------------------------------------------- argument checks


@pytest.mark.parametrize(
    "argv",
    [
        ["quadrangulate", "{grid}", "--time-limit", "inf"],
        ["quadrangulate", "{grid}", "--time-limit", "1e308"],
        ["quadrangulate", "{grid}", "--time-limit", "-1"],
        ["quadrangulate", "{grid}", "--time-limit", "nan"],
        ["quadrangulate", "{grid}", "-k", str(2**70)],
        ["quadrangulate", "{grid}", "-k", "\u0665"],  # Arabic-Indic 5
        ["quadrangulate", "{grid}", "-k", "\uff15"],  # fullwidth 5
        ["quadrangulate", "{grid}", "--workers", str(10**9)],
        ["pair", "{grid}", "--seed", "-1"],
        ["pair", "{grid}", "--seed", str(2**64)],
        ["table1", "--runs", "0", "--families", "Random"],
        ["table1", "--random-sets", "0", "--families", "Random"],
        ["table1", "--local-time", "inf", "--families", "Random"],
        ["bench", "--n", "-5"],
        ["bench", "--n", str(10**12)],
        ["demo", "--seed", "1.5"],
    ],
)
def test_bad_arguments_one_line_exit_2(grid, argv):
    status, out, err = run(*(str(grid) if a == "{grid}" else a for a in argv))
    assert status == EXIT_BAD_INPUT and one_error_line(err) and out == "", (argv, err)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"iterations": "5"},
        {"iterations": 2.0},
        {"iterations": True},
        {"iterations": 2**70},
        {"seed": 1.5},
        {"seed": -1},
        {"time_limit": "x"},
        {"time_limit": math.inf},
        {"time_limit": -1},
        {"time_limit": math.nan},
    ],
)
def test_api_arguments_raise_input_error(kwargs):
    from exactquads import InputError, quadrangulate

    with pytest.raises(InputError):
        quadrangulate([(x, y) for x in range(3) for y in range(3)], mis="local", **kwargs)


def test_api_pair_and_solvers_check_their_arguments():
    import networkx as nx

    from exactquads import InputError, pair_triangles
    from exactquads.mis import local_search, milp

    square = [(0, 0), (1, 0), (1, 1), (0, 1), (2, 3)]
    for kwargs in ({"seed": -1}, {"seed": "3"}, {"time_limit": math.inf, "mis": "exact"}):
        with pytest.raises(InputError):
            pair_triangles(square, **kwargs)
    with pytest.raises(InputError, match="at least 4"):
        pair_triangles(square[:3])
    for solver in (local_search, milp):
        for limit in (math.inf, 1e308, "1", -1.0):
            with pytest.raises(InputError):
                solver(nx.cycle_graph(7), time_limit=limit)


@FUZZ
@given(
    option=st.sampled_from(["--seed", "--time-limit", "-k", "--workers"]),
    value=st.one_of(
        st.text(min_size=1, max_size=30).filter(lambda t: not t.strip().isascii()),
        st.integers(min_value=2**63).map(str),
        st.integers(max_value=-2).map(str),
        st.sampled_from(["inf", "-inf", "nan", "1e400", "1e308", "0x10", "", " "]),
    ),
)
def test_fuzzed_option_values_are_refused(grid, option, value):
    status, out, err = run("quadrangulate", grid, option, value)
    assert status == EXIT_BAD_INPUT and one_error_line(err), (option, value, err)


# ------------------------------------------------------------------ malformed files


@pytest.mark.parametrize(
    ("name", "content", "fragment"),
    [
        ("deep.json", "[" * 100_000, "nested too deeply"),
        ("long.csv", "x,y\n" + '"' + "1" * 200_000 + '",2\n', "CSV"),
        ("arabic.txt", GRID + "\u0663 4\n", "not a number"),
        ("fullwidth.txt", GRID + "\uff13 4\n", "not a number"),
        ("arabic.json", json.dumps({"points": [[0, 0], [1, 0], [0, 1], ["\u0663", 3]]}), "number"),
        ("three.txt", "0 0\n1 0\n0 1\n", "at least 4"),
    ],
)
@pytest.mark.parametrize("command", ["quadrangulate", "pair"])
def test_malformed_points_one_line_exit_2(tmp_path, name, content, fragment, command):
    points = tmp_path / name
    points.write_text(content)
    before = digest(points)
    status, _, err = run(command, points, "-k" if command == "quadrangulate" else "--seed", "1")
    assert status == EXIT_BAD_INPUT and one_error_line(err) and fragment in err, err
    assert digest(points) == before


def test_missing_json_is_reported_as_missing(tmp_path):
    status, _, err = run("quadrangulate", tmp_path / "nothing.json")
    assert status == EXIT_BAD_INPUT and one_error_line(err) and "no such file" in err, err


@pytest.mark.parametrize("index", [str(2**63), "9" * 5000, "+" + "0" * 30 + str(2**64)])
def test_huge_certify_index(tmp_path, grid, index):
    quads = tmp_path / "q.txt"
    quads.write_text(f"0 1 5 {index}\n")
    status, _, err = run("certify", grid, quads)
    assert status == EXIT_BAD_INPUT and one_error_line(err) and "too large" in err, err


def test_arabic_digits_in_a_quads_file(tmp_path, grid):
    quads = tmp_path / "q.txt"
    quads.write_text("0 1 5 \u0664\n")
    status, _, err = run("certify", grid, quads)
    assert status == EXIT_BAD_INPUT and one_error_line(err), err


@pytest.mark.parametrize("special", ["/dev/zero", "/dev/urandom"])
def test_endless_special_points_file(special):
    # a memory limit turns reading the whole device (as on the old main) into a fast failure
    limit = "import resource; resource.setrlimit(resource.RLIMIT_AS, (2**30, 2**30))"
    code = f"{limit}; import sys; from exactquads.cli import main; sys.exit(main(sys.argv[1:]))"
    process = subprocess.run(
        [sys.executable, "-c", code, "quadrangulate", special],
        env=subprocess_env(),
        capture_output=True,
        timeout=60,
    )
    assert process.returncode == EXIT_BAD_INPUT, process.stderr
    assert one_error_line(process.stderr.decode()), process.stderr


def test_endless_fifo_is_cut_at_the_size_limit(tmp_path, monkeypatch):
    import exactquads.geometry.points

    monkeypatch.setattr(exactquads.geometry.points, "MAX_INPUT_BYTES", 2**16)
    fifo = tmp_path / "points.fifo"
    os.mkfifo(fifo)

    def feed():
        with contextlib.suppress(BrokenPipeError), open(fifo, "w") as sink:
            for _ in range(40_000):  # 320 kB of one point, five times the limit
                sink.write("1 2\n" * 2)

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    status, _, err = run("quadrangulate", fifo)
    writer.join(timeout=10)
    assert status == EXIT_BAD_INPUT and one_error_line(err) and "bytes" in err, err


# ------------------------------------------------------------------- fuzzed inputs

_TOKENS = st.sampled_from(
    ["0", "1", "7", "-3", "2.5", "1/3", "1e-400", "1e3", "nan", "inf", "x", "#", ",", " ", "\t"]
    + ["\u0661", "\uff11", "\u00a0", "1e99999", "9" * 30, "/", "0/0", "\r", "\ufeff"]
)
_LINES = st.lists(st.lists(_TOKENS, max_size=5).map(" ".join), min_size=0, max_size=12).map(
    "\n".join
)


@FUZZ
@given(
    content=st.one_of(_LINES.map(str.encode), st.binary(max_size=200)),
    suffix=st.sampled_from([".txt", ".csv", ".json"]),
    command=st.sampled_from(["quadrangulate", "pair"]),
)
def test_fuzzed_points_files(content, suffix, command):
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        points = folder / f"points{suffix}"
        points.write_bytes(content)
        output = folder / "q.txt"
        before = digest(points)
        extra = ["-k", "2", "--seed", "1"] if command == "quadrangulate" else []
        status, _, err = run(command, points, "-o", output, *extra)
        assert digest(points) == before
        assert leftovers(folder) == []
        if status == 0:
            assert err == "" and output.exists()
            assert_certified(points, output)
        else:
            assert status == EXIT_BAD_INPUT and one_error_line(err), err
            assert not output.exists()


@FUZZ
@given(content=st.one_of(_LINES, st.text(max_size=100)))
def test_fuzzed_quads_files(grid, content):
    with tempfile.TemporaryDirectory() as folder:
        quads = Path(folder) / "q.txt"
        quads.write_text(content)
        status, out, err = run("certify", grid, quads)
        assert status in (0, 1, EXIT_BAD_INPUT), err
        assert (err == "") if status in (0, 1) else one_error_line(err), err


@FUZZ
@given(
    kind=st.sampled_from(["regular", "new", "symlink", "dangling", "null", "fifo", "input"]),
    which=st.sampled_from(["-o", "--plot", "--mesh"]),
    fail=st.sampled_from([None, "quads", "plot", "mesh"]),
)
def test_fuzzed_environments(grid, kind, which, fail):
    import exactquads.io.meshfile
    import exactquads.io.plot
    import exactquads.io.quadfile
    import exactquads.mesh

    suffix = {"-o": ".txt", "--plot": ".svg", "--mesh": ".vtu"}[which]
    with tempfile.TemporaryDirectory() as folder, pytest.MonkeyPatch.context() as patch:
        folder = Path(folder)
        target = folder / f"out{suffix}"
        reader = None
        if kind == "regular":
            target.write_text("old\n")
        elif kind == "symlink":
            (folder / f"real{suffix}").write_text("old\n")
            target.symlink_to(folder / f"real{suffix}")
        elif kind == "dangling":
            target.symlink_to(folder / f"real{suffix}")
        elif kind == "null":
            target = device(folder, f"null{suffix}", 3)
        elif kind == "fifo":
            os.mkfifo(target)
            reader = os.open(target, os.O_RDONLY | os.O_NONBLOCK)
        elif kind == "input":
            target = grid
        if fail is not None:
            module, name = {
                "quads": (exactquads.io.quadfile, "write_quads"),
                "plot": (exactquads.io.plot, "plot_result"),
                "mesh": (exactquads.io.meshfile, "write_mesh"),
            }[fail]
            patch.setattr(module, name, _enospc)
        others = {"-o": "--plot", "--plot": "--mesh", "--mesh": "-o"}
        other_target = folder / {"-o": "x.svg", "--plot": "x.vtu", "--mesh": "x.txt"}[which]
        before = digest(grid)
        argv = ["pair", grid, which, target, others[which], other_target]
        try:
            status, _, err = run(*argv)
            if reader is not None:
                with contextlib.suppress(BlockingIOError):
                    while os.read(reader, 1 << 16):
                        pass
        finally:
            if reader is not None:
                os.close(reader)
        assert digest(grid) == before
        assert leftovers(folder) == []
        asked = {which, others[which]}
        failing = (
            fail is not None and {"quads": "-o", "plot": "--plot", "mesh": "--mesh"}[fail] in asked
        )
        if kind == "input":
            assert status == EXIT_BAD_INPUT and one_error_line(err), err
        elif failing:
            assert status == EXIT_SYSTEM and one_error_line(err), err
        else:
            assert status == 0 and err == "", err
        if status != 0:
            assert not other_target.exists()
            if kind == "regular":
                assert target.read_text() == "old\n"
        if kind == "null":
            assert stat.S_ISCHR(os.stat(target).st_mode)
        if kind == "fifo":
            assert stat.S_ISFIFO(os.stat(target).st_mode)
        if kind in ("symlink", "dangling"):
            assert target.is_symlink()
            if status == 0:
                assert (folder / f"real{suffix}").read_text() != "old\n"


def test_a_signalled_run_that_cannot_unwind_is_ended_by_the_watchdog():
    # a thread that will not stop keeps the interpreter from exiting after the
    # signal; the watchdog ends the process with 128 + N and one error line
    code = (
        "import os, signal, threading, time\n"
        "from exactquads.cli import signals\n"
        "signals._SIGNAL_GRACE = 1.0\n"
        "threading.Thread(target=time.sleep, args=(120,)).start()\n"
        "try:\n"
        "    with signals.signals_raise():\n"
        "        os.kill(os.getpid(), signal.SIGTERM)\n"
        "        time.sleep(120)\n"
        "except signals.Signalled:\n"
        "    pass  # unwound; the exit now waits for the thread\n"
    )
    clock = time.monotonic()
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=60)
    assert time.monotonic() - clock < 30
    assert done.returncode == 128 + signal.SIGTERM
    assert done.stderr.decode() == "exactquads: error: interrupted by SIGTERM\n"


def test_local_search_stops_when_nothing_can_improve(tmp_path):
    # 7 points whose optimum (3) is below floor(q) = 4: the local search proves it
    # (its components are solved exactly first) instead of searching for an hour
    points = tmp_path / "seven.txt"
    points.write_text("0 0\n10 0\n5 9\n5 3\n4 2\n6 2\n5 1\n")
    sizes = {}
    for mis in ("exact", "local"):
        clock = time.monotonic()
        status, out, err = run("quadrangulate", points, "--mis", mis, "--time-limit", "3600",
                               "--seed", "0", "--json")  # fmt: skip
        assert status == 0 and err == "", err
        assert time.monotonic() - clock < 60
        report = json.loads(out)
        sizes[mis] = report["quads"]
        assert report["mis_status"] == "optimal" and report["mis_bound"] == report["quads"]
    assert sizes["local"] == sizes["exact"] < math.floor(json.loads(out)["q"])
    assert report["mis_detail"]["local"]["stopped"] == "bound"


@pytest.mark.parametrize("suffix", MESH_FORMATS)
def test_collinear_mesh_reads_back(tmp_path, suffix):
    # a collinear input's mesh has no triangles or quads (its hull is a segment):
    # every format stores its points (and the segments between them) and reads
    # back as those points with no cells, or refuses it in one line, writing nothing
    pytest.importorskip("meshio")
    from exactquads.io.meshfile import read_mesh

    points = tmp_path / "line.txt"
    points.write_text("0 0\n3 3\n1 1\n2 2\n1 1\n5 5\n")
    mesh, quads = tmp_path / f"line{suffix}", tmp_path / "line.quads"
    status, _, err = run("quadrangulate", points, "--seed", "0", "-q", "-o", quads, "--mesh", mesh)
    if suffix == ".su2":
        assert status == EXIT_BAD_INPUT and one_error_line(err) and "collinear" in err, err
        assert not mesh.exists() and not quads.exists()
        return
    assert status == 0 and err == "", err
    xy, mesh_quads, triangles = read_mesh(mesh)
    expected = [tuple(map(float, line.split())) for line in points.read_text().splitlines()]
    assert [tuple(p) for p in xy.tolist()] == expected
    assert mesh_quads.shape == (0, 4) and triangles.shape == (0, 3)
