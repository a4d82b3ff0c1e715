"""Segment files for ``exactquads intersections``: read exactly, report the pairs.

A segments file is ``x1 y1 x2 y2`` a line in the text format of
:func:`exactquads.geometry.points.read_table` (``#`` comments, whitespace or
commas, integers, decimals or ``p/q``, all read exactly).
"""

from __future__ import annotations

import json
from fractions import Fraction
from os import PathLike

from exactquads.geometry.points import read_table
from exactquads.geometry.sweep import format_pairs, intersections

__all__ = ["read_segments", "run_cli"]


def read_segments(path: str | PathLike[str], /) -> list[tuple[Fraction, ...]]:
    """Read a segments file exactly; InputError names the line of a bad value."""
    return read_table(path, columns=4)


def run_cli(path: str | PathLike[str], /, *, as_json: bool = False) -> str:
    """The output of ``exactquads intersections SEGMENTS [--json]``.

    Text: :func:`~exactquads.geometry.sweep.format_pairs` lines; JSON:
    :meth:`~exactquads.geometry.sweep.SweepResult.to_json` with ``segments``
    (the count) added, indented, newline-terminated.
    """
    result = intersections(read_segments(path))
    if not as_json:
        return format_pairs(result)
    document = {"segments": result.stats["segments"], **result.to_json()}
    return json.dumps(document, indent=1) + "\n"
