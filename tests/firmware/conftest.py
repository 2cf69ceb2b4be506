"""Fixtures of the firmware tests: one make run per session."""

from __future__ import annotations

import pytest

from tests.firmware.harness import HostFirmware, build


@pytest.fixture(scope="session")
def build_dir():
    return build("host", "asan", "tools")


@pytest.fixture
def board(build_dir):
    with HostFirmware(build_dir / "host" / "sculptor-fw", ("--id", "c1")) as fw:
        yield fw
