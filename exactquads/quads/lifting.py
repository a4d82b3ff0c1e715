"""The heights of a lifting: the laws that draw them and their registry.

A lifting puts point i at height h_i; the paper draws h_i uniformly from
(0, c), c the closest-pair distance (:mod:`~exactquads.quads.closest_pair`).
A law is any ``law(xy, c, rng)`` (:data:`HeightLaw`); :data:`HEIGHT_LAWS` names
them for ``heights=`` (``uniform``, ``multiscale``, and the adaptive laws of
:mod:`~exactquads.quads.adaptive`), and :func:`register_height_law` adds one.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from exactquads.errors import InputError
from exactquads.plugins import own

__all__ = [
    "HEIGHT_LAWS",
    "HeightLaw",
    "height_law",
    "multiscale_heights",
    "random_heights",
    "register_height_law",
    "uniform_heights",
]


def random_heights(n: int, c: float, rng: np.random.Generator, *, scale: float = 1.0) -> np.ndarray:
    """Heights drawn uniformly from the open interval (0, scale*c), float64.

    The paper lifts point i to height h_i in (0, c), c the closest-pair
    distance; ``scale`` widens or narrows the interval (its Fig. 9 uses
    0.25c ... 4c).  Draws that round onto an end point are redrawn, so every
    value is strictly inside.
    """
    hi = float(c) * float(scale)
    if not (math.isfinite(hi) and hi > np.nextafter(0.0, 1.0)):
        raise InputError(f"the height interval (0, {hi!r}) is empty or not finite")
    if n < 0:
        raise InputError(f"number of heights must be >= 0, got {n}")
    h = hi * rng.random(n)
    bad = np.flatnonzero((h <= 0.0) | (h >= hi))
    while len(bad):
        h[bad] = hi * rng.random(len(bad))
        bad = bad[(h[bad] <= 0.0) | (h[bad] >= hi)]
    return h


#: A height law: ``law(xy, c, rng)`` returns one finite float64 height per row
#: of the ``(n, 2)`` float64 points ``xy``, drawing from the Generator ``rng``;
#: ``c`` is the height scale times the closest-pair distance of ``xy``.
HeightLaw = Callable[[np.ndarray, float, np.random.Generator], np.ndarray]


def uniform_heights(xy: np.ndarray, c: float, rng: np.random.Generator) -> np.ndarray:
    """The paper's height law: uniform in the open interval (0, c) (:func:`random_heights`)."""
    return random_heights(len(xy), c, rng)


#: Natural logarithm of the ratio of the largest to the smallest height of the
#: "multiscale" law (docs/heights.md measures 10, 20 and 40).
MULTISCALE_SPREAD = 20.0


def multiscale_heights(
    xy: np.ndarray, c: float, rng: np.random.Generator, spread: float = MULTISCALE_SPREAD
) -> np.ndarray:
    """Log-uniform heights in (0, c): ``c * exp(-spread * u)`` for the
    paper's uniform draw u in (0, 1), so neighbouring heights differ by orders of
    magnitude and the liftings differ more from one another (more distinct
    valid quads per lifting after the first few, docs/heights.md).  Where
    rounding leaves the open interval (c near the smallest double), a uniform
    height of :func:`random_heights` drawn next from ``rng``.
    """
    u = random_heights(len(xy), 1.0, rng)
    h = float(c) * np.exp(-float(spread) * u)
    outside = ~((h > 0.0) & (h < c))
    if outside.any():
        h[outside] = random_heights(len(xy), c, rng)[outside]
    return h


#: The height laws by name (``heights="uniform"``); :func:`register_height_law` adds one.
HEIGHT_LAWS: dict[str, HeightLaw] = {
    "uniform": own(uniform_heights),
    "multiscale": own(multiscale_heights),
}


def register_height_law(name: str, law: HeightLaw) -> None:
    """Make ``law`` (see :data:`HeightLaw`) available as ``heights=name``.

    A law used with a process pool must be picklable (a module-level function).
    """
    if not isinstance(name, str) or not name:
        raise InputError(f"a height law's name must be a non-empty string, got {name!r}")
    if not callable(law):
        raise InputError(f"height law {name!r} must be callable, got {law!r}")
    HEIGHT_LAWS[name] = law


def height_law(spec: str | HeightLaw) -> tuple[str, HeightLaw]:
    """The name and function of a height law given by registered name or as a callable."""
    if callable(spec):
        return getattr(spec, "__name__", repr(spec)), spec
    if isinstance(spec, str) and spec in HEIGHT_LAWS:
        return spec, HEIGHT_LAWS[spec]
    raise InputError(
        f"heights must be one of {', '.join(map(repr, HEIGHT_LAWS))}, a callable "
        f"law(xy, c, rng) or arrays of heights; got {spec!r}"
    )
