"""The runtime: scheduler, clocks, channels, engine switching (docs/runtime.md).

    from sculptor.runtime import simulate, Runtime, VirtualClock, WallClock

The contracts a runtime user meets (Backend, Event, Sink, TickBlock,
TickRecord, Switch) are re-exported from their home, sculptor.contracts.
"""

from sculptor.contracts.backend import Backend, BatchBackend, BatchReading, BoardReading
from sculptor.contracts.blocks import TickBlock
from sculptor.contracts.events import Event
from sculptor.contracts.sink import Sink
from sculptor.contracts.switching import Switch, SwitchError
from sculptor.contracts.ticks import TickRecord
from sculptor.runtime.clock import VirtualClock, WallClock
from sculptor.runtime.plan import PlanError
from sculptor.runtime.records import ListSink, TraceHash
from sculptor.runtime.runtime import Runtime
from sculptor.runtime.simulate import Progress, RunSummary, SpeedError, parse_speed, simulate

__all__ = [
    "Backend", "BatchBackend", "BatchReading", "BoardReading", "Event", "ListSink", "PlanError", "Progress", "RunSummary", "Runtime",
    "Sink", "SpeedError", "Switch", "SwitchError", "TickBlock", "TickRecord", "TraceHash", "VirtualClock", "WallClock",
    "parse_speed", "simulate",
]
