"""Test-bed-shaped runtime graphs of any size, built without the compiler (for benchmarks).

Each cluster is one board with the thesis' 15 CBLA nodes (facts file, "The
four-cluster test bed"): per Fin j two Half-Fin nodes (one SMA wire each,
sensing the Fin IR and accelerometer x, y), two Reflex nodes (vibration
motor and LED pair, sensing the scout IR), and one Light node per Light
unit; the 24 Spatial links inside the cluster; a cluster activity node.
Names follow examples/testbed.sculpt (``c1.f0.sma_l``, ``c1.l2.als``).
"""

from __future__ import annotations

from sculptor.cbla import DEFAULTS_BY_KIND
from sculptor.graph import (
    Action, Board, Channel, Cluster, ClusterActivity, Compare, Device, Driver, Graph, Node,
    Prescribed, RandomActivation, Rule, SmaLimits, Trigger,
)

COUNTS = (0.0, 4095.0)
SMA = SmaLimits(max_on_time=2.0, cooldown=10.0, max_level=0.6, min_period=5.0)
SMA_PARAMS = {"k_heat": 1.0, "k_cool": 0.22, "kp": 12.0, "ki": 0.0001, "max_level": 0.6}
OFF = Action("set", 0.0)


def _on(sensor: str, level: float = 1.0, **kw) -> Rule:
    trig = Trigger(on=(Compare(sensor, ">", 1000.0),), off=(Compare(sensor, "<", 800.0),))
    return Rule(trig, Action("set" if "on_time" not in kw else "pulse", level, **kw), ())


def _cluster(k: int, fins: int, lights: int):
    c, board = f"c{k}", f"c{k}.board"
    devices, channels, drivers, nodes = [], [], [], []

    def device(name, kind, rng=COUNTS, units="counts", axes=(), sma=None):
        chans = tuple(f"{name}.{a}" for a in axes) or (name,)
        devices.append(Device(name, kind, board, None, None, rng, units, None, sma, chans))
        direction = "input" if kind in ("ir_proximity", "accelerometer", "ambient_light") else "output"
        for ch, ax in zip(chans, axes or (None,)):
            channels.append(Channel(ch, name, direction, ax, rng))

    def node(name, kind, period, samples, output, driver, inputs, prescribed):
        nodes.append(Node(name, c, kind, period, samples, output, driver, tuple(inputs), (),
                          dict(DEFAULTS_BY_KIND[kind]), prescribed, "cbla", None))

    for j in range(fins):
        f = f"{c}.f{j}"
        for side in ("l", "r"):
            device(f"{f}.sma_{side}", "sma_wire", (0.0, 1.0), "level", sma=SMA)
            drivers.append(Driver(f"{f}.sma_{side}.ctl", "sma_controller", f"{f}.sma_{side}", dict(SMA_PARAMS)))
        device(f"{f}.ir_f", "ir_proximity")
        device(f"{f}.ir_s", "ir_proximity")
        device(f"{f}.acc", "accelerometer", (-2.0, 2.0), "g", axes=("x", "y", "z"))
        device(f"{f}.motor", "vibration_motor", (0.0, 1.0), "level")
        device(f"{f}.led", "led", (0.0, 1.0), "level")
        for out in ("motor", "led"):
            drivers.append(Driver(f"{f}.{out}.drv", "led_driver", f"{f}.{out}", {"rate": 0.1}))
        fin_in = (f"{f}.ir_f", f"{f}.acc.x", f"{f}.acc.y")
        for side in ("l", "r"):
            node(f"{f}.hf_{side}", "half_fin", 5.0, 20, f"{f}.sma_{side}", f"{f}.sma_{side}.ctl", fin_in,
                 Prescribed((_on(f"{f}.ir_f"),), OFF, None))
        for out in ("motor", "led"):
            node(f"{f}.rx_{out[0]}", "reflex", 0.5, 5, f"{f}.{out}", f"{f}.{out}.drv", (f"{f}.ir_s",),
                 Prescribed((_on(f"{f}.ir_s", on_time=1.0, off_time=1.0),), OFF, None))
    for j in range(lights):
        u = f"{c}.l{j}"
        device(f"{u}.led", "high_power_led", (0.0, 1.0), "level")
        device(f"{u}.als", "ambient_light")
        drivers.append(Driver(f"{u}.led.drv", "led_driver", f"{u}.led", {"rate": 0.05}))
        fin_ir = f"{c}.f{j % max(fins, 1)}.ir_f"
        rand = RandomActivation(1.0, None, Action("set", 1.0, hold=3.0), (), 0.05)
        node(f"{u}.light", "light", 1.0, 15, f"{u}.led", f"{u}.led.drv", (f"{u}.als",) if not fins else (f"{u}.als", fin_ir),
             Prescribed((_on(fin_ir, hold=3.0),), OFF, rand))
    counted = tuple(f"{c}.l{j}.led" for j in range(lights)) + tuple(
        f"{c}.f{j}.sma_{s}" for j in range(fins) for s in ("l", "r"))
    activity = ClusterActivity(f"{c}.activity", c, counted, 0.5, 0.5, 4.5, 0.9, (0.0, 0.5))
    cluster = Cluster(c, (board,), tuple(n.name for n in nodes), activity.name)
    return Board(board, c, "teensy3.2", None, None, 1), devices, channels, drivers, nodes, activity, cluster


def _spatial(nodes: list[Node], k: int, fins: int) -> list[Node]:
    """The 24 Spatial links inside cluster ``k`` (facts file), as ``linked`` virtual inputs."""
    if fins != 3:
        return nodes
    c = f"c{k}"
    src: dict[str, list[str]] = {}
    for j in range(3):
        f, nxt, prv = f"{c}.f{j}", f"{c}.f{(j + 1) % 3}", f"{c}.f{(j - 1) % 3}"
        light = f"{c}.l{j}.light"
        src[light] = [f"{f}.rx_m", f"{f}.rx_l"]
        src[f"{f}.hf_l"] = [f"{f}.rx_l"]
        src[f"{f}.hf_r"] = [f"{nxt}.rx_m"]
        src[f"{f}.rx_l"] = [f"{f}.hf_l", light]
        src[f"{f}.rx_m"] = [f"{prv}.hf_r", light]
    names = {n.name for n in nodes}
    return [
        Node(**{**n.__dict__, "linked": tuple(sorted(f"node:{s}" for s in src.get(n.name, ()) if s in names))})
        for n in nodes
    ]


def testbed_graph(clusters: int = 4, fins: int = 3, lights: int = 3) -> Graph:
    """A sculpture of ``clusters`` test-bed clusters (15 nodes each with the defaults; 4 clusters = 60 nodes)."""
    parts = [_cluster(k, fins, lights) for k in range(1, clusters + 1)]
    nodes = [n for k, p in enumerate(parts, 1) for n in _spatial(p[4], k, fins)]
    return Graph(
        sculpture=f"testbed-{clusters}",
        boards=tuple(p[0] for p in parts),
        devices=tuple(d for p in parts for d in p[1]),
        channels=tuple(ch for p in parts for ch in p[2]),
        drivers=tuple(d for p in parts for d in p[3]),
        nodes=tuple(nodes),
        activities=tuple(p[5] for p in parts),
        links=(),
        clusters=tuple(p[6] for p in parts),
        link_set="spatial",
        link_sets=("spatial",),
        profile=None,
        profiles=(),
    )
