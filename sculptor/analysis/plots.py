"""The thesis' figures from a log (Fig. 5.1-5.4, 5.6-5.8), drawn with matplotlib's Agg canvas.

Each function draws one panel into the axes it is given; :func:`figure`
builds the Figure on its own Agg canvas (never pyplot's global state), one
panel per node for the per-node kinds, and :func:`plot` saves it.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from sculptor.analysis.activation import analyze
from sculptor.analysis.errors import AnalysisError
from sculptor.analysis.series import learning_node, node_series, trigger_times
from sculptor.record.reader import LogReader

_PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")


def region_colour(region: int) -> str:
    """The colour of a region id, the same in every figure (as the thesis keys 5.3/5.4 to 5.1)."""
    return _PALETTE[int(region) % len(_PALETTE)]


def exemplars(ax: Axes, log: LogReader, session: int, node: str | None) -> None:
    """Fig. 5.1: the exemplars of the node's latest snapshot, coloured by region, with each region's model.

    x is the first action M(t), y the first sensor's S(t+1); a region's model
    is drawn as its prediction along M with S(t) held at the region's mean.
    """
    from sculptor.cbla import CBLAEngine

    node = learning_node(log, session, node)
    snap = log.latest_snapshots(session).get(node)
    if snap is None:
        raise AnalysisError(f"session {session} has no snapshot of node {node}; exemplars come from engine snapshots")
    try:
        engine = CBLAEngine.from_state(snap.meta, snap.arrays)
    except (ValueError, KeyError) as exc:
        raise AnalysisError(f"the snapshot of node {node} cannot be loaded by this sculptor ({exc})") from None
    ns = engine.n_sensors
    ax.set_title(f"{node}: exemplars and prediction models by region (snapshot at t = {snap.time:g} s)")
    for r in engine.regions():
        if not len(r.sm):
            continue
        colour = region_colour(r.id)
        m, y = r.sm[:, ns], r.s_next[:, 0]
        ax.scatter(m, y, s=8, color=colour, label=f"region {r.id} ({len(m)})")
        grid = np.linspace(m.min(), m.max(), 20)
        if np.any(r.coef) or np.any(r.intercept):
            s_mean = r.sm[:, :ns].mean(axis=0)
            others = r.sm[:, ns + 1:].mean(axis=0)
            line = r.coef[0, :ns] @ s_mean + r.coef[0, ns] * grid + r.coef[0, ns + 1:] @ others + r.intercept[0]
        else:  # a refit model (lasso) exposes no coefficients: show the exemplars' least-squares line
            slope, icpt = np.polyfit(m, y, 1) if np.ptp(m) > 0 else (0.0, y.mean())
            line = slope * grid + icpt
        ax.plot(grid, line, color="black", linewidth=1.5)
    ax.set_xlabel("action M(t)" if engine.n_actions == 1 else "first action M(t)")
    ax.set_ylabel("sensor S(t+1)" if ns == 1 else "first sensor S(t+1)")
    _legend(ax, "best")


def actions(ax: Axes, log: LogReader, session: int, node: str | None) -> None:
    """Fig. 5.2: the action taken and the best action vs time."""
    node = learning_node(log, session, node)
    d = node_series(log, session, node, ("time", "output", "best_action"))
    ax.set_title(f"{node}: action and best action vs time")
    ax.scatter(d["time"], d["best_action"], s=6, color="#1f77b4", label="best action")
    ax.scatter(d["time"], d["output"], s=6, color="#ff7f0e", label="action taken")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("output M(t)")
    _legend(ax, "upper right")


def errors(ax: Axes, log: LogReader, session: int, node: str | None, window: int = 10) -> None:
    """Fig. 5.3: mean prediction error per region vs time (running mean of ``window`` ticks in the region)."""
    node = learning_node(log, session, node)
    d = node_series(log, session, node, ("time", "error", "region"))
    # A row's error scores the prediction of the node's previous tick, made in that tick's region.
    d["region"] = np.concatenate([[np.nan], d["region"][:-1]])
    ax.set_title(f"{node}: mean prediction error per region (running mean of {window} ticks)")
    for region, t, v in _by_region(d, "error"):
        ax.plot(t, _trailing_mean(v, window), color=region_colour(region), marker=".", markersize=3,
                label=f"region {region}")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("mean error")
    _legend(ax, "upper right")


def action_values(ax: Axes, log: LogReader, session: int, node: str | None) -> None:
    """Fig. 5.4 / 5.6: action value per region vs time, idle ticks marked below."""
    node = learning_node(log, session, node)
    d = node_series(log, session, node, ("time", "action_value", "region", "idle"))
    ax.set_title(f"{node}: action value per region vs time (dots below: idle)")
    for region, t, v in _by_region(d, "action_value"):
        ax.plot(t, v, color=region_colour(region), linewidth=1, label=f"region {region}")
    idle = d["idle"] == 1
    if idle.any():
        finite = d["action_value"][np.isfinite(d["action_value"])]
        lo = finite.min() if len(finite) else 0.0
        span = (np.ptp(finite) if len(finite) else 0.0) or 1.0
        ax.scatter(d["time"][idle], np.full(idle.sum(), lo - 0.08 * span), s=6, color="#1f77b4", marker="o",
                   label="idle")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("action value")
    _legend(ax, "upper right")


def activation(ax: Axes, log: LogReader, session: int, node: str | None, width: float = 1.0) -> None:
    """Fig. 5.7 / 5.8: total and per-cluster activation (eq. 5.1, 5.3) vs time, triggers marked."""
    report = analyze(log.path, session=session, width=width)
    ax.set_title(f"session {session}: total and cluster activation ({width:g} s bins)")
    for name, series in report.series.items():
        if name == "total":
            continue
        ax.plot(report.times, series, linewidth=1, label=f"cluster {name}")
    ax.plot(report.times, report.series["total"], color="black", linewidth=2, label="total")
    for i, t in enumerate(trigger_times(log, session, report.start, report.end)):
        ax.axvline(t, color="red", linestyle="--", linewidth=1, label="trigger" if i == 0 else None)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("activation (mean output level)")
    ax.set_ylim(bottom=0)
    _legend(ax, "upper right")


def _legend(ax: Axes, loc: str) -> None:
    """A legend, or a note that the panel has nothing to show (a prescribed node has no learner data)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc=loc, fontsize=8)
    else:
        ax.text(0.5, 0.5, "no data for this panel", transform=ax.transAxes, ha="center", va="center", color="gray")


