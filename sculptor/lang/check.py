"""Check: every declaration's options (types, units, ranges), every name
(bound through the name table, with "did you mean"), then the rules of the
whole sculpture: one writer per actuator, exactly one output per node,
sensors never written and actuators never read, SMA safety (a controller in
between, its continuous limit, the node's safe period, the wire's limits
within its board's ceilings), possible random link requests, unused devices.

The result, :class:`Checked`, holds validated plain values ready to lower.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from sculptor import devices
from sculptor.contracts import iorate
from sculptor.devices import board as board_ports
from sculptor.devices.base import BoardLimits
from sculptor.devices.drivers import DRIVERS, READERS, WRITERS
from sculptor.graph import NODE_KINDS, Prescribed, Span
from sculptor.lang import rules
from sculptor.lang.cbla_params import NAMES as CBLA_NAMES
from sculptor.lang.cbla_params import TIMING, Params, node_problems
from sculptor.lang.diagnostics import Diagnostic, did_you_mean, error, warning
from sculptor.lang.model import Entity, RProp, Resolved, RSection
from sculptor.lang.names import NameTable, Target
from sculptor.lang.options import Opt, OptionError, coerce
from sculptor.lang.randomlinks import random_links
from sculptor.lang.schemas import option_defaults, options_by_name
from sculptor.lang.values import RefVal
from sculptor.safety.ceilings import LANGUAGE_OPTIONS, MIN_COOL_RATIO, Ceilings, ms, permille


@dataclass
class CheckedNode:
    entity: Entity
    kind: str
    output: str
    driver: str | None
    inputs: tuple[str, ...]
    cbla: dict[str, Any] | None
    prescribed: Prescribed | None
    start: str


@dataclass
class Checked:
    resolved: Resolved
    opts: dict[str, dict[str, Any]] = field(default_factory=dict)
    boards: dict[str, str] = field(default_factory=dict)  # device -> board
    nodes: dict[str, CheckedNode] = field(default_factory=dict)
    driver_channels: dict[str, str] = field(default_factory=dict)
    ceilings: dict[str, Ceilings] = field(default_factory=dict)  # board -> its SMA ceilings
    activities: dict[str, tuple[str, ...]] = field(default_factory=dict)
    links: list[tuple[str, str, Span]] = field(default_factory=list)
    link_set: str | None = None
    profile: str | None = None


def channel_of(t: Target) -> str:
    return f"{t.entity.name}.{t.axis}" if t.axis else t.entity.name


class Checker:
    def __init__(self, resolved: Resolved):
        self.r = resolved
        self.names = NameTable(resolved.entities)
        self.diags: list[Diagnostic] = []
        self.used: set[str] = set()
        self.out = Checked(resolved)
        self.activity_of: dict[str, str] = {}  # cluster -> its activity node
        self.actions = rules.Actions()
        self._big_outputs: dict[str | None, list[str]] | None = None
        # (option, value) -> its coerced value: the resolver shares a template's constant
        # values among its instances, so each is converted once (the value is kept for its identity)
        self.coerced: dict[tuple[int, int], tuple[Any, Any]] = {}
        self.cbla_sets: dict[tuple, tuple[list, RSection | None, dict[str, Any]]] = {}  # see cbla()

    def err(self, code: str, message: str, hint: str, span: Span | None) -> None:
        self.diags.append(error(code, message, hint, span))

    def oerr(self, exc: OptionError) -> None:
        self.err(exc.code, exc.message, exc.hint, exc.span)

    # ---------------------------------------------------------- names
    def bind(self, ref: RefVal, kinds: tuple[str, ...], what: str) -> Target | None:
        """The declaration `ref` names, which must be one of `kinds`."""
        t = self.names.lookup(ref)
        if t is None:
            self.err("E207", f"'{ref.dotted}' is not declared{(' in ' + ref.scope) if ref.scope else ''}.",
                     (f"Declare it, or check the spelling." + self.names.suggestion(ref, kinds)).strip(), ref.span)
            return None
        if t.entity.kind in devices.KINDS:
            self.used.add(t.entity.name)
        if t.entity.kind not in kinds:
            self.err("E301", f"'{ref.dotted}' is {_article(t.entity.kind)}, but {what} must be {_kinds_words(kinds)}.",
                     _wrong_kind_hint(t.entity.kind, what), ref.span)
            return None
        return t

    def input_channel(self, ref: RefVal, what: str = "an input") -> str | None:
        t = self.bind(ref, devices.names("input", "node", *READERS), what)
        if t is None:
            return None
        if t.entity.kind == "node":
            return f"node:{t.entity.name}"
        if t.entity.kind in READERS:
            return self.out.driver_channels.get(t.entity.name)
        return self.one_channel(t, ref)

    def one_channel(self, t: Target, ref: RefVal, reader: str | None = None) -> str | None:
        """The one channel ``ref`` names (for a ``reader`` driver, or a node); a device of several axes
        needs its axis named (E301)."""
        kind = t.entity.kind
        axes = devices.kind(kind).axes
        if axes and t.axis is None:
            choices = [f"{ref.dotted}.{axes[0]}", *(f".{a}" for a in axes[1:])]
            message = (f"{_article(reader).capitalize()} reads one axis of {_article(kind)}." if reader else
                       f"'{ref.dotted}' is {_article(kind)} with {_NUMBER_WORDS.get(len(axes), len(axes))} axes.")
            self.err("E301", message, f"Name one axis: {', '.join(choices[:-1])} or {choices[-1]}.", ref.span)
            return None
        return channel_of(t)

    def node_name(self, ref: RefVal) -> str | None:
        t = self.bind(ref, ("node",), "a link end or neighbour")
        return t.entity.name if t else None

    # ---------------------------------------------------------- options
    def options(self, ent: Entity, kind: str) -> dict[str, Any]:
        """``ent``'s option values, checked against the options of declaration ``kind``, defaults filled in."""
        known = options_by_name(kind)
        defaults, required = option_defaults(kind)
        coerced = self.coerced
        values = dict(defaults)
        for key, p in ent.props.items():
            o = known.get(key)
            if o is None:
                extra = " (CBLA parameters go in a 'cbla { }' block)" if ent.kind == "node" and key in CBLA_NAMES else ""
                self.err("E209", f"'{key}' is not an option of {ent.kind} {ent.name}{extra}.",
                         (f"Its options are: {', '.join(known) or 'none'}." + did_you_mean(key, known)), p.key_span)
                continue
            v = p.value
            hit = coerced.get((id(o), id(v)))
            if hit is not None and hit[0] is v:
                values[key] = hit[1]
                continue
            try:
                x = values[key] = coerce(o, v)
            except OptionError as exc:
                self.oerr(exc)
                values[key] = _FAILED
            else:
                coerced[(id(o), id(v))] = (v, x)
        for o in required:
            if o.name not in values:
                self.err("E310", f"'{o.name}' is required in {ent.kind} {ent.name}.", f"Add '{o.name} = ...' to it.", ent.name_span)
                values[o.name] = _FAILED
        return values

    def run(self, links: str | None, profile: str | None) -> Checked:
        ents = list(self.r.entities.values())
        header = Entity("header", "", "", None, None, _nospan(), _nospan(), dict(self.r.header))
        hopts = self.options(header, "header")
        for ent in ents:
            self.out.opts[ent.name] = self.options(ent, ent.kind)
        self.choose(links, profile, hopts)
        self.boards(ents)
        for ent in ents:
            if ent.kind in DRIVERS:
                self.driver(ent)
        writers: dict[str, list[tuple[str, Span]]] = {}
        for ent in ents:
            if ent.kind in WRITERS and ent.name in self.out.driver_channels:
                writers.setdefault(self.out.driver_channels[ent.name], []).append((ent.name, ent.name_span))
        profile_sec = self.profiles()
        for ent in ents:
            if ent.kind == "node":
                self.node(ent, profile_sec, writers)
        for channel, who in writers.items():
            if len(who) > 1:
                names = ", ".join(w for w, _ in who)
                what = f"driver '{channel[7:]}'" if channel.startswith("driver:") else f"actuator '{channel}'"
                for _, span in who[1:]:
                    self.err("E302", f"The {what} has {len(who)} writers: {names}.",
                             "Give each actuator exactly one node or driver that writes it.", span)
        for ent in ents:
            if ent.kind == "activity":
                self.activity(ent)
        self.link_checks()
        self.sensor_counts()
        if any(d.is_error for d in self.diags):
            return self.out  # an unused device is often only a misspelt reference: say nothing yet
        if not any(e.kind == "node" for e in ents):
            self.diags.append(warning("W303", "The sculpture declares no behaviour nodes.",
                                      "Add a 'node NAME : kind { output = ... }' so something happens.",
                                      ents[0].span if ents else Span(self.r.path, 1, 1, 1, 1)))
        for ent in ents:
            if ent.kind in devices.KINDS and ent.name not in self.used:
                self.diags.append(warning("W301", f"The device '{ent.name}' is declared but nothing reads or drives it.",
                                          "Connect it to a node or driver, or remove it.", ent.name_span))
        return self.out

    # ---------------------------------------------------------- parts
    def choose(self, links: str | None, profile: str | None, hopts: dict[str, Any]) -> None:
        def pick(given, default, declared, what, option):
            if given is not None:
                if given not in declared:
                    self.diags.append(error("E213", f"There is no {what} called '{given}'.",
                                            f"Declared: {', '.join(declared) or 'none'}." + did_you_mean(given, declared),
                                            None, option="--" + option.removeprefix("default_")))
                    return None
                return given
            if isinstance(default, RefVal):
                if default.dotted not in declared:
                    self.err("E213", f"'{option}' names '{default.dotted}', which is not a declared {what}.",
                             (f"Declared: {', '.join(declared) or 'none'}." + did_you_mean(default.dotted, declared)), default.span)
                    return None
                return default.dotted
            return None

        self.out.link_set = pick(links, hopts.get("default_links"), self.r.link_sets, "link set", "default_links")
        if self.out.link_set is None and links is None and hopts.get("default_links") is None and self.r.link_sets:
            self.out.link_set = self.r.link_sets[0]
        self.out.profile = pick(profile, hopts.get("default_profile"), list(self.r.profiles), "profile", "default_profile")

    def board_ceilings(self, ent: Entity) -> Ceilings | None:
        """A board's SMA ceilings from its options (sculptor.safety.ceilings), or None when they are broken."""
        o = self.out.opts[ent.name]
        values = [o[opt] for opt in LANGUAGE_OPTIONS.values()]
        if _FAILED in values:
            return None
        max_on, cool, duty, window = values
        ceilings = Ceilings(ms(max_on), ms(cool), permille(duty), ms(window))
        if ceilings.min_cool_ms < MIN_COOL_RATIO * ceilings.max_on_ms:
            prop = ent.props.get("sma_cooldown") or ent.props.get("sma_max_on")
            self.err("E307", f"Board {ent.name}'s sma_cooldown ({cool:g} s) must be at least {MIN_COOL_RATIO} times its "
                             f"sma_max_on ({max_on:g} s).",
                     f"Raise sma_cooldown to at least {MIN_COOL_RATIO * max_on:g} s.", prop.span if prop else ent.name_span)
            return None
        return ceilings

    def kind_checks(self, ent: Entity, board: str) -> None:
        """The device kind's own checks (sculptor.devices), once its options are all good."""
        kind = devices.kind(ent.kind)
        o = self.out.opts[ent.name]
        if not kind.checks or any(o[p.name] is _FAILED for p in kind.properties):
            return
        limits = BoardLimits(board, self.out.ceilings.get(board))
        for check_kind in kind.checks:
            for problem in check_kind(ent.name, o, limits):
                self.err(problem.code, problem.message, problem.hint,
                         self.span_of(ent, problem.option) if problem.option else ent.name_span)

    @staticmethod
    def span_of(ent: Entity, option: str) -> Span:
        return ent.props[option].span if option in ent.props else ent.name_span

    def boards(self, ents: list[Entity]) -> None:
        all_boards = [e.name for e in ents if e.kind == "board"]
        for e in ents:
            if e.kind == "board":
                ceilings = self.board_ceilings(e)
                if ceilings is not None:
                    self.out.ceilings[e.name] = ceilings
        by_cluster: dict[str | None, list[str]] = {}
        for e in ents:
            if e.kind == "board":
                by_cluster.setdefault(e.cluster, []).append(e.name)
        ports: dict[tuple[str, int], tuple[str, str]] = {}  # (board, port) -> (device, its pin)
        for e in ents:
            if e.kind not in devices.KINDS:
                continue
            o = self.out.opts[e.name]
            board = None
            if isinstance(o["board"], RefVal):
                t = self.bind(o["board"], ("board",), "'board'")
                board = t.entity.name if t else None
            elif o["board"] is None:
                choices = by_cluster.get(e.cluster) if e.cluster in by_cluster else all_boards
                if len(choices or ()) == 1:
                    board = choices[0]
                else:
                    self.err("E310", f"Device {e.name} needs a board{' (there are several)' if choices else ''}.",
                             f"Add 'board = <name>' to it{(': ' + ', '.join(choices)) if choices else ', and declare a board'}.", e.name_span)
            if board is None:
                continue
            self.out.boards[e.name] = board
            if isinstance(o.get("pin"), str):
                self.pin(e, board, ports)
            if o["range"] is None:
                o["range"] = devices.kind(e.kind).default_range
            self.kind_checks(e, board)

    def pin(self, e: Entity, board: str, ports: dict[tuple[str, int], tuple[str, str]]) -> None:
        """A device's pin must name a port of its board for its kind (E314), one device per port (E302)."""
        pin, kind = self.out.opts[e.name]["pin"], devices.kind(e.kind)
        port = board_ports.port_of(pin, kind.port_class)
        if port is None:
            model = self.out.opts[board]["model"]
            self.err("E314", f"Pin {pin} of {kind.title} {e.name} names no {board_ports.PORT_CLASSES[kind.port_class][0]} "
                             f"of board {board} ({model}).", board_ports.pin_hint(kind.port_class), e.props["pin"].span)
            return
        first, first_pin = ports.setdefault((board, port), (e.name, pin))
        if first != e.name:
            same = f"Pin {pin}" if pin == first_pin else f"Pin {pin} (port {port}, like {first}'s {first_pin})"
            self.err("E302", f"{same} of board {board} is used by both {first} and {e.name}.",
                     "Give each device its own pin.", e.props["pin"].span)

    def driver(self, ent: Entity) -> None:
        """What a driver drives or reads (its kind's ``target``), and the options it takes from that device."""
        d = DRIVERS[ent.kind]
        o = self.out.opts[ent.name]
        ref = o[d.target]
        if not isinstance(ref, RefVal):
            return
        if d.target == "reads":
            t = self.bind(ref, devices.names("input"), f"what {_article(ent.kind)} reads")
            channel = self.one_channel(t, ref, ent.kind) if t is not None else None
            if channel is not None:
                self.out.driver_channels[ent.name] = channel
            return
        t = self.bind(ref, devices.driven_by(ent.kind), f"what {_article(ent.kind)} drives")
        if t is None:
            return
        self.out.driver_channels[ent.name] = t.entity.name
        device = self.out.opts[t.entity.name]
        for name, limit in d.capped_by_device:
            if o[name] is None:
                o[name] = device[name]
            elif device[name] is not _FAILED and o[name] is not _FAILED and o[name] > device[name]:
                self.err("E306", f"{d.title} {ent.name} may drive {t.entity.name} to {o[name]:g}, above {limit} "
                                 f"{device[name]:g}.",
                         f"Lower {name} to at most {device[name]:g}, or raise {t.entity.name}'s {name} if it is rated "
                         "for it.", ent.props[name].span)

    def profiles(self) -> RSection | None:
        for name, sec in self.r.profiles.items():
            probe = Params("generic")
            for p in sec.props.values():
                try:
                    probe.apply(p)
                except OptionError as exc:
                    self.oerr(exc)
            for kind, sub in sec.sections.items():
                if kind not in NODE_KINDS:
                    self.err("E208", f"'{kind}' in profile {name} is not a node kind.",
                             f"Use one of: {', '.join(NODE_KINDS)}." + did_you_mean(kind, NODE_KINDS), sub.span)
                    continue
                probe = Params(kind)
                for p in sub.props.values():
                    try:
                        probe.apply(p)
                    except OptionError as exc:
                        self.oerr(exc)
        return self.r.profiles.get(self.out.profile) if self.out.profile else None

    def node(self, ent: Entity, profile: RSection | None, writers: dict[str, list[tuple[str, Span]]]) -> None:
        o = self.out.opts[ent.name]
        kind = ent.hint or "generic"
        if kind not in NODE_KINDS:
            self.err("E208", f"'{kind}' is not a node kind.", f"Use one of: {', '.join(NODE_KINDS)}." + did_you_mean(kind, NODE_KINDS), ent.span)
            return
        period, samples = TIMING[kind]
        o["period"] = period if o["period"] is None else o["period"]
        o["samples"] = samples if o["samples"] is None else o["samples"]
        if _FAILED not in (o["period"], o["samples"]) and not iorate.fits(o["samples"], o["period"]):
            shortest = (o["samples"] + 1) / iorate.MAX_IO_RATE
            self.err("E304", f"Node {ent.name} takes {o['samples']} samples every {o['period']:g} s, but the boards "
                             f"exchange at most {iorate.MAX_IO_RATE:g} times a second, so its period must be at least "
                             f"{shortest:g} s (one exchange per sample, and one for its action).",
                     f"Make the period at least {shortest:g} s, or take at most "
                     f"{max(0, int(o['period'] * iorate.MAX_IO_RATE + 1e-9) - 1)} samples.",
                     _span_of(ent, "period" if "period" in ent.props else "samples"))
            o["period"] = _FAILED
        refs = () if o["inputs"] is _FAILED else o["inputs"]
        inputs = tuple(self.input_channel(r, f"an input of node {ent.name}") for r in refs)
        for ref, ch in zip(refs, inputs):
            if ch == f"node:{ent.name}":
                self.err("E301", f"Node {ent.name} reads its own output.", "Remove it from its inputs.", ref.span)
        out = self.output(ent, o["output"], o["period"], writers)
        cbla = None
        sec = ent.sections.get("cbla")
        if sec is not None or "prescribed" not in ent.sections:
            cbla = self.cbla(ent, kind, sec, profile)
        pres = None
        if "prescribed" in ent.sections:
            problems: list[OptionError] = []
            pres = rules.prescribed(ent.sections["prescribed"], self.input_channel, self.node_name, problems, self.actions)
            for exc in problems:
                self.oerr(exc)
        start = o["start"] or ("cbla" if sec is not None or "prescribed" not in ent.sections else "prescribed")
        if start == "cbla" and cbla is None and "prescribed" in ent.sections and sec is None:
            self.err("E310", f"Node {ent.name} starts with cbla but has no 'cbla {{ }}' block.",
                     "Add 'cbla { }' (defaults of its kind) or write start = prescribed.", _span_of(ent, "start"))
        if start == "prescribed" and "prescribed" not in ent.sections:
            self.err("E310", f"Node {ent.name} starts with prescribed but has no 'prescribed {{ }}' block.",
                     "Add its rules in 'prescribed { }' or write start = cbla.", _span_of(ent, "start"))
        if start == "hybrid" and (cbla is None or "prescribed" not in ent.sections
                                  or not ent.sections["prescribed"].rules):
            self.err("E310", f"Node {ent.name} starts with hybrid but has no "
                             + ("'cbla { }' block." if cbla is None and "prescribed" in ent.sections
                                else "'when' rule in a 'prescribed { }' block to react with."),
                     "A hybrid node runs CBLA with its prescribed 'when' rules as a reflex: give it 'cbla { }' "
                     "and at least one 'when' rule in 'prescribed { }', or write start = cbla.", _span_of(ent, "start"))
        if out is None or None in inputs or _FAILED in (o["inputs"], o["period"], o["samples"]):
            return
        self.out.nodes[ent.name] = CheckedNode(ent, kind, out[0], out[1], inputs, cbla, pres, start)

    def output(self, ent: Entity, value, period, writers) -> tuple[str, str | None] | None:
        if value is _FAILED:
            return None
        refs = value.items if hasattr(value, "items") and not isinstance(value, RefVal) else (value,)
        if len(refs) != 1 or not isinstance(refs[0], RefVal):
            self.err("E303", f"Node {ent.name} must have exactly one output, not {len(refs)}.",
                     "Split it into one node per actuator (thesis 3.2.1); link the nodes if they should share what they learn.",
                     ent.props["output"].span)
            return None
        ref = refs[0]
        t = self.bind(ref, devices.names("output", *WRITERS), f"the output of node {ent.name}")
        if t is None:
            return None
        if t.entity.kind in WRITERS:
            channel, driver = self.out.driver_channels.get(t.entity.name), t.entity.name
            if channel is None:
                return None
            writers.setdefault(f"driver:{driver}", []).append((ent.name, ref.span))
        else:
            channel, driver = t.entity.name, None
            writers.setdefault(channel, []).append((ent.name, ref.span))
            kind = devices.kind(t.entity.kind)
            if not kind.direct:
                self.err("E305", f"Node {ent.name} drives the {kind.title} {channel} directly.",
                         f"Drive it through {_article(kind.driver)}, which keeps it within its limits.", ref.span)
                return None
        kind = devices.kind(self.r.entities[channel].kind)
        if kind.min_node_period is not None and period is not _FAILED:
            safe = kind.min_node_period(self.out.opts[channel])
            if safe is not None and safe is not _FAILED and period < safe:
                span = ent.props["period"].span if "period" in ent.props else ent.name_span
                self.err("E304", f"Node {ent.name} has a period of {period:g} s, shorter than the {safe:g} s its "
                                 f"{kind.title} {channel} needs.",
                         f"Make the period at least {safe:g} s (or lower the {kind.title}'s min_period if it is rated "
                         "for it).", span)
        return channel, driver

    def cbla(self, ent: Entity, kind: str, sec: RSection | None, profile: RSection | None) -> dict[str, Any] | None:
        """The node's CBLA parameters: its kind's defaults, its cbla block, the profile's settings.

        Nodes of one template have the same block (the same values), so a clean
        result is made once and shared by all of them (read, never changed); a
        node whose parameters have a problem is checked on its own, to name it."""
        props: list[RProp] = list(sec.props.values()) if sec else []
        key = (kind, id(profile), tuple((p.key, id(p.value)) for p in props))
        hit = self.cbla_sets.get(key)
        if hit is not None and hit[1] is profile and all(a is p.value for a, p in zip(hit[0], props)):
            return hit[2]
        values = self._cbla(ent, kind, sec, props, profile)
        if values is not None:
            self.cbla_sets[key] = ([p.value for p in props], profile, values)
        return values

    def _cbla(self, ent: Entity, kind: str, sec: RSection | None, props: list[RProp],
              profile: RSection | None) -> dict[str, Any] | None:
        params = Params(kind)
        bad = False
        for p in props:
            try:
                params.apply(p)
            except OptionError as exc:
                self.oerr(exc)
                bad = True
        if profile is not None:
            for p in list(profile.props.values()) + list(profile.sections[kind].props.values() if kind in profile.sections else ()):
                try:
                    params.apply(p)
                except OptionError:
                    bad = True  # reported once by profiles()
        if bad:
            return None
        problems = params.cross_check()
        for exc in problems:
            self.err(exc.code, exc.message, exc.hint, exc.span or (sec.span if sec else ent.name_span))
        return None if problems else params.values

    def activity(self, ent: Entity) -> None:
        o = self.out.opts[ent.name]
        if ent.cluster is None:
            self.err("E210", f"Activity node {ent.name} is not inside a cluster.", "Declare it in the cluster whose outputs it counts.", ent.span)
            return
        other = self.activity_of.setdefault(ent.cluster, ent.name)
        if other != ent.name:
            self.err("E206", f"Cluster {ent.cluster} has two activity nodes ({other} and {ent.name}).", "Keep one.", ent.name_span)
            return
        if o["counts"] is _FAILED:
            return
        if o["counts"] is None:
            counted = tuple(sorted(self.big_outputs().get(ent.cluster, ())))
        else:
            chans = []
            for ref in o["counts"]:
                t = self.bind(ref, devices.names("output", "node", *WRITERS), "what an activity node counts")
                if t is None:
                    continue
                if t.entity.kind == "node":
                    n = self.out.nodes.get(t.entity.name)
                    chans.append(n.output if n else None)
                elif t.entity.kind in WRITERS:
                    chans.append(self.out.driver_channels.get(t.entity.name))
                else:
                    chans.append(t.entity.name)
            if None in chans:
                return
            counted = tuple(chans)
        lo, hi = o["clamp"] if o["clamp"] is not _FAILED else (0.0, 1.0)
        if not (0 <= lo and hi <= 1):
            self.err("E307", f"'clamp' of {ent.name} must lie within 0..1.", "Probabilities are 0..1.", ent.props["clamp"].span)
        self.out.activities[ent.name] = counted

    def big_outputs(self) -> dict[str | None, list[str]]:
        """The big outputs (high-power LEDs, SMA wires: a kind's ``big``) the nodes of each cluster drive (built once)."""
        if self._big_outputs is None:
            self._big_outputs = {}
            for n in self.out.nodes.values():
                if devices.kind(self.r.entities[n.output].kind).big:
                    self._big_outputs.setdefault(n.entity.cluster, []).append(n.output)
        return self._big_outputs

    def link_checks(self) -> None:
        """Every link set is checked; only the chosen one goes into the graph."""
        chosen = self.out.link_set
        seen: dict[str, set[tuple[str, str]]] = {}
        for lk in self.r.links:
            src, dst = self.node_name(lk.source), self.node_name(lk.destination)
            if src is None or dst is None:
                continue
            pairs = seen.setdefault(lk.link_set, set())
            if src == dst:
                self.err("E312", f"Node {src} is linked to itself.", "A link joins two different nodes; remove this one.", lk.span)
            elif (src, dst) in pairs:
                self.diags.append(warning("W302", f"The link {src} -> {dst} appears twice in link set {lk.link_set}.",
                                          "Remove the repeat.", lk.span))
            else:
                pairs.add((src, dst))
                if lk.link_set == chosen:
                    self.out.links.append((src, dst, lk.span))
        nodes = sorted(e.name for e in self.r.entities.values() if e.kind == "node")
        randomised: set[str] = set()
        for g in self.r.generators:
            call = g.call
            try:
                count, seed = self.random_request(call)
            except OptionError as exc:
                self.oerr(exc)
                continue
            if g.link_set in randomised:
                self.err("E206", f"Link set {g.link_set} has two random(...) requests.", "Keep one.", call.span)
                continue
            randomised.add(g.link_set)
            generated = random_links(nodes, count, seed)
            if generated is None:
                n = len(nodes)
                lo, hi = n, min(2 * n, n * (n - 1))
                self.err("E309", f"random({count}) cannot be met with {n} nodes: every node first gets one random source, "
                         f"then the rest join distinct sources to distinct destinations, so the count must be between {lo} and {hi}.",
                         f"Ask for between {lo} and {hi} links." if n >= 2 else "Random links need at least two nodes.", call.span)
                continue
            explicit = seen.get(g.link_set, set())
            for src, dst in generated:
                if (src, dst) in explicit:
                    self.diags.append(warning("W302", f"The random link {src} -> {dst} repeats an explicit link.",
                                              "Remove the explicit one.", call.span))
                elif g.link_set == chosen:
                    self.out.links.append((src, dst, call.span))

    def sensor_counts(self) -> None:
        """A CBLA engine needs at least one sensor, and its parameters must keep the engine's rules
        that depend on the node's sensors (sculptor.cbla.params.RULES)."""
        linked: dict[str, set[str]] = {}
        for src, dst, _ in self.out.links:
            linked.setdefault(dst, set()).add(src)
        problems: dict[tuple[int, int], list] = {}  # a shared parameter set with one sensor count: one answer
        for name, n in self.out.nodes.items():
            if n.cbla is None:
                continue
            sensors = len(n.inputs) + len(linked.get(name, ()))
            span = n.entity.sections["cbla"].span if "cbla" in n.entity.sections else n.entity.name_span
            if sensors == 0:
                self.err("E310", f"CBLA node {name} has no inputs, so it has nothing to learn from.",
                         "Name a sensor in 'inputs', or link another node to it.", span)
                continue
            key = (id(n.cbla), sensors)  # the sets live as long as the checked nodes
            if key not in problems:
                problems[key] = node_problems(n.cbla, sensors)
            for problem in problems[key]:
                self.err(problem.code, f"{problem.message} in node {name}.", problem.hint, span)

    def random_request(self, call) -> tuple[int, int]:
        if len(call.args) != 1 or set(call.kwargs) - {"seed"}:
            extra = sorted(set(call.kwargs) - {"seed"})
            raise OptionError("E311" if not extra else "E209",
                              "random() takes a count and a seed." if not extra else f"random() has no option '{extra[0]}'.",
                              "Write random(111, seed = 7)." + (did_you_mean(extra[0], ["seed"]) if extra else ""), call.span)
        count = coerce(Opt("count", "int", lo=1), call.args[0])
        seed = coerce(Opt("seed", "int", lo=0), call.kwargs["seed"]) if "seed" in call.kwargs else 0
        return count, seed


