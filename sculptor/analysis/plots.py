"""The thesis' figures from a log (Fig. 5.1-5.4, 5.6-5.8), drawn with matplotlib's Agg canvas.

Each function draws one panel into the axes it is given; :func:`figure`
builds the Figure on its own Agg canvas (never pyplot's global state), one
panel per node for the per-node kinds, titles it with the sculpture's name
(the session secondary), marks the session's events on every panel, and
:func:`plot` saves it.

What keeps a figure readable (docs/data.md, "Figures"):

- at most :data:`MAX_KEYED` series of a panel get a colour and a legend
  entry, the rest are grey under one entry; a node's regions are keyed in
  the order of its latest snapshot, so Fig. 5.3/5.4 share Fig. 5.1's colours
  (as the thesis keys them), and the regions split or merged away before it
  are the grey ones;
- a region's line breaks where the node spent more than :data:`GAP_TICKS`
  ticks elsewhere (or not learning), instead of joining points hundreds of
  seconds apart;
- the y axis of the error and action-value panels fits the values after a
  node's first :data:`WARMUP` ticks, whose untrained spike would flatten the
  rest; the axis label says so when earlier points run off it;
- legends stand outside the data: the series' to the right of each panel,
  the events' once below the figure.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from typing import NamedTuple

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from sculptor.analysis.activation import analyze
from sculptor.analysis.errors import AnalysisError
from sculptor.analysis.series import (Mark, events, final_regions, latest_engine, learning_node, node_series,
                                      run_time)
from sculptor.record.graphinfo import sculpture_name
from sculptor.record.reader import LogReader, Session

#: Series of a panel that get their own colour and legend entry; a legend holds at most this many plus
#: one grey entry for the rest (and, on the action-value panel, the idle dots).
MAX_KEYED = 6
#: A series' line breaks where consecutive points are more than this many of the node's tick periods apart.
GAP_TICKS = 10
#: A node's first ticks, left out when the y axis is fitted: the untrained engine's spike.
WARMUP = 10

#: matplotlib's tab10 without its grey, which marks the series that are not keyed.
_PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf")
_GREY = "#b0b0b0"
#: Event styles: triggers are red spans, a switch a purple line dashed by the engine it starts; any other
#: kind (board, fault, overrun ...) is a short tick at the top edge, inside the axes' margin above the data.
_TRIGGER, _SWITCH = "#d62728", "#6a3d9a"
_SPANS = {"trigger": _TRIGGER, "visitor": "#1f78b4", "touch": "#ff7f00"}
"""What a scenario did, shaded over the time it lasted: an object before a sensor, a visitor's walk, a touch."""
_SWITCH_DASHES = {"prescribed": "--", "cbla": "-."}
_TICK_COLOURS = ("#444444", "#d95f02", "#1b9e77", "#e7298a", "#66a61e")
#: Axes fraction below the data kept free for the idle dots of the action-value panel.
_IDLE_STRIP = 0.08


def region_colours(regions: Sequence[int]) -> dict[int, str]:
    """Colours of the keyed regions: the first :data:`MAX_KEYED` of ``regions`` (a node's regions at its latest
    snapshot, in order), the same in every figure (as the thesis keys 5.3/5.4 to 5.1); any other region is grey."""
    return {int(r): colour for r, colour in zip(regions[:MAX_KEYED], _PALETTE)}


def exemplars(ax: Axes, log: LogReader, session: int, node: str | None) -> None:
    """Fig. 5.1: the exemplars of the node's latest snapshot, coloured by region, with each region's model.

    x is the first action M(t), y the first sensor's S(t+1); a region's model
    is drawn as its prediction along M with S(t) held at the region's mean.
    """
    node = learning_node(log, session, node)
    found = latest_engine(log, session, node)
    if found is None:
        raise AnalysisError(f"session {session} has no snapshot of node {node}; exemplars come from engine snapshots")
    engine, time = found
    ns = engine.n_sensors
    regions = engine.regions()
    colours = region_colours([r.id for r in regions])
    ax.set_title(f"{node} (snapshot at {time:g} s)", loc="left")
    for r in regions:
        if not len(r.sm):
            continue
        m, y = r.sm[:, ns], r.s_next[:, 0]
        keyed = r.id in colours
        ax.scatter(m, y, s=8, color=colours.get(r.id, _GREY), zorder=2 + keyed,
                   label=f"region {r.id} ({len(m)})" if keyed else "other regions")
        grid = np.linspace(m.min(), m.max(), 20)
        if np.any(r.coef) or np.any(r.intercept):
            s_mean = r.sm[:, :ns].mean(axis=0)
            others = r.sm[:, ns + 1:].mean(axis=0)
            line = r.coef[0, :ns] @ s_mean + r.coef[0, ns] * grid + r.coef[0, ns + 1:] @ others + r.intercept[0]
        else:  # a refit model (lasso) exposes no coefficients: show the exemplars' least-squares line
            slope, icpt = np.polyfit(m, y, 1) if np.ptp(m) > 0 else (0.0, y.mean())
            line = slope * grid + icpt
        ax.plot(grid, line, color="black", linewidth=1.5, zorder=4)
    ax.set_xlabel("action M(t)" if engine.n_actions == 1 else "first action M(t)")
    ax.set_ylabel("sensor S(t+1)" if ns == 1 else "first sensor S(t+1)")
    _legend(ax)


