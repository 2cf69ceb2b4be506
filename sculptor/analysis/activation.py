"""One activation report for a window of a logged session (thesis 5.3-5.4 analyses)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from sculptor.analysis import metrics
from sculptor.analysis.behaviour import Latency, Variety, latency, variety
from sculptor.analysis.binning import LOOKBACK, Binned, binned_levels, session_span
from sculptor.analysis.errors import AnalysisError
from sculptor.analysis.ratings import Sample
from sculptor.record.graphinfo import node_positions
from sculptor.record.reader import LogReader

#: Seconds of float rounding forgiven when a time is checked against a session's span.
_EPS = 1e-6


@dataclass
class SampleResult:
    """Sample metrics at one sample point (eq. 5.5-5.8); proximal ones when a visitor position is known."""

    time: float
    average: float
    peak: float
    proximal_average: float | None = None
    proximal_peak: float | None = None
    rating: float | None = None


@dataclass
class Report:
    """Activation of one session over one window.

    ``total`` is eq. 5.2 and ``clusters`` eq. 5.4 over the window; ``series``
    holds the per-bin :math:`a_t` and :math:`a_{ct}` (eq. 5.1, 5.3).
    """

    session: int
    start: float
    end: float
    width: float
    nodes: int
    total: float
    clusters: dict[str, float]
    times: np.ndarray
    series: dict[str, np.ndarray]
    samples: list[SampleResult] = field(default_factory=list)
    correlation: dict[str, dict[str, float]] = field(default_factory=dict)
    latency: Latency | None = None
    variety: Variety | None = None

    def to_dict(self) -> dict:
        """Plain JSON-able form (NaN as None)."""
        return {
            "session": self.session, "from": self.start, "to": self.end, "bin": self.width, "nodes": self.nodes,
            "total": _num(self.total), "clusters": {k: _num(v) for k, v in self.clusters.items()},
            "samples": [{k: _num(v) for k, v in vars(s).items()} for s in self.samples],
            "correlation": {k: {m: _num(x) for m, x in v.items()} for k, v in self.correlation.items()},
            "latency": None if self.latency is None else vars(self.latency),
            "variety": None if self.variety is None else vars(self.variety),
        }


def analyze(path: str | os.PathLike, *, session: int | None = None, start: float | None = None,
            end: float | None = None, width: float = 1.0, select: str | None = None,
            samples: Sequence[Sample] = (), visitor: Sequence[float] | None = None,
            positions: Mapping[str, Sequence[float]] | None = None) -> Report:
    """Compute the activation metrics of a session between ``start`` and ``end`` (run seconds), with its
    response latency and variety (:mod:`sculptor.analysis.behaviour`).

    Parameters
    ----------
    session : int, optional
        Session id; the newest when None.
    start, end : float, optional
        Window; the whole session by default. ``total`` and ``clusters``
        average the bins that start in [start, end) (eq. 5.2, 5.4). A window
        reaching outside :func:`session_span` is refused, not clipped.
    width : float
        Bin width in seconds (the thesis' time step, 1 s).
    select : str, optional
        Glob over node names to restrict the metrics to (e.g. a device type).
    samples : sequence of Sample
        Sample points for eq. 5.5-5.8; with ratings, Pearson's r of each metric.
    visitor : sequence of float, optional
        Visitor position for the proximal metrics of samples without their own.
    positions : mapping, optional
        Node positions; by default those in the session's graph.
    """
    with LogReader(path) as log:  # checked whole: analyze, plot and export refuse the same damaged logs
        s = log.session(session)
        span = session_span(log, s.id, width)
        lo = span[0] if start is None else start
        hi = span[1] if end is None else end
        if hi <= lo:
            raise AnalysisError(f"the window {lo:g}..{hi:g} s is empty; give --to after --from")
        _check_window(s.id, lo, hi, span)
        window = _levels(log, s.id, lo, hi, width, select)
        report = _window_report(s.id, lo, hi, window)
        report.latency = latency(log, s.id, lo, hi)
        report.variety = variety(log, s.id, lo, hi)
        if samples:
            for x in samples:
                _check_sample(s.id, x, span, width)
            pos = dict(node_positions(s.graph)) if positions is None else dict(positions)
            t_lo = min(x.time for x in samples) - metrics.SAMPLE_SPAN * width - width
            t_hi = max(x.time for x in samples) + width
            around = _levels(log, s.id, max(span[0], t_lo), t_hi, width, select)
            report.samples = [_sample(around, x, visitor, pos) for x in samples]
            report.correlation = _correlations(report.samples)
    return report


def _check_window(session: int, lo: float, hi: float, span: tuple[float, float]) -> None:
    """Refuse a window reaching outside the session (documented in docs/data.md: refused, never clipped)."""
    inside = f"session {session} ({span[0]:g}..{span[1]:g} s)"
    if lo >= span[1] or hi <= span[0]:
        raise AnalysisError(f"the window {lo:g}..{hi:g} s is outside {inside}; "
                            "choose a --trigger or --from/--to inside it")
    if lo < span[0] - _EPS:
        raise AnalysisError(f"the window {lo:g}..{hi:g} s starts before {inside}; start it at {span[0]:g} s or later")
    if hi > span[1] + _EPS:
        raise AnalysisError(f"the window {lo:g}..{hi:g} s runs past the end of {inside}; end it by {span[1]:g} s "
                            "(an earlier --trigger, a shorter --window or an earlier --to)")


def _check_sample(session: int, sample: Sample, span: tuple[float, float], width: float) -> None:
    """Refuse a sample point outside the session or without its 30 intervals before it inside."""
    where = f"{sample.origin}: " if sample.origin else ""
    if not span[0] - _EPS <= sample.time < span[1]:
        raise AnalysisError(f"{where}the sample at {sample.time:g} s is outside session {session} "
                            f"({span[0]:g}..{span[1]:g} s); choose a sample time inside it")
    earliest = span[0] + metrics.SAMPLE_SPAN * width
    if math.floor(sample.time / width + 1e-9) * width < earliest - _EPS:
        raise AnalysisError(f"{where}the sample at {sample.time:g} s needs the {metrics.SAMPLE_SPAN} intervals "
                            f"before it inside session {session}; choose a sample time of {earliest:g} s or later")


def _levels(log: LogReader, session: int, lo: float, hi: float, width: float, select: str | None) -> Binned:
    b = binned_levels(log, session, lo, hi, width, select)
    if not b.nodes:
        if select:
            raise AnalysisError(f"session {session} has no nodes matching {select!r}; check --nodes")
        raise AnalysisError(f"no node of session {session} has a level in {lo:g}..{hi:g} s or the "
                            f"{LOOKBACK:g} s before; choose another window")
    return b


def _window_report(session: int, lo: float, hi: float, b: Binned) -> Report:
    a_t = metrics.total_activation(b.levels)
    per_cluster = metrics.cluster_activation(b.levels, b.clusters)
    return Report(session, lo, hi, b.width, len(b.nodes), metrics.window_average(a_t),
                  {c: metrics.window_average(v) for c, v in sorted(per_cluster.items())},
                  b.times(), {"total": a_t, **dict(sorted(per_cluster.items()))})


def _sample(b: Binned, sample: Sample, visitor: Sequence[float] | None, positions: dict) -> SampleResult:
    window = metrics.sample_window(b.levels, b.index(sample.time))  # inside: _check_sample ran
    result = SampleResult(sample.time, metrics.sample_average(window), metrics.sample_peak(window), rating=sample.rating)
    where = sample.visitor or visitor
    if where is not None:
        missing = [n for n in b.nodes if n not in positions]
        if missing:
            raise AnalysisError(f"no position for node {missing[0]} (and {len(missing) - 1} more); the proximal metrics "
                                "need node positions in the graph (a 'position' on the node or its devices)")
        pts = _floor_plane(np.array([positions[n] for n in b.nodes], dtype=float), len(where),
                           sample.origin if sample.visitor else "--visitor")
        try:
            w = metrics.inverse_distances(pts, where)
        except ValueError as exc:
            raise AnalysisError(str(exc)) from None
        result.proximal_average = metrics.sample_average(window, w)
        result.proximal_peak = metrics.sample_peak(window, w)
    return result


def _floor_plane(pts: np.ndarray, dims: int, origin: str | None) -> np.ndarray:
    """Node positions comparable with a visitor position of ``dims`` coordinates.

    A visitor on the floor (x, y) is measured against the nodes' x, y: the
    distance in the floor plane (the user study marked visitors on a 2-D floor grid).
    """
    if dims == 2 and pts.shape[1] == 3:
        return pts[:, :2]
    if dims != pts.shape[1]:
        where = f"{origin}: " if origin else ""
        raise AnalysisError(f"{where}the visitor position has {dims} coordinates but the node positions have "
                            f"{pts.shape[1]}; give the visitor as x,y")
    return pts


def _correlations(samples: list[SampleResult]) -> dict[str, dict[str, float]]:
    rated = [s for s in samples if s.rating is not None]
    if not rated:
        return {}
    out = {}
    for name in ("average", "peak", "proximal_average", "proximal_peak"):
        values = [getattr(s, name) for s in rated]
        if all(v is not None for v in values):
            r, p = metrics.pearson(values, [s.rating for s in rated])
            out[name] = {"r": r, "p": p, "n": len(rated)}
    return out


def _num(v):
    if isinstance(v, (float, np.floating)):
        return None if np.isnan(v) else float(v)
    return v
