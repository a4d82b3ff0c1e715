"""One meaning of ``seed``: None, ints, Generators and SeedSequences everywhere."""

import numpy as np
import pytest

from exactquads import InputError, quadrangulate
from exactquads.mis.local import local_search
from exactquads.paper import pointsets
from exactquads.quads.tetra import tetra_candidates
from exactquads.seeds import generator, integer_seed, seed_sequence, stream

POINTS = pointsets.random_uniform(40, seed=2)


@pytest.mark.parametrize("bad", [-1, True, 1.5, "3", [1, 2]])
def test_bad_seeds_are_refused_by_every_helper(bad):
    for helper in (generator, integer_seed, seed_sequence, lambda s: stream(s, 1)):
        with pytest.raises(InputError, match="seed must be"):
            helper(bad)


def test_ints_build_what_numpy_builds():
    """An int is numpy's own seeding: the integer-seeded outputs never change."""
    assert generator(5).random() == np.random.default_rng(5).random()
    assert stream(5, 1).random() == np.random.default_rng([5, 1]).random()
    assert seed_sequence(5).entropy == 5 and integer_seed(5) == 5
    assert integer_seed(np.uint32(7)) == 7


def test_none_draws_fresh_entropy():
    assert integer_seed(None) != integer_seed(None)  # fails with probability 2**-63
    assert 0 <= integer_seed(None) < 2**63


def test_a_generator_is_used_and_advanced():
    rng = np.random.default_rng(3)
    twin = np.random.default_rng(3)
    assert generator(rng) is rng and stream(rng, 4) is rng
    assert integer_seed(rng) == int(twin.integers(2**63))
    assert integer_seed(rng) != integer_seed(np.random.default_rng(3))  # it moved on


def test_a_seed_sequence_seeds_its_stream():
    sequence = np.random.SeedSequence(11)
    assert seed_sequence(sequence) is sequence
    assert generator(sequence).random() == np.random.default_rng(sequence).random()
    assert stream(sequence, 2).random() != generator(sequence).random()


@pytest.mark.parametrize(
    "make", [lambda: np.random.default_rng(8), lambda: np.random.SeedSequence(8)]
)
def test_quadrangulate_reports_the_int_that_reproduces_a_run(make):
    # the greedy solver: a time-limited local search stops where the machine's
    # speed says, which no seed can reproduce
    first = quadrangulate(POINTS, iterations=3, seed=make())
    again = quadrangulate(POINTS, iterations=3, seed=first.stats["seed"])
    assert first.stats["seed"] == integer_seed(make())
    assert first.quads.tolist() == again.quads.tolist()


def test_candidates_local_search_and_point_sets_take_generators():
    by_int = tetra_candidates(POINTS, iterations=2, seed=seed_sequence(np.random.default_rng(1)))
    by_generator = tetra_candidates(POINTS, iterations=2, seed=np.random.default_rng(1))
    assert np.array_equal(by_int.quads, by_generator.quads)
    graph = (np.array([0, 1, 3, 4]), np.array([1, 0, 2, 1]))  # path 0-1-2
    result = local_search(graph, max_iterations=5, time_limit=None, seed=np.random.default_rng(0))
    assert result.size == 2 and isinstance(result.stats["seed"], int)
    for family in ("Random", "BlocksFilled", "duplicated", "thirds"):
        points = pointsets.FAMILIES[family].generate(30, seed=np.random.default_rng(4))
        assert len(points) == 30
