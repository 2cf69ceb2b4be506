"""Hours of board time on a fake clock, against every fault at once (firmware/tools/soak.cpp).

A simulated host that commands full power forever, goes silent, replays old
frames and reconnects, a link that drops, flips and delays bytes, unplugs,
watchdog resets and failing output writes; an independent checker of the
pins fails the run on any violation. Seeds start the clock just before the
2^31 and 2^32 ms wraps so both are crossed.
"""

from __future__ import annotations

import subprocess

import pytest


def soak(binary, seed: int, hours: float, start: int) -> dict[str, float]:
    done = subprocess.run([str(binary), str(seed), str(hours), str(start)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0 and "VIOLATION" not in done.stderr, done.stderr[-3000:]
    words = done.stdout.split()
    return {k: float(v) for k, v in zip(words[::2], words[1::2])}


@pytest.mark.parametrize("seed,start", [(1, 2**32 - 1_800_000), (2, 2**31 - 1_800_000)])
def test_an_hour_of_faults_never_breaks_a_limit(build_dir, seed, start):
    stats = soak(build_dir / "host" / "fw-soak", seed, 1.0, start)
    assert stats["violations"] == 0
    # every kind of fault happened, and the wires were on a good part of the time
    for key in ("resets", "unplugs", "sessions", "refused", "replays", "dropped", "flipped"):
        assert stats[key] > 0, key
    assert stats["on_ms"] > 1_000_000


def test_the_soak_under_the_sanitizers(build_dir):
    stats = soak(build_dir / "asan" / "fw-soak", 3, 0.1, 2**32 - 100_000)
    assert stats["violations"] == 0 and stats["sessions"] > 0
