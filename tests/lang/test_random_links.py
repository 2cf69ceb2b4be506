"""Random Mode link generation: seeded, no self-links, every node a source first."""

import pytest

from sculptor.lang.randomlinks import random_links

NODES = [f"n{i:02d}" for i in range(60)]


@pytest.mark.parametrize("seed", range(20))
def test_shape_for_many_seeds(seed):
    links = random_links(NODES, 111, seed)
    assert len(links) == 111 and len(set(links)) == 111
    assert all(s != d for s, d in links)
    first = links[:60]
    assert [d for _, d in first] == NODES            # step 1: every node receives one source
    rest = links[60:]
    assert len({s for s, _ in rest}) == 51 and len({d for _, d in rest}) == 51  # step 2: distinct


def test_same_seed_same_links_other_seed_differs():
    assert random_links(NODES, 111, 5) == random_links(NODES, 111, 5)
    assert random_links(NODES, 111, 5) != random_links(NODES, 111, 6)


@pytest.mark.parametrize("n,count", [(1, 1), (5, 4), (5, 11), (2, 3)])
def test_impossible_requests_give_none(n, count):
    assert random_links(NODES[:n], count, 0) is None


def test_extremes_that_are_possible():
    assert len(random_links(NODES[:2], 2, 0)) == 2
    assert len(random_links(NODES[:10], 20, 3)) == 20