def _trailing_mean(v: np.ndarray, window: int) -> np.ndarray:
    """Mean of the last ``window`` values at each point (fewer at the start)."""
    c = np.concatenate([[0.0], np.cumsum(v)])
    i = np.arange(1, len(v) + 1)
    lo = np.maximum(i - window, 0)
    return (c[i] - c[lo]) / (i - lo)


def _by_region(d: dict[str, np.ndarray], field: str):
    keep = np.isfinite(d["region"]) & np.isfinite(d[field])
    for region in np.unique(d["region"][keep]).astype(int):
        sel = keep & (d["region"] == region)
        yield region, d["time"][sel], d[field][sel]


#: Plot kinds for ``sculptor plot --kind``; all but ``activation`` draw one panel per node.
KINDS: dict[str, Callable[..., None]] = {
    "exemplars": exemplars, "action": actions, "error": errors, "action-value": action_values,
    "activation": activation,
}


def figure(log: LogReader, kind: str, session: int, nodes: Sequence[str] = ()) -> Figure:
    """Figure ``kind`` of a session: one panel, or one per node stacked (as the thesis' Fig. 5.6 a-d)."""
    if kind not in KINDS:
        raise AnalysisError(f"unknown plot kind {kind!r}; choose one of {', '.join(KINDS)}")
    panels = [None] if kind == "activation" or not nodes else list(nodes)
    fig = Figure(figsize=(8, 1.2 + 3.3 * len(panels)), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(panels), 1, squeeze=False, sharex=kind != "exemplars")[:, 0]
    for ax, node in zip(axes, panels):
        KINDS[kind](ax, log, session, node)
    if kind != "exemplars":
        for ax in axes[:-1]:
            ax.set_xlabel("")  # the panels share the time axis, labelled once at the bottom
    return fig


#: Image formats ``plot`` writes, by the output's extension (PNG without one): raster for a look,
#: vector for a paper.
FORMATS = ("png", "svg", "pdf")


def plot(path: str | os.PathLike, kind: str, out: str | os.PathLike, *, session: int | None = None,
         nodes: Sequence[str] = ()) -> Figure:
    """Draw figure ``kind`` of a session (the newest by default) and save it at ``out``, as the
    :data:`FORMATS` its extension names."""
    fmt = image_format(out)
    with LogReader(path, integrity=False) as log:
        fig = figure(log, kind, log.session(session).id, nodes)
    fig.savefig(out, format=fmt)
    return fig


def image_format(out: str | os.PathLike) -> str:
    """The format an output's extension asks for; refused before anything is drawn if ``plot`` cannot write it."""
    suffix = os.path.splitext(os.fspath(out))[1].lower().lstrip(".")
    if not suffix:
        return "png"
    if suffix not in FORMATS:
        names = [f".{f}" for f in FORMATS]
        raise AnalysisError(f"{out}: cannot draw a .{suffix} file; name the output {', '.join(names[:-1])} or {names[-1]}")
    return suffix
