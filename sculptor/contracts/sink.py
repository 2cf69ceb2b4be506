"""The sink: where a run's tick blocks and events go (the recorder implements it)."""

from __future__ import annotations

from typing import Protocol

from sculptor.contracts.blocks import TickBlock
from sculptor.contracts.events import Event


class Sink(Protocol):
    """Where tick blocks and events go (the recorder implements this)."""

    def ticks(self, block: TickBlock) -> None:
        """Take one rate-group tick (the sink may keep the block: nothing in it changes later)."""

    def event(self, event: Event) -> None:
        """Take one event (switch, trigger, fault, overrun ...)."""

    def close(self) -> None:
        """Flush and release; called once at the end of the run, also on Ctrl-C."""