def actions(ax: Axes, log: LogReader, session: int, node: str | None) -> None:
    """Fig. 5.2: the action taken and the best action vs time.

    The taken action is a hollow ring and the best action a smaller dot drawn
    above it: where they agree (most ticks) both stay visible.
    """
    node = learning_node(log, session, node)
    d = node_series(log, session, node, ("time", "output", "best_action"))
    ax.set_title(node, loc="left")
    ax.scatter(d["time"], d["output"], s=22, facecolors="none", edgecolors="#ff7f0e", linewidths=0.8, zorder=2,
               label="action taken")
    ax.scatter(d["time"], d["best_action"], s=6, color="#1f77b4", linewidths=0, zorder=3, label="best action")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("output M(t)")
    _legend(ax)


def errors(ax: Axes, log: LogReader, session: int, node: str | None, window: int = 10) -> None:
    """Fig. 5.3: mean prediction error per region vs time (running mean of ``window`` ticks in the region)."""
    node = learning_node(log, session, node)
    d = node_series(log, session, node, ("time", "error", "region"))
    # A row's error scores the prediction of the node's previous tick, made in that tick's region.
    d["region"] = np.concatenate([[np.nan], d["region"][:-1]])
    ax.set_title(node, loc="left")
    for colour, label, z, t, v in _region_series(log, session, node, d, "error", lambda v: _trailing_mean(v, window)):
        ax.plot(t, v, color=colour, marker=".", markersize=3, linewidth=1.2, zorder=z,
                label=label)
    # a running mean carries the start's spike ``window`` ticks further
    _fit_y(ax, d["time"], f"mean error (running mean of {window} ticks)", warmup=WARMUP + window - 1)
    ax.set_xlabel("time (s)")
    _legend(ax)


def action_values(ax: Axes, log: LogReader, session: int, node: str | None) -> None:
    """Fig. 5.4 / 5.6: action value per region vs time, idle ticks marked below."""
    node = learning_node(log, session, node)
    d = node_series(log, session, node, ("time", "action_value", "region", "idle"))
    ax.set_title(node, loc="left")
    for colour, label, z, t, v in _region_series(log, session, node, d, "action_value"):
        ax.plot(t, v, color=colour, linewidth=1, zorder=z, label=label)
    _fit_y(ax, d["time"], "action value", strip=_IDLE_STRIP)
    idle = d["idle"] == 1
    if idle.any():  # in the strip below the data, whatever the y range
        ax.scatter(d["time"][idle], np.full(idle.sum(), _IDLE_STRIP / 2), transform=ax.get_xaxis_transform(), s=6,
                   color="#1f77b4", marker="o", label="idle")
    ax.set_xlabel("time (s)")
    _legend(ax)


def activation(ax: Axes, log: LogReader, session: int, node: str | None, width: float = 1.0) -> None:
    """Fig. 5.7 / 5.8: total and per-cluster activation (eq. 5.1, 5.3) vs time."""
    report = analyze(log.path, session=session, width=width)
    ax.set_title(f"{width:g} s bins", loc="left")
    clusters = [name for name in report.series if name != "total"]
    colours = dict(zip(clusters[:MAX_KEYED], _PALETTE))
    for name in clusters:
        keyed = name in colours
        ax.plot(report.times, report.series[name], color=colours.get(name, _GREY), linewidth=1, zorder=2 + keyed,
                label=f"cluster {name}" if keyed else "other clusters")
    ax.plot(report.times, report.series["total"], color="black", linewidth=2, zorder=4, label="total")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("activation (mean output level)")
    ax.set_ylim(bottom=0)
    _legend(ax)


