"""CGAL's triangulation text files (``write_to_file``, 17 digits), parsed with
numpy: the vertex lines and the cells or faces, every layout checked (a file
cut short or out of shape raises ``ValueError``, never a made-up number)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["TOKEN_MAX", "VertexLines", "parse_tds2_file", "parse_tds3_file"]


def _line_end(buf: np.ndarray, start: int, count: int, max_line: int) -> int:
    """Offset just past the ``count``-th newline at or after ``start``."""
    if count == 0:
        return start
    stop = min(len(buf), start + count * max_line)
    nl = np.flatnonzero(buf[start:stop] == 10)
    if len(nl) < count:
        nl = np.flatnonzero(buf[start:] == 10)
        if len(nl) < count:
            raise ValueError("truncated triangulation file")
    return start + int(nl[count - 1]) + 1


def _parse_numbers(data: bytes, start: int, count: int, dtype: type) -> np.ndarray:
    """Parse exactly ``count`` whitespace-separated numbers from ``data[start:]``.

    numpy's ``fromstring`` fills the values a short string lacks with whatever
    the memory held (numpy 2.4, no warning), so a non-number is appended: a
    short string then ends on it, which ``fromstring`` refuses (ValueError;
    older numpy warns and returns fewer values).
    """
    if count == 0:
        return np.empty(0, dtype=dtype)
    text = b"".join((memoryview(data)[start:], b" end"))
    out = np.fromstring(text, dtype=dtype, count=count, sep=" ")
    if out.size != count:
        raise ValueError("truncated triangulation file")
    return out


TOKEN_MAX = 24  # longest %.17g double: "-2.2250738585072014e-308"


class VertexLines(NamedTuple):
    """The vertex section of a triangulation file: ``n`` lines of ``dim``
    numbers in ``data[start:stop]``; ``ends[i, j]`` is the offset from
    ``start`` of the separator after number j of line i.  Parsed on demand."""

    data: bytes
    start: int
    stop: int
    n: int
    dim: int
    ends: np.ndarray

    def floats(self) -> np.ndarray:
        """The vertices as an ``(n, dim)`` float64 array (17 digits: exact)."""
        return _parse_numbers(self.data, self.start, self.n * self.dim, np.float64).reshape(
            self.n, self.dim
        )

    def int_xy(self) -> np.ndarray | None:
        """The first two coordinates as exact ``(n, 2)`` int64, or None.

        Integer-valued doubles below 1e17 are printed as plain digits
        (``%.17g``), so when every x and y token is an optional '-' and 1 to 10
        digits this reads them exactly, without the costly float parse of the
        rest of the line; anything else gives None (use :meth:`floats`).
        """
        if self.n == 0 or self.dim < 2:
            return None
        blk = np.frombuffer(
            self.data, dtype=np.uint8, count=self.stop - self.start, offset=self.start
        )
        last = self.ends[:, :2].ravel()  # token ends: x0, y0, x1, y1, ...
        first = np.empty_like(last)
        first[0] = 0
        first[2::2] = self.ends[:-1, -1] + 1  # line starts
        first[1::2] = last[::2] + 1
        negative = blk[first] == 45  # '-'
        first += negative
        lengths = last - first
        if lengths.min() < 1 or lengths.max() > 10:
            return None
        back = np.arange(lengths.max(), 0, -1)[:, None]
        digits = blk.take(last - back, mode="clip") - np.uint8(48)  # right-aligned digit rows
        outside = back > lengths
        if not ((digits <= 9) | outside).all():
            return None
        digits[outside] = 0
        values = digits[0].astype(np.int64)
        for row in digits[1:]:  # Horner, most significant digit first
            values *= 10
            values += row
        values[negative] *= -1
        return values.reshape(self.n, 2)


def _vertex_lines(data: bytes, buf: np.ndarray, start: int, n: int, dim: int) -> VertexLines:
    """Locate ``n`` vertex lines of ``dim`` numbers at ``data[start:]``.

    One scan for separators finds the lines and every number's end (which
    :meth:`VertexLines.int_xy` reuses).  CGAL separates the numbers by one
    space and ends each line with a newline; any other layout (an empty
    number, another whitespace byte) raises ``ValueError``.  Room for typical
    lines is scanned first, for the longest possible ones only if that falls
    short.
    """
    count = n * dim
    for size in (n * (12 * dim + 8), n * dim * (TOKEN_MAX + 1)):
        ends = np.flatnonzero(buf[start : start + size] <= 32)
        if len(ends) >= count:
            break
    else:
        raise ValueError("truncated triangulation file")
    ends = ends[:count]
    layout = np.full(dim, 32, dtype=np.uint8)
    layout[-1] = 10
    empty = np.diff(ends, prepend=-1) < 2  # two separators in a row
    ends = ends.reshape(n, dim)
    if empty.any() or not (buf[start + ends] == layout).all():
        raise ValueError("unexpected vertex line in triangulation file")
    stop = start + int(ends[-1, -1]) + 1 if n else start
    return VertexLines(data, start, stop, n, dim, ends)


def parse_tds3_file(data: bytes, dim: int) -> tuple[VertexLines, np.ndarray]:
    """Vertex lines (``n`` of ``dim`` numbers) and cells ``(m, dim + 1)`` of a
    Triangulation_3 file.

    Layout: dimension, n, the n points (``finite_vertices()`` order), the
    number m of cells including infinite ones, m lines of dim+1 vertex indices
    (0 is the infinite vertex, the points are 1..n), then neighbours (unread).
    """
    buf = np.frombuffer(data, dtype=np.uint8)
    p = _line_end(buf, 0, 2, 64)
    head = data[:p].split()
    if int(head[0]) != dim:
        raise ValueError("unexpected dimension in triangulation file")
    lines = _vertex_lines(data, buf, p, int(head[1]), dim)
    p2 = _line_end(buf, lines.stop, 1, 64)
    m = int(data[lines.stop : p2])
    # One number more (the first neighbour index), so the last cell's last index
    # is known to be complete even when the data end soon after (a capped write).
    numbers = _parse_numbers(data, p2, m * (dim + 1) + 1, np.int64)
    return lines, numbers[:-1].reshape(m, dim + 1)


def parse_tds2_file(data: bytes) -> tuple[VertexLines, np.ndarray, int]:
    """Vertex lines (``n`` of 2 numbers), faces ``(m, dim + 1)`` and dimension
    of a Triangulation_2 file.

    Layout: "n+1 m dim" (n+1 counts the infinite vertex, index 0, not
    printed), the n points, m lines of dim+1 vertex indices (all faces,
    infinite ones included), then neighbours (and, for constrained
    triangulations, constraint flags), unread.
    """
    buf = np.frombuffer(data, dtype=np.uint8)
    p = _line_end(buf, 0, 1, 64)
    nv, m, dim = (int(t) for t in data[:p].split())
    n = nv - 1 if nv > 0 else 0
    lines = _vertex_lines(data, buf, p, n, 2)
    k = dim + 1 if dim >= 0 else 1
    faces = _parse_numbers(data, lines.stop, m * k, np.int64).reshape(m, k)
    return lines, faces, dim
