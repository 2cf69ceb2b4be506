"""Review of issue 17: the soak's checker must see a limiter that under-charges on-time.

fw-soak's checker charges each millisecond at max(the pin's level at its end,
the highest level written during it). A pin that is on when a millisecond
begins and is switched off during it (every cut by a limit, every host "off")
is charged 0 for that millisecond, so the checker is one millisecond of heat
and one of rest more lenient than the rule ("every millisecond of the clock
an output touches is charged") for nearly every on-period. A core that leaves
exactly that millisecond uncharged overruns max_on_ms and shortens every
cool-down, and the soak of the test suite passes it.
"""

from __future__ import annotations

import shutil
import subprocess

from tests.firmware.harness import FIRMWARE

UNCHARGED_LAST_MS = (
    "    charge(static_cast<uint32_t>(driven_) * dt);",
    "    charge(static_cast<uint32_t>(driven_) * (requested == 0 ? dt - 1 : dt));",
)


def test_the_soak_sees_a_core_that_leaves_the_millisecond_of_each_off_uncharged(tmp_path):
    tree = tmp_path / "firmware"
    shutil.copytree(FIRMWARE, tree, ignore=shutil.ignore_patterns("build"))
    source = tree / "core" / "sma_limiter.cpp"
    text = source.read_text()
    assert UNCHARGED_LAST_MS[0] in text
    source.write_text(text.replace(*UNCHARGED_LAST_MS))
    build = tmp_path / "build"
    subprocess.run(["make", "-s", "-C", str(tree), f"BUILD={build}", str(build / "host" / "fw-soak")], check=True,
                   capture_output=True)
    done = subprocess.run([str(build / "host" / "fw-soak"), "1", "0.2", str(2**32 - 1_800_000)], capture_output=True,
                          text=True, timeout=300)
    assert "VIOLATION" in done.stderr, done.stdout  # today: 0 violations (a fixed checker reports ~16,000)
