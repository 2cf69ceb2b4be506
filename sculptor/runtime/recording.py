"""Where a run is recorded: a new log, a session appended to one, or a session resumed from one.

The one place `sculptor simulate` and `sculptor run` open their recorder, so
both write the same session row, create folders only for the default log,
and check a ``--resume`` log against the sculpture before writing to it.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import platformdirs

from sculptor.graph import Graph
from sculptor.record.errors import LogFileError
from sculptor.record.reader import LogReader
from sculptor.record.recorder import Recorder
from sculptor.record.session import SessionInfo
from sculptor.record.snapshots import Snapshot, no_state
from sculptor.runtime.nodes import Learner


@dataclass
class Recording:
    """An open recorder and what ``--resume`` restored from its log.

    Attributes
    ----------
    recorder : Recorder
        Writing the new session.
    learners : dict
        Node name -> CBLA engine restored from its newest snapshot.
    fresh : list of str
        CBLA nodes of the sculpture with no snapshot in the log: they start with a new engine.
    stray : list of str
        Nodes with a snapshot that the sculpture lacks: their engines are not used.
    """

    recorder: Recorder
    learners: dict[str, Learner] = field(default_factory=dict)
    fresh: list[str] = field(default_factory=list)
    stray: list[str] = field(default_factory=list)


def default_log(sculpt: Path) -> Path:
    """Where a run is recorded when no log is named: the user's data folder, one file per run."""
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    return platformdirs.user_data_path("sculptor") / "runs" / f"{sculpt.stem}-{stamp}.sqlite"


def session_info(sculpt: Path, graph: Graph, *, seed: int, backend: str, scenario: str | None = None) -> SessionInfo:
    """The session row of a run of ``graph`` compiled from ``sculpt``.

    ``links`` and ``profile`` are the ones the graph was compiled with, so a
    run on the sculpture's defaults still says which link set it used.
    """
    return SessionInfo(source=sculpt.read_text(encoding="utf-8"), graph=graph, seed=seed, scenario=scenario,
                       links=graph.link_set, profile=graph.profile, backend=backend)


def open_recording(sculpt: Path, graph: Graph, *, seed: int, backend: str, scenario: str | None = None,
                   log: Path | None = None, resume: Path | None = None) -> Recording:
    """Open the recorder of a run: resume from ``resume``, else record into ``log`` (default: :func:`default_log`).

    Only the default log's folders are created; a named log in a missing
    folder is refused by the recorder.

    Raises
    ------
    LogFileError
        The log cannot be used; a ``resume`` log that holds no engine of any
        node of ``graph`` is refused before anything is written to it.
    """
    info = session_info(sculpt, graph, seed=seed, backend=backend, scenario=scenario)
    if resume is not None:
        return _resume(info, graph, resume)
    if log is None:
        log = default_log(sculpt)
        log.parent.mkdir(parents=True, exist_ok=True)
    return Recording(Recorder.create(log, info))


def _resume(info: SessionInfo, graph: Graph, path: Path) -> Recording:
    with LogReader(path, integrity=False, appending=True) as log:  # the recorder checks the whole file before appending
        snapshots = log.latest_snapshots()
    names = {n.name for n in graph.nodes}
    matched = {name: snap for name, snap in snapshots.items() if name in names}
    if not snapshots:
        raise no_state(path)
    if not matched:
        raise LogFileError(path, f"holds engine snapshots of {_some(sorted(snapshots))} but of no node of "
                                 f"sculpture {graph.sculpture!r}",
                           "Resume from a log of this sculpture, or record a new one with --log.")
    learners = {name: _engine(path, name, snap) for name, snap in matched.items()}
    recorder = Recorder.resume(path, info)
    return Recording(recorder, learners,
                     fresh=[n.name for n in graph.nodes if n.cbla is not None and n.name not in matched],
                     stray=sorted(set(snapshots) - names))


def _engine(path: os.PathLike, name: str, snap: Snapshot) -> Learner:
    from sculptor.cbla import CBLAEngine

    try:
        return CBLAEngine.from_state(snap.meta, snap.arrays)
    except ValueError as exc:
        raise LogFileError(path, f"holds a snapshot of node {name!r} this sculptor cannot load ({exc})",
                           "Resume with the sculptor version that wrote it, or record a new log with --log.") from None


def _some(names: list[str], shown: int = 3) -> str:
    """``a, b, c and 57 more nodes``: a long list of names kept to one line."""
    head = ", ".join(names[:shown])
    return head + (f" and {len(names) - shown} more nodes" if len(names) > shown else "")
