"""The thesis' Random Mode link generator, seeded, without self-links."""

from __future__ import annotations

import random

ATTEMPTS = 1000


def random_links(nodes: list[str], count: int, seed: int) -> list[tuple[str, str]] | None:
    """Random Mode (thesis 5.3, facts file): every node first receives one
    random source, then ``count - n`` distinct sources are linked to
    ``count - n`` distinct destinations. No self-links, no repeated link.

    Returns (source, destination) pairs, or None when no such set was found
    in :data:`ATTEMPTS` seeded tries (only possible for very small n).
    Python's seeded Mersenne Twister keeps the result the same across
    versions and machines, and keeps numpy out of `sculptor validate`.
    """
    n = len(nodes)
    extra = count - n
    if n < 2 or not 0 <= extra <= n:
        return None
    rng = random.Random(seed)
    for _ in range(ATTEMPTS):
        links = []
        for i, dst in enumerate(nodes):
            j = rng.randrange(n - 1)
            links.append((nodes[j if j < i else j + 1], dst))
        sources = rng.sample(range(n), extra)
        dests = rng.sample(range(n), extra)
        pairs = [(nodes[s], nodes[d]) for s, d in zip(sources, dests)]
        existing = set(links)
        if all(s != d for s, d in pairs) and not existing & set(pairs):
            return links + pairs
    return None
