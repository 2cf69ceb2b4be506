"""What one CBLA tick decided: :class:`TickResult`, and its scalars packed for recorders.

Apart from the engine so that the runtime's tick blocks (sculptor.runtime.records)
can read the packed layout without importing the engine and its models.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

#: A tick's scalars packed for recorders (:attr:`TickResult.row`, docs/contracts.md "Tick records"), float64
#: in the machine's byte order: error (NaN: None), region, regions, action_value, best_action (its first
#: component, in action units), epsilon, explored, relative_action_value, m_max, idle, prediction length.
RESULT_ROW = struct.Struct("=11d")


@dataclass(slots=True)
class TickResult:
    """What one tick decided, for the runtime, the recorder and viewers."""

    action: np.ndarray              # M(t+1), the action to perform now
    prediction: np.ndarray          # S'(t+2), predicted sensors after that action
    error: float | None             # RMS error of the previous prediction; None if nothing was learnt
    region: int                     # id of the region M(t+1) falls in (the next exemplar's region)
    regions: int                    # number of leaf regions
    action_value: float             # q of the chosen action's region
    best_action: np.ndarray         # the candidate with the highest action value
    epsilon: float                  # exploration probability used (eq. 3.1)
    explored: bool                  # True when a random candidate was taken
    relative_action_value: float    # eq. 3.9 of the latest knowledge-gain estimate
    m_max: float                    # output cap (eq. 3.6); 1.0 unless activation is "sigmoid"
    idle: bool                      # True while in threshold Idle Mode
    error_region: int | None = None  # id of the region whose prediction `error` scores (None with error)
    row: bytes = b""                # the fields above as RESULT_ROW, packed while they were at hand;
    #                                 b"" when built outside the engine (a recorder then packs them itself)
