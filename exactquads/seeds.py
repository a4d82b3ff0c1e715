"""One meaning of ``seed`` for every random choice in the package.

Every function that draws random numbers takes ``seed`` and hands it to one of
the helpers below, so the same value means the same thing everywhere (as
scipy's SPEC 7 and networkx's ``py_random_state`` do):

- ``None``: fresh entropy from the operating system (a different run each time);
- a non-negative int: a fixed stream, the same outputs on every run;
- a :class:`numpy.random.Generator`: used as it is (its state advances);
- a :class:`numpy.random.SeedSequence`: the stream it seeds.

Anything else (bools, negative ints, floats) raises
:class:`~exactquads.errors.InputError`.  With an int the helpers build exactly
what the package always built (``default_rng(seed)``, ``SeedSequence(seed)``),
so integer-seeded outputs do not depend on which helper a module uses.

Examples
--------
>>> import numpy as np
>>> generator(7).integers(100) == np.random.default_rng(7).integers(100)
np.True_
>>> seed_sequence(3).entropy, integer_seed(12)
(3, 12)
>>> rng = np.random.default_rng(0)
>>> generator(rng) is rng
True
"""

from __future__ import annotations

import numbers
from typing import Any, TypeAlias

import numpy as np

from exactquads.errors import InputError

__all__ = ["Seed", "generator", "integer_seed", "seed_sequence", "stream"]

#: What a ``seed=`` parameter accepts.
Seed: TypeAlias = "int | np.random.Generator | np.random.SeedSequence | None"

_INT_SEEDS = 2**63  # integer seeds drawn for None / a Generator lie in [0, 2**63)


def _checked_int(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise InputError(
            "seed must be None, a non-negative integer, a numpy Generator or a "
            f"SeedSequence; got {seed!r}"
        )
    return int(seed)


def generator(seed: Seed = None) -> np.random.Generator:
    """A :class:`numpy.random.Generator` for `seed` (``default_rng`` semantics)."""
    if seed is None or isinstance(seed, np.random.Generator | np.random.SeedSequence):
        return np.random.default_rng(seed)
    return np.random.default_rng(_checked_int(seed))


def stream(seed: Seed, key: int) -> np.random.Generator:
    """A Generator for stream number ``key`` of `seed`, apart from :func:`generator`'s.

    ``default_rng([seed, key])`` for an int; a SeedSequence's child with spawn
    key ``key``; a Generator is its own single stream (used as it is); None
    draws fresh entropy.
    """
    if isinstance(seed, np.random.SeedSequence):
        child = np.random.SeedSequence(seed.entropy, spawn_key=(*seed.spawn_key, key))
        return np.random.default_rng(child)
    if seed is None or isinstance(seed, np.random.Generator):
        return np.random.default_rng(seed)
    return np.random.default_rng([_checked_int(seed), key])


def seed_sequence(seed: Seed = None) -> np.random.SeedSequence:
    """A :class:`numpy.random.SeedSequence` for `seed`, to spawn independent streams.

    A Generator gives a sequence seeded by one draw from it (its state advances).
    """
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if seed is None:
        return np.random.SeedSequence()
    if isinstance(seed, np.random.Generator):
        return np.random.SeedSequence(int(seed.integers(_INT_SEEDS)))
    return np.random.SeedSequence(_checked_int(seed))


def integer_seed(seed: Seed = None) -> int:
    """A non-negative int standing for `seed`, to report and to pass on.

    An int is returned as it is; None draws fresh entropy, a Generator one
    draw, a SeedSequence its first state word; all below 2**63.
    """
    if seed is None:
        return int(np.random.SeedSequence().entropy % _INT_SEEDS)
    if isinstance(seed, np.random.Generator):
        return int(seed.integers(_INT_SEEDS))
    if isinstance(seed, np.random.SeedSequence):
        return int(seed.generate_state(1, np.uint64)[0] % _INT_SEEDS)
    return _checked_int(seed)
