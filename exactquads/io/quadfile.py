"""QUADS files: 4 zero-based point indices a line, ``#`` comments allowed."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.points import _read_text
from exactquads.io.files import write_text_atomic

__all__ = ["read_quads", "write_quads"]

_INDEX = re.compile(r"\+?\d+")


def read_quads(source: str | Path) -> np.ndarray:
    """Read a QUADS file into an (m, 4) int64 array; errors name the line."""
    path = Path(source)
    rows: list[list[int]] = []
    for number, line in enumerate(_read_text(path).splitlines(), start=1):
        fields = line.split("#", 1)[0].replace(",", " ").split()
        if not fields:
            continue
        if len(fields) != 4:
            raise InputError(f"{path}:{number}: expected 4 point indices, got {len(fields)}")
        for field in fields:
            if not _INDEX.fullmatch(field):
                raise InputError(f"{path}:{number}: {field!r} is not a zero-based point index")
        rows.append([int(v) for v in fields])
    return np.array(rows, dtype=np.int64).reshape(-1, 4)


def write_quads(target: str | Path, quads: np.ndarray) -> None:
    """Write quads atomically, one ``i j k l`` line each."""
    lines = [" ".join(map(str, row)) for row in np.asarray(quads, dtype=np.int64).tolist()]
    write_text_atomic(target, "".join(line + "\n" for line in lines))
