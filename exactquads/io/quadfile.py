"""QUADS files: 4 zero-based point indices a line, ``#`` comments allowed."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from exactquads.errors import InputError
from exactquads.geometry.points import _read_text
from exactquads.io.files import write_text_atomic

__all__ = ["read_quads", "write_quads"]

_INDEX = re.compile(r"\+?[0-9]+")  # ASCII digits only
#: Indices are int64: the largest has 19 digits.
_MAX_INDEX = 2**63 - 1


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
                shown = field if len(field) <= 40 else field[:37] + "..."
                raise InputError(f"{path}:{number}: {shown!r} is not a zero-based point index")
            if len(field.lstrip("+0")) > 19 or int(field) > _MAX_INDEX:
                raise InputError(
                    f"{path}:{number}: index {field[:25]}{'...' if len(field) > 25 else ''} "
                    f"is too large (at most {_MAX_INDEX:,})"
                )
        rows.append([int(v) for v in fields])
    return np.array(rows, dtype=np.int64).reshape(-1, 4)


def write_quads(target: str | Path, quads: np.ndarray) -> None:
    """Write quads, one ``i j k l`` line each (atomically, see :mod:`exactquads.io.files`)."""
    lines = [" ".join(map(str, row)) for row in np.asarray(quads, dtype=np.int64).tolist()]
    write_text_atomic(target, "".join(line + "\n" for line in lines))
