"""Helpers for the recorder tests: tick records and tick blocks as the runtime would send them."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from sculptor.cbla.engine import TickResult
from sculptor.contracts.blocks import BlockLayout, TickBlock
from sculptor.contracts.ticks import ENGINE_CODES

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _children_import_this_checkout(monkeypatch):
    """The ``sculptor`` command and child scripts these tests start import this checkout's sculptor, not
    whichever one the environment installed (from a git worktree, the main checkout's)."""
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))


#: A group of 6 nodes with two sensors each, actions 0..1.
GROUP = BlockLayout(tuple(f"c1.n{i}" for i in range(6)), (2,) * 6, (0.0,) * 6, (1.0,) * 6)


def tick(t: float, node: str, output: float, **fields) -> dict:
    """A full tick record mapping (learner fields default to plausible values)."""
    rec = {
        "time": t, "node": node, "engine": "cbla", "sensors": [0.1, 0.2], "output": output,
        "prediction": [0.1, 0.25], "error": 0.05, "region": 0, "regions": 1, "action_value": 0.01,
        "best_action": output, "epsilon": 0.3, "explored": False, "relative_action_value": 1.0,
        "m_max": 1.0, "idle": False,
    }
    rec.update(fields)
    return rec


@pytest.fixture
def make_tick():
    return tick


def block(t: float, output: float) -> TickBlock:
    """One tick of :data:`GROUP`, every node learning, every output ``output``."""
    result = TickResult(np.array([output]), np.array([0.1, 0.25]), 0.05, 0, 1, 0.01, np.array([output]), 0.3,
                        False, 1.0, 1.0, False, 0)
    return TickBlock.pack(t, GROUP, [output] * 6, [result] * 6, np.full(12, 0.5), [ENGINE_CODES["cbla"]] * 6)


@pytest.fixture(params=["records", "blocks"])
def send_ticks(request):
    """``send(rec, n)``: hand ``rec`` ``n`` node ticks (distinct times) through ``Recorder.tick`` or ``Recorder.ticks``."""
    def by_records(rec, n, start=0):
        for i in range(start, start + n):
            rec.tick(tick(i * 0.01, f"c1.n{i % 6}", (i % 10) / 10))

    def by_blocks(rec, n, start=0):
        for i in range(start // 6, (start + n) // 6):
            rec.ticks(block(i * 0.01, (i % 10) / 10))

    return by_records if request.param == "records" else by_blocks
