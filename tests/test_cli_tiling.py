"""Tiled QUADs from the command line: --tile-size serial and on a dask cluster
(--scheduler) give the same certified quads."""

from __future__ import annotations

import json

import distributed
import numpy as np
import pytest

from exactquads import certify
from exactquads.cli import main
from exactquads.io.quadfile import read_quads
from exactquads.paper import pointsets


@pytest.fixture
def points(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "points.txt"
    np.savetxt(path, pointsets.random_uniform(1500, seed=7), fmt="%d")
    return path


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_tile_size_and_scheduler_give_the_same_certified_quads(points, capsys):
    base = ["quadrangulate", points, "-k", "3", "--seed", "5", "--tile-size", "500", "--json"]
    code, out, _ = _run(base + ["-o", "serial.quads"], capsys)
    assert code == 0
    summary = json.loads(out)
    assert summary["tiles"] >= 3 and len(summary["per_tile"]) == summary["tiles"]
    serial = read_quads("serial.quads")
    assert certify(str(points), serial).valid
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        code, out, _ = _run(
            base + ["-o", "dask.quads", "--scheduler", cluster.scheduler_address], capsys
        )
    assert code == 0
    assert np.array_equal(read_quads("dask.quads"), serial)


def test_scheduler_and_workers_exclude_each_other(points, capsys):
    code, _, err = _run(
        ["quadrangulate", points, "--scheduler", "tcp://127.0.0.1:1", "--workers", "2"], capsys
    )
    assert code == 2 and "exclude" in err and err.count("\n") == 1


def test_tile_size_zero_never_tiles(points, capsys):
    code, out, _ = _run(["quadrangulate", points, "-k", "2", "--tile-size", "0", "--json"], capsys)
    assert code == 0 and "tiles" not in json.loads(out)
