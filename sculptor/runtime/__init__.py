"""The runtime: scheduler, clocks, channels, engine switching (docs/runtime.md).

    from sculptor.runtime import simulate, Runtime, VirtualClock, WallClock
"""

from sculptor.runtime.backend import Backend, BatchBackend, BatchReading, BoardReading, Event
from sculptor.runtime.clock import VirtualClock, WallClock
from sculptor.runtime.plan import PlanError
from sculptor.runtime.records import ListSink, Sink, TickBlock, TickRecord, TraceHash
from sculptor.runtime.runtime import Runtime
from sculptor.runtime.simulate import Progress, RunSummary, SpeedError, parse_speed, simulate
from sculptor.runtime.switching import Switch, SwitchError

__all__ = [
    "Backend", "BatchBackend", "BatchReading", "BoardReading", "Event", "ListSink", "PlanError", "Progress", "RunSummary", "Runtime",
    "Sink", "SpeedError", "Switch", "SwitchError", "TickBlock", "TickRecord", "TraceHash", "VirtualClock", "WallClock",
    "parse_speed", "simulate",
]
