"""The board's ceilings have one home (sculptor/safety/ceilings.py); the firmware's header is generated from it."""

from __future__ import annotations

import re
from pathlib import Path

from sculptor.safety.ceilings import BOUNDS, DEFAULT_CEILINGS, header

REPO = Path(__file__).resolve().parents[2]


def test_the_firmware_header_is_generated_from_the_python_table():
    on_disk = (REPO / "firmware" / "core" / "ceilings.h").read_text()
    assert on_disk == header(), "regenerate: python -m sculptor.safety.ceilings > firmware/core/ceilings.h"


def test_the_default_ceilings_are_a_valid_layout():
    assert DEFAULT_CEILINGS.problems() == []
    assert DEFAULT_CEILINGS.boot_hold_ms == max(DEFAULT_CEILINGS.min_cool_ms, DEFAULT_CEILINGS.window_ms)
    for name, (lo, hi, _) in BOUNDS.items():
        assert lo <= getattr(DEFAULT_CEILINGS, name) <= hi


def test_the_rule_for_a_host_is_stated_once_in_both_documents():
    # defect 4: docs/firmware.md said "within 5 s", docs/hardware.md "never looser than the defaults"
    rule = re.compile(r"<!-- sma-rule -->\n(.*?)\n<!-- /sma-rule -->", re.S)
    texts = [rule.findall((REPO / "docs" / name).read_text()) for name in ("firmware.md", "hardware.md", "protocol.md")]
    assert all(len(t) == 1 for t in texts), "each document holds the rule once, between the sma-rule markers"
    assert texts[0] == texts[1] == texts[2]
    d = DEFAULT_CEILINGS
    for figure in (f"{d.max_on_ms / 1000:g} s", f"{d.min_cool_ms / 1000:g} s", f"{d.duty_permille / 10:g} %",
                   f"{d.window_ms / 1000:g} s"):
        assert figure in texts[0][0], figure