class _Failed:
    """Marks an option whose value was wrong (already reported)."""

    def __repr__(self) -> str:
        return "<failed>"


_FAILED = _Failed()


def _span_of(ent: Entity, key: str) -> Span:
    """Where option `key` of `ent` was written, else the declaration's name."""
    p = ent.props.get(key)
    return p.span if p is not None else ent.name_span


def _nospan() -> Span:
    return Span("", 1, 1, 1, 1)


def _article(word: str) -> str:
    return f"{'an' if word[0] in 'aeiou' else 'a'} {word}"


_NUMBER_WORDS = {2: "two", 3: "three", 4: "four"}


def _kinds_words(kinds: tuple[str, ...]) -> str:
    """Plain words for a set of declaration kinds ("a sensor or a node")."""
    words, ks = [], set(kinds)
    for group, word in ((devices.names("input"), "a sensor"), (devices.names("output"), "an actuator"),
                        (WRITERS, f"a driver ({', '.join(WRITERS)})")):
        if set(group) <= ks:
            words.append(word)
            ks -= set(group)
    words += [_article(k) for k in kinds if k in ks and k not in READERS]
    return " or ".join(words)


def _wrong_kind_hint(kind: str, what: str) -> str:
    if kind in devices.KINDS:
        if devices.kind(kind).is_sensor:
            return "A sensor can only be read; name it in 'inputs' and write an actuator or driver instead."
        return "An actuator is written, not read; to read what another node does, name that node instead."
    if kind in WRITERS:
        return "A driver is written by a node; name the node to read its output."
    return f"Name something that fits {what}."


def check(resolved: Resolved, links: str | None = None, profile: str | None = None) -> tuple[Checked, list[Diagnostic]]:
    """Validate a resolved sculpture; the Checked result is only lowered when there are no errors."""
    c = Checker(resolved)
    out = c.run(links, profile)
    return out, c.diags


__all__ = ["check", "Checked", "CheckedNode"]
