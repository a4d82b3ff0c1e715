"""Exact, copy-pastable Python for the inputs and calls of a failing check.

numpy prints a float64 array with 8 digits (``0.5`` for 0.5000000000000256), so
a pasted repr of a failing input often passes.  :func:`literal` writes a value
as Python source that rebuilds it exactly: floats by their shortest
round-tripping repr, Fractions, Decimals and sympy rationals by constructor,
arrays with their dtype.  :func:`snippet` writes a whole call: the imports,
one assignment per argument and the call itself, unindented, so it runs when
pasted into a new file, a test or an interpreter.

Examples
--------
>>> import numpy as np
>>> from fractions import Fraction
>>> literal(np.array([[0.5000000000000256, 1e30]]))
('np.array([[0.5000000000000256, 1e+30]], dtype=np.float64)', {'import numpy as np'})
>>> literal([(Fraction(1, 3), 2), ("0.1", float("inf"))])[0]
"[(Fraction(1, 3), 2), ('0.1', float('inf'))]"
>>> print(snippet("assert_valid_quadrangulation", [("points", [(0, 0), (1, 0)]), ("quads", [])]))
from exactquads.testing import assert_valid_quadrangulation
points = [(0, 0), (1, 0)]
quads = []
assert_valid_quadrangulation(points, quads)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from decimal import Decimal
from fractions import Fraction
from pathlib import PurePath
from typing import Any

import numpy as np

__all__ = ["SNIPPET_ROWS", "import_block", "literal", "snippet"]

#: Inputs with more rows than this are not written out in a message's snippet
#: (a million-point snippet helps no one); hypothesis shrinks far below it.
SNIPPET_ROWS = 2000

_NUMPY = "import numpy as np"


def literal(value: Any) -> tuple[str, set[str]]:
    """Python source that rebuilds `value` exactly, and the import lines it needs."""
    imports: set[str] = set()
    return _source(value, imports), imports


def _source(value: Any, imports: set[str]) -> str:
    if value is None or isinstance(value, (bool, np.bool_)):
        return repr(bool(value)) if value is not None else "None"
    if isinstance(value, (int, np.integer)):
        return repr(int(value))
    if isinstance(value, (float, np.floating)):
        return _float(value, imports)
    if isinstance(value, Fraction):
        imports.add("from fractions import Fraction")
        return f"Fraction({value.numerator}, {value.denominator})"
    if isinstance(value, Decimal):
        imports.add("from decimal import Decimal")
        return repr(value)
    if isinstance(value, (str, bytes)):
        return repr(value)
    if isinstance(value, PurePath):
        imports.add("from pathlib import Path")
        return f"Path({str(value)!r})"
    if isinstance(value, np.ndarray):
        imports.add(_NUMPY)
        dtype = "object" if value.dtype == object else f"np.{value.dtype.name}"
        return f"np.array({_source(value.tolist(), imports)}, dtype={dtype})"
    if isinstance(value, (list, tuple)):
        inner = ", ".join(_source(v, imports) for v in value)
        if isinstance(value, list):
            return f"[{inner}]"
        return f"({inner},)" if len(value) == 1 else f"({inner})"
    sympy_form = _sympy(value, imports)
    if sympy_form is not None:
        return sympy_form
    text = getattr(value, "value", None)  # an enum such as Relation: its value reads back
    if isinstance(text, str):
        return repr(text)
    return repr(value)


def _float(value: Any, imports: set[str]) -> str:
    x = float(value)
    text = repr(x) if math.isfinite(x) else f"float({str(x)!r})"
    if isinstance(value, np.floating) and not isinstance(value, np.float64):
        imports.add(_NUMPY)
        return f"np.{type(value).__name__}({text})"  # float32, longdouble: not widened
    return text


def _sympy(value: Any, imports: set[str]) -> str | None:
    module = type(value).__module__ or ""
    if not module.startswith("sympy"):
        return None
    imports.add("import sympy")
    if getattr(value, "is_Rational", False):
        return f"sympy.Rational({int(value.p)}, {int(value.q)})"
    return f"sympy.sympify({str(value)!r})"


def snippet(function: str, arguments: Sequence[tuple[str, Any]], **options: Any) -> str:
    """Source that assigns each ``(name, value)`` of `arguments` and calls
    ``function(name, ...)`` with them and `options` (keywords), the function
    imported from :mod:`exactquads.testing`.  A value with more than
    :data:`SNIPPET_ROWS` rows is replaced by a comment saying so."""
    imports: set[str] = {f"from exactquads.testing import {function}"}
    lines = []
    for name, value in arguments:
        rows = len(value) if isinstance(value, (list, tuple, np.ndarray)) else 0
        if rows > SNIPPET_ROWS:
            lines.append(f"{name} = ...  # {rows} rows: too many to write out here")
            continue
        lines.append(f"{name} = {_source(value, imports)}")
    names = [name for name, _ in arguments]
    names += [f"{key}={_source(value, imports)}" for key, value in options.items()]
    lines.append(f"{function}({', '.join(names)})")
    return "\n".join([*import_block(imports), *lines])


def import_block(imports: set[str]) -> list[str]:
    """Import lines in the usual order: ``import x``, then ``from x import y``,
    exactquads last."""
    return sorted(
        imports,
        key=lambda line: (line.startswith("from exactquads"), line.startswith("from "), line),
    )
