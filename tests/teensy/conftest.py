"""Fixtures of the hardware tests: the host firmware built once, boards started per test."""

import pytest

from .hostfw import firmware_binary, start_board


@pytest.fixture(scope="session")
def firmware():
    return firmware_binary()


@pytest.fixture
def board(firmware):
    b = start_board(firmware, "b0")
    yield b
    b.stop()


@pytest.fixture
def boards(firmware):
    started = [start_board(firmware, f"b{i}") for i in range(3)]
    yield started
    for b in started:
        b.stop()
