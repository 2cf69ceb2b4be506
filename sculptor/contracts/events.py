"""Events: what happened at a board or in a run, for the recorder (docs/contracts.md "Backend")."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class Event:
    """Something that happened at a board or in the run, for the recorder.

    Attributes
    ----------
    time : float
        Run time in seconds at which the event was observed.
    kind : str
        Short machine-readable kind: ``"fault"``, ``"reconnect"``, ``"stale"``,
        ``"overrun"``, ``"switch"``, ``"trigger"`` ...
    source : str
        Board, node or channel the event concerns.
    detail : dict
        JSON-able details (counts, messages, old and new engine ...).
    """

    time: float
    kind: str
    source: str
    detail: dict[str, Any] = field(default_factory=dict)
