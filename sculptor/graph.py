"""The runtime graph: what the compiler produces and everything downstream reads.

Plain frozen dataclasses with every default materialised, so the runtime,
simulator, drivers and recorder never need to know a default of the
language. Every element keeps the :class:`Span` of the declaration it came
from so later stages can point a user back at their source.

The canonical JSON form (:meth:`Graph.to_json`, schema 2) is the golden-file
format and what a log stores: keys sorted at every level; each top-level list
(in a stable order, by name) with one element per line, so a diff names the
node or device that changed; a span as one string,
``"file:line:col-end_line:end_col"``. A CBLA parameter set is written once,
in the top-level ``cbla_sets`` (one parameter per line, named by node kind:
``light``, then ``light-2`` for a second distinct set of Light nodes), and a
node's ``cbla`` names its set, so a changed default changes one line rather
than every node, and 10,000 nodes do not repeat the defaults 10,000 times.
:meth:`Graph.from_json` also reads schema 1 (sets inline in every node,
spans as objects), as logs recorded before schema 2 hold it; in memory a
node's ``cbla`` is always its own dict.

Fields (units: seconds, 0..1 levels, raw device units for sensor ranges and
prescribed thresholds)

- ``Graph``: ``schema_version``, ``sculpture`` (name), ``boards``,
  ``devices``, ``channels``, ``drivers``, ``nodes``, ``activities``,
  ``links`` (of the chosen link set only), ``clusters``, ``link_set``
  (chosen name or None), ``link_sets`` (all declared names), ``profile``
  (chosen name or None), ``profiles`` (all declared names).
- ``Board``: ``name``, ``cluster`` (or None), ``model`` ("teensy3.2" ...),
  ``serial`` (USB serial number or None), ``port`` (e.g. "/dev/ttyACM0" or
  None), ``protocol`` (firmware protocol version, int), ``ceilings`` (the
  board's SMA ceilings, :class:`sculptor.safety.ceilings.Ceilings` in ms and
  permille; graphs without it get the default ceilings).
- ``Device``: ``name`` (qualified, e.g. ``c1.f0.ir_f``), ``kind`` (a kind of
  :mod:`sculptor.devices`), ``board``, ``pin`` (port/pin label as a string, or
  None), ``address`` (I2C bus address or None), ``range`` (lo, hi) in
  ``units``, ``units`` (the kind's: "counts" | "g" | "level"), ``position`` (x, y, z
  metres, or None), ``sma`` (:class:`~sculptor.devices.sma_wire.SmaLimits` for
  ``sma_wire``, else None), ``channels`` (the channel names it owns).
- ``SmaLimits``: ``max_on_time`` (s at full power), ``cooldown`` (s),
  ``max_level`` (highest level that may be held continuously, 0..1),
  ``min_period`` (shortest safe period of a node driving it, s).
- ``Channel``: ``name`` (``<device>`` or ``<device>.<axis>``), ``device``,
  ``direction`` ("input" | "output"), ``axis`` ("x" | "y" | "z" | None),
  ``range`` (lo, hi) raw units.
- ``Driver``: ``name``, ``kind`` (a driver kind of
  :mod:`sculptor.devices.drivers`), ``channel`` (the channel it drives or, for ``average``, reads),
  ``params`` (every parameter of its driver kind, all present).
- ``Node``: ``name`` (qualified), ``cluster`` (or None), ``kind``
  ("light" | "half_fin" | "reflex" | "generic"), ``period`` (s),
  ``samples`` (readings averaged per step), ``output`` (the actuator channel
  finally written), ``driver`` (name of the driver the node writes through,
  or None when it writes the channel directly), ``inputs`` (declared sensor
  channels and ``node:<name>`` virtual inputs, in order), ``linked``
  (``node:<source>`` for every link of the chosen set ending here, sorted),
  ``cbla`` (dict of the engine's constructor parameters with exactly the
  names of docs/contracts.md "CBLA engine", all present; or None),
  ``prescribed`` (:class:`Prescribed` or None), ``start_engine`` ("cbla" |
  "prescribed" | "hybrid": CBLA with the prescribed ``when`` rules as a
  reflex, docs/cbla.md "Reflex"), ``position`` (x, y, z or None). The CBLA sensor vector is
  ``inputs + linked`` (:attr:`Node.sensors`).
- ``ClusterActivity``, ``Prescribed``, ``Rule``, ``Trigger``, ``Compare``,
  ``Action``, ``RandomActivation``: exactly as docs/contracts.md
  "Prescribed rules in the graph".
- ``Link``: ``source``, ``destination`` (node names), ``link_set``.
- ``Cluster``: ``name``, ``boards``, ``nodes``, ``activity`` (name or None).
- ``Span``: ``file``, ``line``, ``col``, ``end_line``, ``end_col`` (1-based).
"""