def _region_series(log: LogReader, session: int, node: str, d: dict[str, np.ndarray], field: str,
                   values: Callable[[np.ndarray], np.ndarray] = np.asarray,
                   ) -> Iterator[tuple[str, str, int, np.ndarray, np.ndarray]]:
    """Colour, legend label, z-order and (time, ``values`` of the region's points of ``field``) of each region.

    Keyed regions are drawn above the grey ones. A NaN is put between two
    points more than :data:`GAP_TICKS` tick periods apart, where the node
    spent the time elsewhere or not learning, so the line breaks there.
    """
    final = final_regions(log, session, node)
    keep = np.isfinite(d["region"]) & np.isfinite(d[field])
    seen = np.unique(d["region"][keep]).astype(int)
    colours = region_colours(seen if final is None else final)
    other = "earlier regions" if final is not None and len(final) <= MAX_KEYED else "other regions"
    gap = GAP_TICKS * _period(d["time"])
    for region in seen:
        sel = keep & (d["region"] == region)
        t, v = d["time"][sel], values(d[field][sel])
        at = np.flatnonzero(np.diff(t) > gap) + 1
        keyed = region in colours
        yield (colours.get(region, _GREY), f"region {region}" if keyed else other, 2 + keyed,
               np.insert(t, at, np.nan), np.insert(v, at, np.nan))


def _period(times: np.ndarray) -> float:
    """A node's tick period: the median step between its ticks (infinite with fewer than two)."""
    steps = np.diff(times)
    step = float(np.median(steps)) if len(steps) else 0.0
    return step if step > 0 else np.inf


def _fit_y(ax: Axes, times: np.ndarray, label: str, warmup: int = WARMUP, strip: float = 0.0) -> None:
    """Fit the y axis to the panel's lines after the node's first ``warmup`` ticks, if its earlier points
    would stretch the range by more than a quarter; the label says so and counts those that run off.

    ``strip`` is the fraction of the axes below the data kept free (for marks drawn there).
    """
    drawn = [line.get_xydata() for line in ax.lines]
    xy = np.concatenate(drawn) if drawn else np.zeros((0, 2))
    xy = xy[np.isfinite(xy).all(axis=1)]
    if not len(xy):
        ax.set_ylabel(label)
        return
    warm = times[min(warmup, len(times) - 1)]
    later = xy[xy[:, 0] >= warm, 1]
    lo, hi = (later.min(), later.max()) if len(later) else (xy[:, 1].min(), xy[:, 1].max())
    if not (xy[:, 1] < lo - (hi - lo) / 4).any() and not (xy[:, 1] > hi + (hi - lo) / 4).any():
        lo, hi = xy[:, 1].min(), xy[:, 1].max()
    if hi == lo:
        lo, hi = lo - (abs(lo) or 1.0) / 10, hi + (abs(hi) or 1.0) / 10
    pad = 0.05
    total = (hi - lo) / (1 - strip - 2 * pad)
    bottom, top = lo - (strip + pad) * total, hi + pad * total
    ax.set_ylim(bottom, top)
    off = int(((xy[:, 1] < bottom) | (xy[:, 1] > top)).sum())
    if off:
        label += f"\n({off} points of the first {warmup} ticks off-scale)"
    ax.set_ylabel(label)


def _trailing_mean(v: np.ndarray, window: int) -> np.ndarray:
    """Mean of the last ``window`` values at each point (fewer at the start)."""
    c = np.concatenate([[0.0], np.cumsum(v)])
    i = np.arange(1, len(v) + 1)
    lo = np.maximum(i - window, 0)
    return (c[i] - c[lo]) / (i - lo)


