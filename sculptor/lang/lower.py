"""Lower: a checked sculpture becomes the runtime graph (sculptor.graph),
with every default materialised and the chosen link set expanded (the
thesis' Random Mode generated here from its seed)."""

from __future__ import annotations

from operator import attrgetter

from sculptor import devices as kinds
from sculptor import graph as g
from sculptor.devices.drivers import DRIVERS
from sculptor.lang.check import Checked


def lower(c: Checked) -> g.Graph:
    r = c.resolved
    ents = r.entities
    opts = c.opts

    boards = [g.Board(e.name, e.cluster, opts[e.name]["model"], opts[e.name]["serial"], opts[e.name]["port"],
                      opts[e.name]["protocol"], e.span, c.ceilings[e.name]) for e in ents.values() if e.kind == "board"]
    devices, channels = [], []
    for e in ents.values():
        kind = kinds.KINDS.get(e.kind)
        if kind is None:
            continue
        o = opts[e.name]
        lo, hi = o["range"]
        names = kind.channels(e.name)
        for ch, axis in zip(names, kind.axes or (None,)):
            channels.append(g.Channel(ch, e.name, kind.direction, axis, (lo, hi)))
        own = kind.lowered(o) if kind.lowered else {}
        devices.append(g.Device(e.name, e.kind, c.boards[e.name], o["pin"], o["address"], (lo, hi), kind.units,
                                o["position"], own.get("sma"), names, e.span))
    drivers = []
    for e in ents.values():
        driver = DRIVERS.get(e.kind)
        if driver is None:
            continue
        o = opts[e.name]
        drivers.append(g.Driver(e.name, e.kind, c.driver_channels[e.name], {p.name: o[p.name] for p in driver.properties},
                                e.span))

    node_names = sorted(c.nodes)
    links = [g.Link(s, d, c.link_set, sp) for s, d, sp in c.links]
    linked: dict[str, list[str]] = {}
    for lk in links:
        linked.setdefault(lk.destination, []).append(f"node:{lk.source}")

    positions = {d.name: d.position for d in devices}
    nodes = []
    for name in node_names:
        n = c.nodes[name]
        o = opts[name]
        position = o["position"] or positions.get(n.output)
        nodes.append(g.Node(name, n.entity.cluster, n.kind, float(o["period"]), o["samples"], n.output, n.driver,
                            n.inputs, tuple(sorted(set(linked.get(name, ())))), n.cbla, n.prescribed, n.start,
                            position, n.entity.span))

    activities = []
    for name, counted in c.activities.items():
        e, o = ents[name], opts[name]
        activities.append(g.ClusterActivity(name, e.cluster, counted, o["active_above"], o["peak"], float(o["mean"]),
                                            float(o["sigma"]), o["clamp"], e.span))
    members: dict[str | None, tuple[list[str], list[str], list[str]]] = {}
    for kind, items in enumerate((boards, nodes, activities)):
        for x in items:
            members.setdefault(x.cluster, ([], [], []))[kind].append(x.name)
    clusters = []
    for e in ents.values():
        if e.kind == "cluster":
            in_boards, in_nodes, act = members.get(e.name, ([], [], []))
            clusters.append(g.Cluster(e.name, tuple(sorted(in_boards)), tuple(in_nodes), act[0] if act else None, e.span))

    def by_name(items):
        return tuple(sorted(items, key=attrgetter("name")))

    return g.Graph(
        sculpture=r.sculpture,
        boards=by_name(boards),
        devices=by_name(devices),
        channels=by_name(channels),
        drivers=by_name(drivers),
        nodes=tuple(nodes),
        activities=by_name(activities),
        links=tuple(sorted(links, key=attrgetter("destination", "source"))),
        clusters=by_name(clusters),
        link_set=c.link_set,
        link_sets=tuple(r.link_sets),
        profile=c.profile,
        profiles=tuple(r.profiles),
    )
