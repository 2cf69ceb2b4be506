"""Responsiveness and variety of a logged run: what the thesis' user study tied to visitors' interest.

The study (thesis abstract, 5.4) found interest correlated with activation
and responsiveness, and prescribed behaviour suspected of repetition in the
long run. Two measures compare engines on those terms (docs/cbla.md "Reflex"):

- **latency**: from a visitor or object entering an IR sensor's cone (a
  ``cone`` event with ``entered`` true, which the simulator records) to the
  first output change of a node that reads that sensor (as a CBLA input or
  in a prescribed rule), within :data:`MAX_WAIT` seconds and before the cone
  is left; entries with no change by then are counted as unanswered;
- **variety**: the Shannon entropy (bits) of a node's actions (the output
  levels of its tick rows, in :data:`BINS` equal bins of 0..1) in each
  :data:`WINDOW` s window holding at least two of them, averaged over windows
  and nodes; and the **repetition rate**, the share of actions in the same
  bin as the node's previous action.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from sculptor.record.graphinfo import channel_readers
from sculptor.record.reader import LogReader

MAX_WAIT = 30.0
"""Seconds after a cone entry by which an output change still counts as the answer."""
WINDOW = 10.0
"""Seconds per window of the action entropy."""
BINS = 10
"""Equal bins of the output level 0..1 an action is counted in."""


@dataclass
class Latency:
    """Response latency over the cone entries of a window (seconds)."""

    entries: int
    answered: int
    median: float | None
    p95: float | None
    latencies: list[float]


@dataclass
class Variety:
    """Action entropy per window (bits, of at most log2(BINS)) and repetition rate (0..1)."""

    entropy: float | None
    windows: int
    repetition: float | None
    actions: int


def latency(log: LogReader, session: int, start: float, end: float, max_wait: float = MAX_WAIT) -> Latency:
    """Latency of every cone entry in [start, end) of ``session``."""
    s = log.session(session)
    readers = channel_readers(s.graph)
    ids = {name: nid for name, (nid, _) in log.nodes().items()}
    node_ids, times, outputs = _by_time(*log.outputs(session, start - max_wait, end + max_wait))
    events = log.query("SELECT time, source, data FROM events WHERE session = ? AND kind = 'cone' AND time < ? "
                       "ORDER BY time", (session, end))
    left: dict[str, list[float]] = {}
    for t, source, data in events:
        if not json.loads(data).get("entered"):
            left.setdefault(source, []).append(t)
    found = []
    entries = 0
    for t, source, data in events:
        if t < start or not json.loads(data).get("entered"):
            continue
        entries += 1
        leave = min([x for x in left.get(source, ()) if x > t], default=np.inf)
        nodes = [ids[n] for n in readers.get(source, ()) if n in ids]
        answer = min((_first_change(times[node_ids == n], outputs[node_ids == n], t) for n in nodes), default=np.inf)
        if answer - t <= max_wait and answer <= leave:
            found.append(float(answer - t))
    if not found:
        return Latency(entries, 0, None, None, [])
    return Latency(entries, len(found), float(np.median(found)), float(np.percentile(found, 95)), found)


def _by_time(node_ids: np.ndarray, times: np.ndarray, outputs: np.ndarray) -> tuple[np.ndarray, ...]:
    order = np.argsort(times, kind="stable")
    return node_ids[order], times[order], outputs[order]


def _first_change(times: np.ndarray, outputs: np.ndarray, t: float) -> float:
    """Time of the first output decided at or after ``t`` that differs from the one in force before (inf: none).

    A decision goes out with the next exchange, one I/O cycle later, whichever engine made it."""
    before = np.flatnonzero(times < t)
    level = outputs[before[-1]] if before.size else 0.0
    after = np.flatnonzero((times >= t) & (outputs != level))
    return float(times[after[0]]) if after.size else np.inf


def variety(log: LogReader, session: int, start: float, end: float, window: float = WINDOW,
            bins: int = BINS) -> Variety:
    """Action entropy over ``window`` s windows and repetition rate of every node's actions in [start, end)."""
    node_ids, times, outputs = _by_time(*log.outputs(session, start, end))
    binned = np.minimum((outputs * bins).astype(np.int64), bins - 1)
    entropies, repeats, actions = [], 0, 0
    for n in np.unique(node_ids):
        mine = node_ids == n
        b, w = binned[mine], ((times[mine] - start) // window).astype(np.int64)
        repeats += int(np.count_nonzero(b[1:] == b[:-1]))
        actions += max(len(b) - 1, 0)
        for k in np.unique(w):
            counts = np.bincount(b[w == k], minlength=bins)
            if counts.sum() >= 2:
                p = counts[counts > 0] / counts.sum()
                entropies.append(float(-(p * np.log2(p)).sum()))
    return Variety(float(np.mean(entropies)) if entropies else None, len(entropies),
                   repeats / actions if actions else None, actions)
