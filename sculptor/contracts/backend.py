"""The boundary between the runtime and a sculpture, simulated or real (docs/contracts.md "Backend").

One :meth:`Backend.exchange` per board per I/O cycle carries all of that
board's outputs and returns all of its inputs: the thesis' Messenger idea
(one batched packet per Teensy per cycle) kept as the only way the runtime
talks to hardware, so a simulated and a real sculpture are interchangeable.
A backend whose boards all answer at one instant (the sim) may also offer
:meth:`BatchBackend.batch_exchange`, every board in one call of array in,
array out; the runtime uses it when present and ``exchange`` otherwise.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from sculptor.contracts.events import Event

if TYPE_CHECKING:  # the runtime graph is the compiler's output; only typed here
    import numpy as np

    from sculptor.graph import Graph


@dataclass
class BoardReading:
    """All inputs of one board after one exchange.

    Attributes
    ----------
    values : dict[str, float]
        Input channel name -> raw reading in the device's declared units.
    stale : bool
        True when the board is unreachable; ``values`` are then the last known.
    events : list[Event]
        Faults, reconnects ... observed during this exchange.
    """

    values: dict[str, float]
    stale: bool = False
    events: list[Event] = field(default_factory=list)


@runtime_checkable
class Backend(Protocol):
    """What the runtime needs from a sculpture (see docs/contracts.md)."""

    def start(self, graph: "Graph", seed: int) -> None:
        """Prepare every board of ``graph``; ``seed`` makes a simulation reproducible."""

    def exchange(self, board: str, outputs: Mapping[str, float], t: float) -> BoardReading:
        """Write all of ``board``'s outputs (levels 0..1) and read all its inputs at time ``t``."""

    def safe_state(self) -> None:
        """Set every output of every board to its safe state."""

    def close(self) -> None:
        """Release ports, files and threads; called once at the end of a run."""


@dataclass
class BatchReading:
    """All inputs of every board after one batched exchange.

    Attributes
    ----------
    values : numpy.ndarray
        Raw readings in the order of the ``inputs`` given to
        :meth:`BatchBackend.batch_exchange` (not to be kept: the backend may
        reuse the array).
    stale : frozenset[str]
        Boards that are unreachable; their values are the last known.
    events : list[Event]
        Faults, reconnects ... of every board, boards in order.
    """

    values: "np.ndarray"
    stale: frozenset[str] = frozenset()
    events: list[Event] = field(default_factory=list)


BatchExchange = Callable[["np.ndarray", float], BatchReading]
"""``exchange(levels, t)``: ``levels`` (0..1, in ``outputs`` order) go out, every input comes back."""


@runtime_checkable
class BatchBackend(Protocol):
    """Optional: every board exchanged in one call (same semantics as one ``exchange`` per board at ``t``)."""

    def batch_exchange(self, outputs: Sequence[str], inputs: Sequence[str]) -> BatchExchange:
        """After :meth:`Backend.start`: an exchange of these output and input channels of every board.

        Raises ValueError naming a channel the backend does not have.
        """
