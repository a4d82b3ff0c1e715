"""exactquads.quads.fifo: the prefix of a file read through a named pipe, the
same bytes as the plain file, the writer stopped after them, nothing left
behind on errors, and no route where SIGPIPE would kill the process."""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest

from exactquads.quads import capped_writes, cgal, fifo

pytestmark = pytest.mark.skipif(not fifo.available(), reason="needs mkfifo and head")


def children() -> set[str] | None:
    """This process's child processes (Linux), None where /proc does not list them."""
    tasks = "/proc/self/task"
    if not os.path.isdir(tasks):
        return None
    found = set()
    for task in os.listdir(tasks):
        with open(os.path.join(tasks, task, "children")) as fh:
            found.update(fh.read().split())
    return found


def lifted(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    xy = np.unique(rng.integers(0, 2**24, size=(n, 2)), axis=0).astype(np.float64)
    return np.column_stack([xy, rng.random(len(xy))])


@pytest.mark.parametrize(("n", "seed"), [(4, 0), (60, 1), (3000, 2)])
def test_same_bytes_as_the_file_route(tmp_path, n, seed):
    tri = cgal._delaunay_3(lifted(n, seed))
    whole = cgal._write_and_read(tri)
    needed = cgal._tds3_prefix(tri)
    got = fifo.read_prefix(lambda path: tri.write_to_file(path, 17), needed, str(tmp_path))
    assert got == whole[:needed] and len(got) == min(needed, len(whole))
    assert fifo.read_prefix(lambda path: tri.write_to_file(path, 17), 10**9, str(tmp_path)) == whole
    assert list(tmp_path.iterdir()) == []


def test_the_writer_is_stopped_after_the_prefix(tmp_path):
    written = []

    def write(path: str) -> None:
        with open(path, "wb", buffering=0) as fh:
            try:
                for k in range(10_000):
                    fh.write(bytes([k % 251]) * 4096)
                    written.append(4096)
            except BrokenPipeError:
                pass

    got = fifo.read_prefix(write, 100_000, str(tmp_path))
    assert got == b"".join(bytes([k % 251]) * 4096 for k in range(25))[:100_000]
    assert sum(written) < 10_000 * 4096 // 10  # stopped long before the end
    assert list(tmp_path.iterdir()) == []


def test_an_error_in_the_writer_passes_on_and_nothing_is_left(tmp_path):
    before = children()

    def write(path: str) -> None:
        with open(path, "wb") as fh:
            fh.write(b"partial")
        raise RuntimeError("writer failed")

    with pytest.raises(RuntimeError, match="writer failed"):
        fifo.read_prefix(write, 1_000_000, str(tmp_path))
    assert list(tmp_path.iterdir()) == []

    def never_opens(path: str) -> None:
        raise OSError("no such thing")

    with pytest.raises(OSError, match="no such thing"):
        fifo.read_prefix(never_opens, 10, str(tmp_path))
    assert list(tmp_path.iterdir()) == []
    assert children() == before  # the reader was killed and reaped


def test_no_route_where_sigpipe_is_not_ignored(tmp_path):
    previous = signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    try:
        assert not fifo.available()
        assert fifo.read_prefix(lambda path: pytest.fail("wrote"), 10, str(tmp_path)) is None
    finally:
        signal.signal(signal.SIGPIPE, previous)
    assert fifo.available()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("n", "seed"), [(5, 3), (800, 4)])
def test_a_library_caller_gets_the_same_tetrahedra_through_the_pipe(monkeypatch, n, seed):
    """Capping is off in this process (no allow_capped_writes), so the pipe reads
    the triangulation; the plain file and the capped file give the same rows."""
    xyz = lifted(n, seed)
    calls = []
    real = cgal.read_prefix

    def spy(*args):
        calls.append(args[1])
        return real(*args)

    monkeypatch.setattr(cgal, "read_prefix", spy)
    piped = cgal.delaunay_tetrahedra(xyz)
    assert len(calls) == 1 and len(piped) > 0
    monkeypatch.setattr(cgal, "read_prefix", lambda *args: None)
    assert np.array_equal(cgal.delaunay_tetrahedra(xyz), piped)  # the plain file
    previous = capped_writes.allow_capped_writes(True)
    # capping needs this to be the process's only thread; a thread an earlier test
    # of the suite left behind (a dask client's, say) must not decide the route
    monkeypatch.setattr(capped_writes.threading, "active_count", lambda: 1)
    try:
        monkeypatch.setattr(cgal, "read_prefix", spy)
        assert np.array_equal(cgal.delaunay_tetrahedra(xyz), piped)  # the capped file
        assert len(calls) == 1  # capping won: no pipe
    finally:
        capped_writes.allow_capped_writes(previous)