from __future__ import annotations

import dataclasses
import functools
import json
import types
import typing
from dataclasses import dataclass
from typing import Any, Callable, Literal

from sculptor.devices.sma_wire import SmaLimits
from sculptor.gcpause import paused_gc
from sculptor.safety.ceilings import DEFAULT_CEILINGS, Ceilings

SCHEMA_VERSION = 2

BOARD_PROTOCOL = 2
"""The board protocol version this sculptor speaks (docs/protocol.md); a board declares the one it expects."""

NODE_KINDS = ("light", "half_fin", "reflex", "generic")


@dataclass(frozen=True)
class Span:
    """Where a declaration came from (1-based line and column)."""

    file: str
    line: int
    col: int
    end_line: int
    end_col: int

    def text(self) -> str:
        """``file:line:col-end_line:end_col``, the span's form in graph JSON."""
        return f"{self.file}:{self.line}:{self.col}-{self.end_line}:{self.end_col}"

    @classmethod
    def parse(cls, text: str) -> Span:
        """The span written by :meth:`text` (file names may hold ':' and '-')."""
        start, _, end = text.rpartition("-")
        file, line, col = start.rsplit(":", 2)
        end_line, end_col = end.split(":")
        return cls(file, int(line), int(col), int(end_line), int(end_col))


@dataclass(frozen=True)
class Board:
    name: str
    cluster: str | None
    model: str
    serial: str | None
    port: str | None
    protocol: int
    span: Span | None = None
    ceilings: Ceilings = DEFAULT_CEILINGS


@dataclass(frozen=True)
class Device:
    name: str
    kind: str
    board: str
    pin: str | None
    address: int | None
    range: tuple[float, float]
    units: str
    position: tuple[float, float, float] | None
    sma: SmaLimits | None
    channels: tuple[str, ...]
    span: Span | None = None


@dataclass(frozen=True)
class Channel:
    name: str
    device: str
    direction: Literal["input", "output"]
    axis: str | None
    range: tuple[float, float]


@dataclass(frozen=True)
class Driver:
    name: str
    kind: str
    channel: str
    params: dict[str, Any]
    span: Span | None = None


@dataclass(frozen=True)
class Compare:
    input: str
    op: str
    value: float


@dataclass(frozen=True)
class Trigger:
    on: tuple[Compare, ...]
    off: tuple[Compare, ...]


@dataclass(frozen=True)
class Action:
    kind: str
    level: float
    rate: float | None = None
    on_time: float | None = None
    off_time: float | None = None
    hold: float | None = None


@dataclass(frozen=True)
class Rule:
    trigger: Trigger
    action: Action
    unless: tuple[Compare, ...]


@dataclass(frozen=True)
class RandomActivation:
    every: float
    probability: float | None
    action: Action
    neighbours: tuple[str, ...]
    neighbour_probability: float


@dataclass(frozen=True)
class Prescribed:
    rules: tuple[Rule, ...]
    otherwise: Action
    random: RandomActivation | None


@dataclass(frozen=True)
class Node:
    name: str
    cluster: str | None
    kind: str
    period: float
    samples: int
    output: str
    driver: str | None
    inputs: tuple[str, ...]
    linked: tuple[str, ...]
    cbla: dict[str, Any] | None
    prescribed: Prescribed | None
    start_engine: Literal["cbla", "prescribed", "hybrid"]
    position: tuple[float, float, float] | None
    span: Span | None = None

    @property
    def sensors(self) -> tuple[str, ...]:
        """The CBLA sensor vector: declared inputs, then linked virtual inputs."""
        return self.inputs + self.linked


@dataclass(frozen=True)
class ClusterActivity:
    name: str
    cluster: str
    counted: tuple[str, ...]
    active_above: float
    peak: float
    mean: float
    sigma: float
    clamp: tuple[float, float]
    span: Span | None = None


@dataclass(frozen=True)
class Link:
    source: str
    destination: str
    link_set: str
    span: Span | None = None


