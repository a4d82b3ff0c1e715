"""Exact point input: every accepted form, every bad form, exactness, duplicates."""

from __future__ import annotations

import json
import re
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from exactquads.errors import InputError
from exactquads.geometry.points import PointSet, as_point_set, load_points, read_table, to_fraction
from exactquads.testing.strategies import point_sets
from tests import oracles

SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1]]


def exact_rows(ps: PointSet) -> list[tuple[Fraction, Fraction]]:
    return [ps.to_exact(int(k)) for k in ps.inverse]


# ------------------------------------------------------------ accepted forms


@pytest.mark.parametrize(
    "value, expected",
    [
        (3, Fraction(3)),
        (np.int32(-7), Fraction(-7)),
        (np.uint64(2**64 - 1), Fraction(2**64 - 1)),
        (0.1, Fraction(*(0.1).as_integer_ratio())),
        (np.float32(0.1), Fraction(*float(np.float32(0.1)).as_integer_ratio())),
        (Fraction(1, 3), Fraction(1, 3)),
        (Decimal("0.1"), Fraction(1, 10)),
        (Decimal("-2.5E-3"), Fraction(-1, 400)),
        (sympy.Rational(1, 3), Fraction(1, 3)),
        (sympy.Integer(-12), Fraction(-12)),
        (sympy.Float(0.5), Fraction(1, 2)),
        ("0.1", Fraction(1, 10)),
        ("1/3", Fraction(1, 3)),
        (" -1 / 3 ", Fraction(-1, 3)),
        ("-2.5e-3", Fraction(-1, 400)),
        ("+.5", Fraction(1, 2)),
        ("1E3", Fraction(1000)),
        ("7.", Fraction(7)),
        (b"12", Fraction(12)),
        ("1e-30", Fraction(1, 10**30)),
    ],
)
def test_to_fraction_accepts(value, expected):
    got = to_fraction(value)
    assert got == expected and isinstance(got, Fraction)


def test_longdouble_is_exact():
    v = np.longdouble(1) / 3
    assert to_fraction(v) == Fraction(*v.as_integer_ratio())
    ps = as_point_set(np.array([[v, 0], [1, 1], [0, 1]], dtype=np.longdouble))
    assert ps.to_exact(0)[0] == Fraction(*v.as_integer_ratio())


@pytest.mark.parametrize(
    "points",
    [
        SQUARE,
        tuple(tuple(p) for p in SQUARE),
        [list(p) for p in SQUARE],
        np.array(SQUARE, dtype=np.int8),
        np.array(SQUARE, dtype=np.int32),
        np.array(SQUARE, dtype=np.int64),
        np.array(SQUARE, dtype=np.uint64),
        np.array(SQUARE, dtype=np.float16),
        np.array(SQUARE, dtype=np.float32),
        np.array(SQUARE, dtype=np.float64),
        np.array(SQUARE, dtype=object),
        [(Fraction(x), Decimal(y)) for x, y in SQUARE],
        [(sympy.Integer(x), str(y)) for x, y in SQUARE],
        (p for p in SQUARE),
    ],
    ids=lambda p: type(p).__name__ + str(getattr(p, "dtype", "")),
)
def test_every_container_gives_the_same_set(points):
    ps = as_point_set(points)
    assert ps.ints.dtype == np.int64
    assert ps.ints.tolist() == SQUARE and ps.unit == 1 and ps.offset == (0, 0)
    assert ps.float_exact and ps.int64_safe and ps.merged == ()


def test_docstring_example_and_normalisation():
    ps = as_point_set([("0.1", 0), (0.5, "1/3"), (0, 0), ("0.1", 0)])
    assert ps.to_exact(0) == (Fraction(1, 10), 0)  # "0.1" is 1/10, not the float
    assert ps.to_exact(1) == (Fraction(1, 2), Fraction(1, 3))
    assert ps.merged == ((0, 3),) and ps.inverse.tolist() == [0, 1, 2, 0]
    assert (ps.ints >= 0).all() and ps.ints.min(axis=0).tolist() == [0, 0]


