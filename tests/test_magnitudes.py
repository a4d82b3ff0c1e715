"""Any magnitude, every command: points whose spread is 2**-1100, 2**600,
2**1000 or 2**1100 are quadrangulated, paired and solved to a certified answer,
with no float overflow on the way (numpy's warnings are errors here)."""

from __future__ import annotations

import random
import warnings
from fractions import Fraction

import numpy as np
import pytest

from exactquads.certificate import certify
from exactquads.geometry.image import ROUNDED_LIMIT, float_image
from exactquads.geometry.points import as_point_set
from exactquads.optimum import maximum_quadrangulation
from exactquads.pairing import pair_triangles
from exactquads.routes import quadrangulate


def spread_at(bits: int, n: int = 30, seed: int = 0) -> list[tuple[Fraction, Fraction]]:
    """n random points: integers of `bits` random bits (their grid spans 2**bits),
    or for bits < 0 60-bit integers times 2**bits (the caller's floats underflow)."""
    rng = random.Random(seed)
    if bits > 0:
        return [
            (Fraction(rng.getrandbits(bits)), Fraction(rng.getrandbits(bits))) for _ in range(n)
        ]
    unit = Fraction(2) ** bits
    return [(rng.getrandbits(60) * unit, rng.getrandbits(60) * unit) for _ in range(n)]


@pytest.mark.parametrize("bits", [-1100, 600, 1000, 1100])
def test_every_command_answers_at_any_magnitude(bits):
    points = spread_at(bits)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        results = [
            quadrangulate(points, iterations=4, seed=1),
            pair_triangles(points, seed=1),
            # 12 points: the clique cuts test candidates in Python ints (slow at 2**1100)
            maximum_quadrangulation(points[:12], time_limit=2, seed=1),
        ]
    for result in results:
        assert len(result.quads) > 0
        assert certify(result.points, result.quads).valid  # independent of its own flag


def test_huge_spreads_give_cgal_a_scaled_image():
    """Beyond 2**200 the rounded floats would make heights and lifted predicates
    overflow; the image is then the grid shifted to 53 bits, still injective."""
    for bits in (199, 600, 1000):
        ps = as_point_set(spread_at(bits))
        image = float_image(ps)
        top = np.abs(ps.floats).max()
        assert image.kind == ("rounded" if top < ROUNDED_LIMIT else "scaled")
        assert np.isfinite(image.coordinates).all()
        assert len(np.unique(image.coordinates, axis=0)) == ps.n
