"""Review of issue 17, simulator side: the boards' SMA limits over per-board exchanges."""

from __future__ import annotations

from sculptor.backends.sim import SimBackend
from sculptor.backends.sim.sculpture import SimDevice, SimSculpture, SmaSpec


def _two_boards() -> SimBackend:
    devices = (SimDevice("a.w", "sma_wire", "a", "u1", (0.0, 0.0, 1.0), ("a.w",), sma=SmaSpec()),
               SimDevice("b.led", "led", "b", "u2", (1.0, 0.0, 1.0), ("b.led",)))
    backend = SimBackend()
    backend.start_sculpture(SimSculpture(devices), 1)
    return backend


def test_a_board_without_wires_exchanges_alone_and_reports_no_other_boards_limits():
    # BoardLimits.apply looks a board's wires up with self._rows.get(board): a board with no SMA
    # wire gets None, which apply takes as "every board". So an exchange of board b steps board
    # a's wire limiters (extra steps change the look-ahead, so per-board and batch runs differ)
    # and, once a's wire is limited, raises KeyError('b') from self._limited[b].
    backend = _two_boards()
    seen_by_b = []
    for k in range(1, 100):
        t = k * 0.05
        backend.exchange("a", {"a.w": 1.0}, t)
        seen_by_b += backend.exchange("b", {"b.led": 1.0}, t + 0.025).events
    assert not [e for e in seen_by_b if e.kind == "board" and e.source == "a"]


def test_a_wire_asked_to_heat_after_a_long_rest_is_not_limited():
    # The limiter judges a request over the gap since its previous step. Exchanges of a board whose
    # wires were off and asked to stay off used to skip the step, so the first request after 10 s of
    # rest was charged for 10 s and refused (the per-board and batch runs then differed, too).
    backend = _two_boards()
    for k in range(1, 200):
        assert not backend.exchange("a", {"a.w": 0.0}, k * 0.05).events
    events = backend.exchange("a", {"a.w": 0.3}, 10.0).events + backend.exchange("a", {"a.w": 0.3}, 10.05).events
    assert not [e for e in events if e.kind == "board"]
    assert backend.sculpture.board_limits.bank.driven[0] > 0