def _legend(ax: Axes) -> None:
    """The panel's legend outside the data on the right, one entry per label (the grey series share one),
    the series drawn on top listed first; or a note that the panel has nothing to show (a prescribed node
    has no learner data)."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        ax.text(0.5, 0.5, "no data for this panel", transform=ax.transAxes, ha="center", va="center", color="gray")
        return
    entries = dict(sorted(zip(labels, handles), key=lambda e: -e[1].get_zorder()))
    ax.legend(entries.values(), entries.keys(), loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0,
              fontsize=8, frameon=False)


def mark_events(ax: Axes, marks: Sequence[Mark], node: str | None, end: float | None = None) -> dict[str, Artist]:
    """Draw the events on a time panel; returns one artist per legend label (for the figure's legend).

    What the scenario did (an object before a sensor, a visitor walking, a
    Fin touched) shades the time it lasted, or is a dashed line where it
    began when it lasts to the end; engine switches are dashed lines (a
    node's panel shows its own, the activation panel each distinct one); any
    other kind (board, fault, overrun ...) is a tick along the top edge.
    Nothing is drawn past ``end``, the run's last tick (a walk planned
    beyond it is cut there), and the panel reaches to it.
    """
    keys: dict[str, Artist] = {}
    ticks: dict[str, list[float]] = {}
    switches = set()
    for m in marks:
        if end is not None and m.time > end:
            continue
        if m.kind in _SPANS:
            until, colour = m.data.get("until"), _SPANS[m.kind]
            if end is not None and isinstance(until, (int, float)):
                until = min(until, end)
            label = {"trigger": f"trigger at {m.source}", "visitor": f"{m.source} walks",
                     "touch": f"{m.source} touched"}[m.kind] if m.source else m.kind
            if isinstance(until, (int, float)) and until > m.time:
                keys[label] = ax.axvspan(m.time, until, color=colour, alpha=0.15, linewidth=0, zorder=0)
            else:
                # over the data: a response that starts at the mark would hide it
                keys[label] = ax.axvline(m.time, color=colour, linestyle="--", linewidth=1.5, zorder=4.5)
        elif m.kind == "switch":
            engine = m.data.get("engine", "?")
            if (node is None or m.source == node) and (m.time, engine) not in switches:
                switches.add((m.time, engine))
                keys[f"switch to {engine}"] = ax.axvline(m.time, color=_SWITCH, linewidth=1.2, zorder=1,
                                                         linestyle=_SWITCH_DASHES.get(engine, ":"))
        else:  # a board's event says its condition ("limited": its limiter held an output back)
            ticks.setdefault(" ".join(filter(None, (m.kind, m.data.get("condition")))), []).append(m.time)
    for (kind, times), colour in zip(sorted(ticks.items()), _TICK_COLOURS * len(ticks)):
        keys[f"{kind} ({len(times)})"] = ax.vlines(times, 0.975, 1.0, transform=ax.get_xaxis_transform(),
                                                   colors=colour, linewidth=1, zorder=5)
    for artist in keys.values():
        artist.set_label("_event")  # listed in the figure's legend, not the panel's
    if end is not None and ax.has_data():
        lo = ax.get_xlim()[0]
        ax.set_xlim(lo, end + max(-lo, 0.0))  # the data's left margin on the right too
    return keys


class Kind(NamedTuple):
    """A plot kind: the function drawing one panel and the figure's title after the sculpture's name."""

    draw: Callable[..., None]
    title: str


#: Plot kinds for ``sculptor plot --kind``; all but ``activation`` draw one panel per node.
KINDS: dict[str, Kind] = {
    "exemplars": Kind(exemplars, "exemplars and prediction models by region (Fig. 5.1)"),
    "action": Kind(actions, "action taken and best action (Fig. 5.2)"),
    "error": Kind(errors, "mean prediction error per region (Fig. 5.3)"),
    "action-value": Kind(action_values, "action value per region, idle ticks as dots below (Fig. 5.4, 5.6)"),
    "activation": Kind(activation, "total and cluster activation (Fig. 5.7, 5.8)"),
}


def figure(log: LogReader, kind: str, session: int, nodes: Sequence[str] = ()) -> Figure:
    """Figure ``kind`` of a session: one panel, or one per node stacked (as the thesis' Fig. 5.6 a-d)."""
    if kind not in KINDS:
        raise AnalysisError(f"unknown plot kind {kind!r}; choose one of {', '.join(KINDS)}")
    s = log.session(session)
    panels = [None] if kind == "activation" or not nodes else list(nodes)
    fig = Figure(figsize=(9, 1.5 + 3.3 * len(panels)), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(panels), 1, squeeze=False, sharex=kind != "exemplars")[:, 0]
    marks = events(log, session) if kind != "exemplars" else []
    end = run_time(log, session) if kind != "exemplars" else None  # exemplars' x axis is the action
    keys: dict[str, Artist] = {}
    for ax, node in zip(axes, panels):
        KINDS[kind].draw(ax, log, session, node)
        keys.update(mark_events(ax, marks, None if kind == "activation" else learning_node(log, session, node), end))
    if kind != "exemplars":
        for ax in axes[:-1]:
            ax.set_xlabel("")  # the panels share the time axis, labelled once at the bottom
    fig.suptitle(f"{sculpture_name(s.graph) or log.path.name}: {KINDS[kind].title}", fontsize=13)
    axes[0].set_title(_session_note(s), loc="right", fontsize=8, color="0.35")
    if keys:
        fig.legend(keys.values(), keys.keys(), loc="outside lower center", ncols=min(len(keys), 4), fontsize=8,
                   frameon=False)
    return fig


def _session_note(s: Session) -> str:
    """The session's number and what it ran, for the corner of a figure."""
    parts = [f"session {s.id}", s.scenario and f"scenario {s.scenario}", s.links and f"links {s.links}",
             s.profile and f"profile {s.profile}", s.seed is not None and f"seed {s.seed}"]
    return " · ".join(p for p in parts if p)


#: Image formats ``plot`` writes, by the output's extension (PNG without one): raster for a look,
#: vector for a paper.
FORMATS = ("png", "svg", "pdf")


def plot(path: str | os.PathLike, kind: str, out: str | os.PathLike, *, session: int | None = None,
         nodes: Sequence[str] = ()) -> Figure:
    """Draw figure ``kind`` of a session (the newest by default) and save it at ``out``, as the
    :data:`FORMATS` its extension names."""
    fmt = image_format(out)
    with LogReader(path) as log:  # checked whole: analyze, plot and export refuse the same damaged logs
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
