"""Fixtures of the hardware tests: the host firmware built once, boards started per test."""

import pytest

from .hostfw import HostBoard, build_firmware


@pytest.fixture(scope="session")
def firmware(tmp_path_factory):
    return build_firmware(tmp_path_factory.mktemp("fw-build"))


@pytest.fixture
def board(firmware):
    b = HostBoard(firmware, "b0")
    yield b
    b.stop()


@pytest.fixture
def boards(firmware):
    started = [HostBoard(firmware, f"b{i}") for i in range(3)]
    yield started
    for b in started:
        b.stop()