@dataclass(frozen=True)
class Cluster:
    name: str
    boards: tuple[str, ...]
    nodes: tuple[str, ...]
    activity: str | None
    span: Span | None = None


@dataclass(frozen=True)
class Graph:
    sculpture: str
    boards: tuple[Board, ...]
    devices: tuple[Device, ...]
    channels: tuple[Channel, ...]
    drivers: tuple[Driver, ...]
    nodes: tuple[Node, ...]
    activities: tuple[ClusterActivity, ...]
    links: tuple[Link, ...]
    clusters: tuple[Cluster, ...]
    link_set: str | None
    link_sets: tuple[str, ...]
    profile: str | None
    profiles: tuple[str, ...]
    schema_version: int = SCHEMA_VERSION

    def node(self, name: str) -> Node:
        """The node called `name` (KeyError when absent)."""
        for n in self.nodes:
            if n.name == name:
                return n
        raise KeyError(name)

    def device(self, name: str) -> Device:
        """The device called `name` (KeyError when absent)."""
        for d in self.devices:
            if d.name == name:
                return d
        raise KeyError(name)

    def to_json(self) -> str:
        """Canonical JSON (schema 2): keys sorted, each list one element per line,
        every distinct CBLA parameter set once in ``cbla_sets``, trailing newline."""
        sets, set_of = _cbla_sets(self.nodes)

        spans: dict[int, str] = {}  # a template's spans are shared by all its instances: each written once

        def plain(value: Any) -> Any:
            """What the C encoder cannot write itself: a graph element as its fields."""
            cls = type(value)
            if cls is Span:
                text = spans.get(id(value))
                if text is None:
                    text = spans[id(value)] = value.text()
                return text
            if cls is Node and value.cbla is not None:
                return {**value.__dict__, "cbla": set_of[value.name]}
            if _field_names(cls) is None:
                raise TypeError(f"{cls.__name__} is not part of a graph")
            return value.__dict__

        encode = _one_line_encoder(plain)
        top = {name: getattr(self, name) for name in _field_names(Graph)}
        top["cbla_sets"] = sets
        # pieces joined once at the end: a 10,000-node graph is 22 MB, each copy of it costs
        chunks = ["{\n"]
        with paused_gc():
            for i, name in enumerate(sorted(top)):
                chunks.append((",\n  " if i else "  ") + f"{encode(name)}: ")
                _layout(name, top[name], encode, chunks)
        chunks.append("\n}\n")
        return "".join(chunks)

    @classmethod
    def from_json(cls, text: str) -> Graph:
        """Rebuild a graph from :meth:`to_json` output, of this schema or of schema 1
        (each node's CBLA parameters inline, as logs recorded before schema 2 hold them).

        Raises
        ------
        ValueError
            When the text is not JSON, not a graph, or of another schema version.
        """
        data = json.loads(text)
        version = data.get("schema_version") if isinstance(data, dict) else None
        if version not in (1, SCHEMA_VERSION):
            raise ValueError(
                f"graph schema_version {version!r} is not {SCHEMA_VERSION}; recompile the .sculpt file"
            )
        try:
            if version == SCHEMA_VERSION:
                sets = data.pop("cbla_sets")
                for node in data["nodes"]:
                    if node["cbla"] is not None:
                        node["cbla"] = sets[node["cbla"]]
            data["schema_version"] = SCHEMA_VERSION
            return from_data(cls, data)
        except (KeyError, TypeError, AttributeError) as exc:
            raise ValueError(f"not a sculptor graph ({type(exc).__name__}: {exc}); recompile the .sculpt file") from None


def _one_line_encoder(default: Callable[[Any], Any]) -> Callable[[Any], str]:
    """``json.dumps`` of one value on one line (keys sorted, no NaN), ``default`` for what JSON lacks.

    The graph is written as some 80,000 one-line values; ``JSONEncoder.encode``
    builds CPython's C encoder anew for each, so it is built once here (half
    the time of a 10,000-node graph). Where there is no C encoder, the
    standard one writes the same text.
    """
    from json import encoder as std

    if std.c_make_encoder is None:  # not CPython
        return json.JSONEncoder(sort_keys=True, allow_nan=False, separators=(", ", ": "), default=default).encode
    c_encode = std.c_make_encoder(None, default, std.encode_basestring_ascii, None, ": ", ", ", True, False, False)
    return lambda value: "".join(c_encode(value, 0))