def test_float_is_its_binary_value():
    ps = as_point_set([(0.1, 0.0), (0.2, 0.0), (0.0, 1.0)])
    assert ps.to_exact(0)[0] == Fraction(0.1) != Fraction(1, 10)


def test_narrow_integer_arrays_do_not_overflow():
    """int32 input must be widened: the predicates multiply coordinates."""
    from exactquads.geometry.predicates import orient2d

    big = 2**29
    ps = as_point_set(np.array([[0, 0], [big, 1], [0, big], [1, 1]], dtype=np.int32))
    assert ps.ints.dtype == np.int64
    assert orient2d(ps, [0], [1], [2]).tolist() == [1]
    extreme = np.array([[-(2**63), 0], [2**63 - 1, 1], [0, 5]], dtype=np.int64)
    ps = as_point_set(extreme)
    assert [ps.to_exact(k)[0] for k in range(3)] == [-(2**63), 2**63 - 1, 0]


def test_huge_range_keeps_exact_values_and_inf_float_copy():
    ps = as_point_set([(1e-300, 0), (1e300, 1), (2, 3)])
    assert ps.to_exact(1)[0] == Fraction(1e300)
    assert ps.to_exact(0)[0] == Fraction(1e-300)
    assert not ps.float_exact and np.isinf(ps.floats).any()


# ------------------------------------------------------------------- files


def write(tmp_path, name, content):
    path = tmp_path / name
    (path.write_bytes if isinstance(content, bytes) else path.write_text)(content)
    return path


@pytest.mark.parametrize(
    "name, content",
    [
        ("a.txt", "# square\n0 0\n1 0   # comment\n\n1\t1\n0,1\n"),
        ("b.txt", "0, 0\r\n1 ,0\r\n1,1\r\n0 1"),
        ("c", "0 0\n1 0\n1 1\n0 1\n"),
        ("d.txt", "0.0 0\n1 0e0\n2/2 1\n0 1.000\n"),
        ("e.csv", "x,y\n0,0\n1,0\n1,1\n0,1\n"),
        ("f.csv", "0,0\n1,0\n1,1\n0,1\n"),
        ("g.csv", "# made by hand\nx, y\n0, 0\n1, 0\n1, 1\n0, 1\n"),
        ("h.json", json.dumps({"points": SQUARE})),
        ("i.json", json.dumps(SQUARE)),
        ("j.json", '[[0.0, 0], [1, "0"], ["1/1", 1.0], [0, 1]]'),
        ("k.txt", "\ufeff0 0\n1 0\n1 1\n0 1\n"),
    ],
)
def test_file_formats(tmp_path, name, content):
    path = write(tmp_path, name, content)
    ps = as_point_set(path)
    assert ps.ints.tolist() == SQUARE and ps.unit == 1
    assert as_point_set(str(path)).ints.tolist() == SQUARE


@pytest.mark.parametrize("dtype", [np.int64, np.int16, np.float64, np.float32])
def test_npy(tmp_path, dtype):
    path = tmp_path / "p.npy"
    np.save(path, np.array(SQUARE, dtype=dtype))
    assert as_point_set(path).ints.tolist() == SQUARE


def test_decimals_in_files_are_exact(tmp_path):
    text = "0.1 0.2\n-2.5e-3 1/3\n0 0\n"
    for name, content in [
        ("a.txt", text),
        ("a.csv", text.replace(" ", ",")),
        ("a.json", '[[0.1, 0.2], [-2.5e-3, "1/3"], [0, 0]]'),
    ]:
        ps = as_point_set(write(tmp_path, name, content))
        assert exact_rows(ps) == [
            (Fraction(1, 10), Fraction(1, 5)),
            (Fraction(-1, 400), Fraction(1, 3)),
            (0, 0),
        ]


