"""Fixtures of the firmware tests: one make run per session, a board per test."""

from __future__ import annotations

import pytest

from tests.firmware.harness import HostFirmware, build

FREE = (0, 1, 2, 3, 4, 5, 6, 7, 12, 13, 14, 15)
"""The output ports the test boards' build leaves free (LEDs, motors); 8-11 and 16-23 are limited."""


@pytest.fixture(scope="session")
def build_dir():
    return build("host", "asan", "tools")


@pytest.fixture
def board(build_dir):
    with HostFirmware(build_dir / "host" / "sculptor-fw", board_id="c1", free=FREE) as fw:
        yield fw
