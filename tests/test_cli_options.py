"""Options of the command line: --scheduler addresses fail fast in one line,
optimum reads points by quadrangulate's rules, and --time-limit 0 means the
first answer, with no search, for every command that takes it."""

from __future__ import annotations

import socket
import threading

import pytest

from exactquads.certificate import certify
from exactquads.cli import main
from exactquads.io.quadfile import read_quads

POINTS = [(x * 7 % 11, x * 5 % 13) for x in range(30)]


@pytest.fixture
def points_file(tmp_path):
    path = tmp_path / "points.txt"
    path.write_text("".join(f"{x} {y}\n" for x, y in POINTS))
    return path


def run(args, capsys):
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


def one_line_error(status, err, *fragments):
    assert status == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    for fragment in fragments:
        assert fragment in err


@pytest.mark.parametrize(
    "address, fragment",
    [
        ("not an address", "not a dask scheduler address"),
        ("http://127.0.0.1:8786", "not a dask scheduler address"),
        ("127.0.0.1", "not a dask scheduler address"),
        ("127.0.0.1:99999", "not a host and port"),
    ],
)
def test_bad_scheduler_addresses_are_one_line(points_file, capsys, address, fragment):
    status, out, err = run(["quadrangulate", points_file, "--scheduler", address], capsys)
    one_line_error(status, err, fragment)


def test_a_refused_port_fails_at_once(points_file, capsys):
    with socket.socket() as probe:  # a loopback port nobody listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    status, _, err = run(["quadrangulate", points_file, "--scheduler", f"127.0.0.1:{port}"], capsys)
    one_line_error(status, err, "cannot connect")


def test_a_peer_that_is_not_dask_is_named_so(points_file, capsys):
    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]
    stop = threading.Event()

    def answer() -> None:  # a plain TCP server: greets every connection with junk
        server.settimeout(0.2)
        held = []
        while not stop.is_set():
            try:
                connection, _ = server.accept()
            except OSError:
                continue
            connection.sendall(b"HTTP/1.0 200 OK\r\n\r\n" * 64)
            held.append(connection)
        for connection in held:
            connection.close()

    thread = threading.Thread(target=answer, daemon=True)
    thread.start()
    try:
        status, _, err = run(
            ["quadrangulate", points_file, "--scheduler", f"tcp://127.0.0.1:{port}"], capsys
        )
    finally:
        stop.set()
        thread.join()
        server.close()
    one_line_error(status, err, "not a dask scheduler")
    assert "memory" not in err


def test_optimum_refuses_what_quadrangulate_refuses(tmp_path, capsys):
    same = tmp_path / "same.txt"
    same.write_text("1 1\n" * 100)
    for command in ("quadrangulate", "optimum", "pair"):
        status, out, err = run([command, same], capsys)
        one_line_error(status, err, "needs at least 4 distinct points, got 1")
        assert out == ""


@pytest.mark.parametrize(
    "command",
    [
        ["optimum"],
        ["quadrangulate", "--mis", "exact"],
        ["quadrangulate", "--mis", "local"],
    ],
)
def test_time_limit_zero_is_the_first_answer_everywhere(points_file, tmp_path, capsys, command):
    out_file = tmp_path / "out.quads"
    args = [command[0], points_file, *command[1:], "--time-limit", "0", "-o", out_file]
    status, out, err = run(args, capsys)
    assert status == 0 and err == ""
    assert certify(POINTS, read_quads(out_file)).valid