def _layout(name: str, value: Any, encode: Callable[[Any], str], out: list[str]) -> None:
    """One top-level value of the canonical JSON, appended to ``out``: a list one element per line,
    the CBLA sets one parameter per line, anything else on its line."""
    if isinstance(value, tuple) and value:
        out += ("[\n    ", ",\n    ".join(map(encode, value)), "\n  ]")
    elif name == "cbla_sets" and value:
        out.append("{\n" + ",\n".join(
            f"    {encode(k)}: {{\n" + ",\n".join(f"      {encode(p)}: {encode(v)}" for p, v in sorted(params.items())) + "\n    }"
            for k, params in sorted(value.items())) + "\n  }")
    else:
        out.append(encode(value))


def _cbla_sets(nodes: tuple[Node, ...]) -> tuple[dict[str, dict[str, Any]], dict[str, str]]:
    """The distinct CBLA parameter sets of `nodes`, named by node kind in node order
    (``light``, then ``light-2`` for a second distinct set of Light nodes, ...),
    and the set of each node that has one."""
    sets: dict[str, dict[str, Any]] = {}
    by_content: dict[tuple, str] = {}
    set_of: dict[str, str] = {}
    count: dict[str, int] = {}
    by_identity: dict[tuple[str, int], str] = {}  # the compiler shares one dict among a template's nodes
    for n in nodes:
        if n.cbla is None:
            continue
        name = by_identity.get((n.kind, id(n.cbla)))
        if name is not None:
            set_of[n.name] = name
            continue
        key = (n.kind, tuple(sorted(n.cbla.items())))
        name = by_content.get(key)
        if name is None:
            count[n.kind] = count.get(n.kind, 0) + 1
            name = n.kind if count[n.kind] == 1 else f"{n.kind}-{count[n.kind]}"
            by_content[key] = name
            sets[name] = n.cbla
        by_identity[(n.kind, id(n.cbla))] = set_of[n.name] = name
    return sets, set_of


@functools.cache
def _field_names(cls: type) -> tuple[str, ...] | None:
    """Field names of a dataclass type (None for other types), looked up once per type."""
    if dataclasses.is_dataclass(cls):
        return tuple(f.name for f in dataclasses.fields(cls))
    return None


@functools.cache
def _field_types(cls: type) -> tuple[tuple[str, Any], ...]:
    """(name, resolved type) of a dataclass's fields, resolved once per type."""
    hints = typing.get_type_hints(cls)
    return tuple((f.name, hints[f.name]) for f in dataclasses.fields(cls))


def to_data(value: Any) -> Any:
    """Plain JSON data for a graph element (tuples become lists)."""
    names = _field_names(type(value))
    if names is not None:
        return {n: to_data(getattr(value, n)) for n in names}
    if isinstance(value, (tuple, list)):
        return [to_data(v) for v in value]
    if isinstance(value, dict):
        return {str(k): to_data(v) for k, v in value.items()}
    return value


def _freeze(value: Any) -> Any:
    """JSON lists inside free-form dicts come back as tuples, as lowered."""
    if isinstance(value, list):
        return tuple(_freeze(v) for v in value)
    if isinstance(value, dict):
        return {k: _freeze(v) for k, v in value.items()}
    return value


def from_data(tp: Any, data: Any) -> Any:
    """Rebuild a value of type `tp` from :func:`to_data` output."""
    if tp is Span and isinstance(data, str):
        return Span.parse(data)
    if isinstance(tp, type) and _field_names(tp) is not None:
        return tp(**{name: from_data(ftp, data[name]) for name, ftp in _field_types(tp) if name in data})
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        if data is None:
            return None
        inner = [a for a in typing.get_args(tp) if a is not type(None)]
        return from_data(inner[0], data)
    if origin is tuple:
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(from_data(args[0], v) for v in data)
        return tuple(from_data(a, v) for a, v in zip(args, data))
    if origin is dict:
        return {k: _freeze(v) for k, v in data.items()}
    if origin is Literal or tp is Any:
        return _freeze(data)
    if tp is float:
        return float(data)
    return data


__all__ = [
    "SCHEMA_VERSION",
    "BOARD_PROTOCOL",
    "NODE_KINDS",
    "Span",
    "Board",
    "SmaLimits",
    "Device",
    "Channel",
    "Driver",
    "Compare",
    "Trigger",
    "Action",
    "Rule",
    "RandomActivation",
    "Prescribed",
    "Node",
    "ClusterActivity",
    "Link",
    "Cluster",
    "Graph",
]