def test_integer_fast_path_matches_general_path(tmp_path):
    rng = np.random.default_rng(0)
    values = rng.integers(-(10**17), 10**17, size=(3000, 2))
    lines = [f"{x} {y}" if i % 3 else f"{x},{y}  # c" for i, (x, y) in enumerate(values)]
    path = write(tmp_path, "big.txt", "# header comment\n" + "\n".join(lines) + "\n")
    fast = load_points(path)
    assert isinstance(fast, np.ndarray) and fast.dtype == np.int64
    assert fast.tolist() == values.tolist()
    general = as_point_set(read_table(path, columns=2))
    ps = as_point_set(path)
    assert (ps.ints == general.ints).all() and ps.unit == general.unit
    assert ps.offset == general.offset and ps.merged == general.merged
    # 19 digits or a decimal point leave the fast path, still exact
    path = write(tmp_path, "mixed.txt", "1 2\n1234567890123456789012 3\n0.5 1\n")
    assert [tuple(r) for r in load_points(path)] == [
        (1, 2),
        (1234567890123456789012, 3),
        (Fraction(1, 2), 1),
    ]


def test_a_cgshop_sized_file(tmp_path):
    # 100,000 integer points below 10**7, the shape of the CG:SHOP uniform instances
    values = np.random.default_rng(1).integers(0, 10**7, size=(100_000, 2))
    path = tmp_path / "uniform.txt"
    path.write_text("# generated\n" + "\n".join(f"{x} {y}" for x, y in values.tolist()) + "\n")
    ps = as_point_set(path)
    assert ps.n_input == 100_000 and ps.int64_safe
    assert ps.n == len({tuple(row) for row in values.tolist()})


# --------------------------------------------------------------- bad forms


@pytest.mark.parametrize(
    "points, message",
    [
        ([(0, float("nan"))], r"point 0, y: nan is not a finite number"),
        ([(0, 0), (float("inf"), 1)], r"point 1, x: inf is not a finite number"),
        ([(0, 0), (1, -float("inf"))], r"point 1, y: -inf"),
        (np.array([[0.0, 1.0], [np.nan, 2.0]]), r"point 1, x: .*nan"),
        ([(0, 0), (Decimal("NaN"), 1)], r"point 1, x: .*not a finite"),
        ([(0, 0), ("nan", 1)], r"point 1, x: 'nan' is not a finite number"),
        ([(0, 0), ("-Infinity", 1)], r"point 1, x: '-Infinity' is not a finite"),
        ([(0, 0), (1, "abc")], r"point 1, y: 'abc' is not a number"),
        ([(0, 0), (1, "0x10")], r"point 1, y: '0x10' is not a number"),
        ([(0, 0), (1, "1/0")], r"point 1, y: zero denominator"),
        ([(0, 0), (True, 1)], r"point 1, x: a boolean"),
        ([(0, 0), (1j, 1)], r"point 1, x: cannot read complex"),
        ([(0, 0), (sympy.sqrt(2), 1)], r"point 1, x: cannot read"),
        ([(0, 0), (1, 2, 3)], r"point 1: expected 2 coordinates, got 3"),
        ([(0, 0), (1,)], r"point 1: expected 2 coordinates, got 1"),
        ([(0, 0), "12"], r"point 1: expected an \(x, y\) pair"),
        ([(0, 0), 5], r"point 1: expected an \(x, y\) pair"),
        (np.zeros((3, 3)), r"2 coordinates each"),
        (np.zeros((3, 3), dtype=int), r"2 coordinates each"),
        (np.zeros(4), r"\(N, 2\) array"),
        ([], r"empty input"),
        (np.zeros((0, 2)), r"empty input"),
        (np.zeros((0, 2), dtype=int), r"empty input"),
        (42, r"sequence of \(x, y\) pairs"),
        ([(0, 0), ("1e999999999", 1)], r"point 1, x: .*exponent"),
        ([(0, 0), (Decimal("1e-99999999"), 1)], r"point 1, x: .*exponent"),
        ([(0, 0), ("9" * 5000, 1)], r"point 1, x: .*too many digits"),
    ],
)
def test_bad_values_name_the_index(points, message):
    with pytest.raises(InputError, match=message):
        as_point_set(points)


@pytest.mark.parametrize(
    "name, content, message",
    [
        ("a.txt", "0 0\n1 1\n# c\n2 nan\n", r"a.txt:4, column 2: 'nan' is not a finite"),
        ("b.txt", "0 0\ninf 1\n", r"b.txt:2, column 1: 'inf' is not a finite"),
        ("c.txt", "0 0\n1 1\n2 two\n", r"c.txt:3, column 2: 'two' is not a number"),
        ("d.txt", "0 0\n1 1 1\n", r"d.txt:2: expected 2 values, got 3"),
        ("e.txt", "0 0\n\n7\n", r"e.txt:3: expected 2 values, got 1"),
        ("f.txt", "", r"f.txt: no data rows \(empty input\)"),
        ("g.txt", "# only\n\n  # comments\n", r"empty input"),
        ("h.txt", b"\x00\x01\x02binary", r"h.txt: binary data"),
        ("i.txt", b"0 0\n1 1\n\xff\xfe\x80 2\n", r"i.txt:3: not UTF-8 text"),
        ("j.txt", "1 2\x0c\n3 4\n5 x\n", r"j.txt:3, column 2"),  # form feed: not a line end
        ("k.csv", "nan,nan\n1,2\n", r"k.csv:1, column 1: 'nan' is not a finite"),
        ("l.csv", "x,y\n1,2\n3\n", r"l.csv:3: expected 2 values, got 1"),
        ("m.csv", "x,y\n", r"empty input"),
        ("n.json", '{"pts": []}', r"n.json: JSON object has no 'points' key"),
        ("o.json", "[]", r"o.json: no points \(empty input\)"),
        ("p.json", "[[0, 0], [1, NaN]]", r"p.json: point 1: .*not a finite"),
        ("q.json", "[[0, 0], [1, 2, 3]]", r"p?q.json: point 1: expected \[x, y\]"),
        ("r.json", "[[0, 0],\n [1, 2]", r"r.json:2: invalid JSON"),
        ("s.json", '{"points": 5}', r"s.json: expected a list"),
        ("t.json", '[[0, 0], [1, "abc"]]', r"t.json: point 1: 'abc' is not a number"),
        ("u.json", "[[1" + "0" * 5000 + ", 2]]", r"u.json: unreadable JSON number"),
        ("v.npy", b"\x93NUMPY garbage", r"v.npy: not a readable .npy"),
    ],
)
def test_bad_files_name_the_line(tmp_path, name, content, message):
    path = write(tmp_path, name, content)
    with pytest.raises(InputError, match=message):
        as_point_set(path)


def test_bad_npy_arrays(tmp_path):
    for array, message in [
        (np.zeros((3, 3)), r"expected a numeric \(N, 2\) array"),
        (np.array([[True, False]]), r"expected a numeric"),
        (np.array([[1 + 1j, 0]]), r"expected a numeric"),
        (np.array([[0.0, 0.0], [np.inf, 1.0]]), r"point 1, x: .*inf"),
    ]:
        path = tmp_path / "x.npy"
        np.save(path, array)
        with pytest.raises(InputError, match=message):
            as_point_set(path)
    obj = tmp_path / "o.npy"
    np.save(obj, np.array([[Fraction(1), 2]], dtype=object), allow_pickle=True)
    with pytest.raises(InputError, match="not a readable"):
        as_point_set(obj)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        as_point_set(tmp_path / "nope.txt")
    with pytest.raises(InputError, match="no such file"):
        as_point_set(tmp_path / "nope.npy")
    with pytest.raises(InputError, match="is a directory"):
        as_point_set(tmp_path)


def test_require_counts_distinct_points():
    ps = as_point_set([(0, 0), (1, 0), (0, 0), (1, 1)])
    assert ps.n == 3 and ps.n_input == 4
    with pytest.raises(InputError, match=r"at least 4 distinct points, got 3 \(4 before merging"):
        ps.require(4)
    assert as_point_set(SQUARE).require(4).n == 4
    with pytest.raises(InputError, match="at least 4 distinct points, got 2$"):
        as_point_set([(0, 0), (1, 1)]).require(4)


def test_duplicates_error_names_the_pair():
    points = [(0, 0), (1, 0), ("1", "0.0"), (1, 1), (Fraction(1), 0)]
    with pytest.raises(InputError, match=r"points 1 and 2 are equal \(duplicates='error'\)"):
        as_point_set(points, duplicates="error")
    merged = as_point_set(points)
    with pytest.raises(InputError, match="points 1 and 2 are equal"):
        as_point_set(merged, duplicates="error")
    assert as_point_set(merged) is merged
    with pytest.raises(InputError, match="'merge' or 'error'"):
        as_point_set(points, duplicates="drop")


# ------------------------------------------------- exactness, laws (hypothesis)


@settings(max_examples=500)
@given(point_sets(form="mixed"))
def test_round_trip_merge_and_flags(points):
    """to_exact(inverse[i]) is the caller's value i; merged groups are the equal
    values by caller index; ints = (value - offset) / unit; flags match."""
    ps = as_point_set(points)
    values = [oracles.exact_point(p) for p in points]
    assert exact_rows(ps) == values
    groups: dict = {}
    for i, v in enumerate(values):
        groups.setdefault(v, []).append(i)
    assert ps.merged == tuple(tuple(g) for g in groups.values() if len(g) > 1)
    assert ps.n == len(groups) and ps.n_input == len(points)
    assert ps.original.tolist() == [g[0] for g in groups.values()]
    assert [values[i] for i in ps.original] == [ps.to_exact(k) for k in range(ps.n)]
    ints = ps.exact_ints()
    for (x, y), (vx, vy) in zip(ints, (values[i] for i in ps.original), strict=True):
        assert (ps.offset[0] + x * ps.unit, ps.offset[1] + y * ps.unit) == (vx, vy)
    top = max(max(p) for p in ints)
    assert min(min(p) for p in ints) == 0
    assert ps.float_exact == (top < 2**53) and ps.int64_safe == (top < 2**30)
    assert ps.ints.dtype == (np.int64 if top < 2**62 else object)
    assert ps.floats.dtype == np.float64
    if ps.float_exact:
        assert [tuple(map(int, f)) for f in ps.floats.tolist()] == ints
    if len(groups) > 1:  # coordinates share no common factor
        from math import gcd

        assert gcd(*(v for p in ints for v in p)) == 1


@settings(max_examples=300)
@given(
    st.lists(
        st.tuples(
            st.floats(allow_nan=False, allow_infinity=False),
            st.floats(allow_nan=False, allow_infinity=False),
        ),
        min_size=1,
    )
)
def test_float_arrays_round_trip_exactly(rows):
    """float64 arrays (vectorised frexp path) give back every float exactly."""
    ps = as_point_set(np.array(rows, dtype=np.float64))
    assert exact_rows(ps) == [(Fraction(x), Fraction(y)) for x, y in rows]
    listed = as_point_set(rows)
    assert ps.ints.tolist() == listed.ints.tolist() and ps.unit == listed.unit


@settings(max_examples=300)
@given(st.lists(st.tuples(st.integers(-(2**70), 2**70), st.integers(-(2**70), 2**70)), min_size=1))
def test_integer_arrays_round_trip(rows):
    array = np.array(rows, dtype=object)
    for candidate in (array, rows):
        ps = as_point_set(candidate)
        assert exact_rows(ps) == [(Fraction(x), Fraction(y)) for x, y in rows]
    small = [(x % 2**40, y % 2**40) for x, y in rows]
    ps = as_point_set(np.array(small, dtype=np.int64))
    assert exact_rows(ps) == [(Fraction(x), Fraction(y)) for x, y in small]


@settings(max_examples=300)
@given(st.fractions(max_denominator=10**6), st.sampled_from(["str", "decimal"]))
def test_strings_are_exact(value, form):
    text = f"{value.numerator}/{value.denominator}"
    assert to_fraction(text) == value
    decimal = Decimal(value.numerator) / Decimal(value.denominator)
    text = str(decimal) if form == "str" else decimal
    assert to_fraction(text) == Fraction(decimal)


def test_error_messages_are_one_line():
    with pytest.raises(InputError) as error:
        as_point_set([(0, 0), ("x" * 500, 1)])
    assert "\n" not in str(error.value) and len(str(error.value)) < 120
    assert re.search(r"point 1, x", str(error.value))
