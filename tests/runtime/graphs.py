"""Small runtime graphs built straight from sculptor.graph's dataclasses (no compiler needed)."""

from __future__ import annotations

from sculptor.cbla import DEFAULTS_BY_KIND
from sculptor.graph import (
    Action,
    Board,
    Channel,
    Cluster,
    Compare,
    Device,
    Driver,
    Graph,
    Node,
    Prescribed,
    Rule,
    SmaLimits,
    Trigger,
)

IR_RANGE = (0.0, 4095.0)
SMA = SmaLimits(max_on_time=2.0, cooldown=10.0, max_level=0.4, min_period=0.5)


def _device(name, kind, board, channels, rng=IR_RANGE, units="counts", sma=None):
    return Device(name, kind, board, None, None, rng, units, None, sma, channels)


def light_unit(prefix: str, board: str):
    """A Light unit: LED + ambient light sensor + its own IR, one node driving the LED."""
    devices = [
        _device(f"{prefix}.led", "high_power_led", board, (f"{prefix}.led",), (0.0, 1.0), "level"),
        _device(f"{prefix}.als", "ambient_light", board, (f"{prefix}.als",)),
        _device(f"{prefix}.ir", "ir_proximity", board, (f"{prefix}.ir",)),
    ]
    channels = [
        Channel(f"{prefix}.led", f"{prefix}.led", "output", None, (0.0, 1.0)),
        Channel(f"{prefix}.als", f"{prefix}.als", "input", None, IR_RANGE),
        Channel(f"{prefix}.ir", f"{prefix}.ir", "input", None, IR_RANGE),
    ]
    drivers = [Driver(f"{prefix}.led.driver", "led_driver", f"{prefix}.led", {"rate": 0.05})]
    rules = Prescribed(
        rules=(
            Rule(
                Trigger(on=(Compare(f"{prefix}.ir", ">", 1000.0),), off=(Compare(f"{prefix}.ir", "<", 800.0),)),
                Action("set", 1.0, hold=3.0),
                (),
            ),
        ),
        otherwise=Action("set", 0.0),
        random=None,
    )
    return devices, channels, drivers, (f"{prefix}.als", f"{prefix}.ir"), f"{prefix}.led", f"{prefix}.led.driver", rules


def fin_unit(prefix: str, board: str):
    """A Half-Fin: one SMA wire through an SMA controller, sensing its IR."""
    devices = [
        _device(f"{prefix}.sma", "sma_wire", board, (f"{prefix}.sma",), (0.0, 1.0), "level", SMA),
        _device(f"{prefix}.ir_f", "ir_proximity", board, (f"{prefix}.ir_f",)),
    ]
    channels = [
        Channel(f"{prefix}.sma", f"{prefix}.sma", "output", None, (0.0, 1.0)),
        Channel(f"{prefix}.ir_f", f"{prefix}.ir_f", "input", None, IR_RANGE),
    ]
    params = {"k_heat": 1.0, "k_cool": 0.22, "kp": 12.0, "ki": 0.0001, "max_level": 0.4}
    drivers = [Driver(f"{prefix}.sma.driver", "sma_controller", f"{prefix}.sma", params)]
    rules = Prescribed(
        rules=(
            Rule(
                Trigger(on=(Compare(f"{prefix}.ir_f", ">", 1000.0),), off=(Compare(f"{prefix}.ir_f", "<", 800.0),)),
                Action("set", 1.0),
                (),
            ),
        ),
        otherwise=Action("set", 0.0),
        random=None,
    )
    return devices, channels, drivers, (f"{prefix}.ir_f",), f"{prefix}.sma", f"{prefix}.sma.driver", rules


def small_graph(
    clusters: int = 1,
    lights: int = 1,
    fins: int = 1,
    cbla: bool = True,
    prescribed: bool = True,
    start_engine: str = "cbla",
    link_lights: bool = False,
    light_period: float = 1.0,
    fin_period: float = 5.0,
    sma_driver: bool = True,
) -> Graph:
    """``clusters`` clusters of ``lights`` Light and ``fins`` Half-Fin nodes, one board each."""
    boards, devices, channels, drivers, nodes, cluster_list = [], [], [], [], [], []
    for c in range(1, clusters + 1):
        board = f"c{c}.board"
        boards.append(Board(board, f"c{c}", "teensy3.2", None, None, 1))
        names = []
        units = [("light", f"c{c}.l{j}", light_unit, light_period) for j in range(lights)]
        units += [("half_fin", f"c{c}.f{j}", fin_unit, fin_period) for j in range(fins)]
        for kind, prefix, build, period in units:
            devs, chans, drvs, inputs, output, driver, rules = build(prefix, board)
            if kind == "half_fin" and not sma_driver:  # the node writes the wire directly
                drvs, driver = [], None
            devices += devs
            channels += chans
            drivers += drvs
            name = f"{prefix}.{kind}"
            names.append(name)
            nodes.append(
                Node(
                    name=name,
                    cluster=f"c{c}",
                    kind=kind,
                    period=period,
                    samples=5,
                    output=output,
                    driver=driver,
                    inputs=inputs,
                    linked=(),
                    cbla=dict(DEFAULTS_BY_KIND[kind]) if cbla else None,
                    prescribed=rules if prescribed else None,
                    start_engine=start_engine,
                    position=None,
                )
            )
        cluster_list.append(Cluster(f"c{c}", (board,), tuple(names), None))
    if link_lights:  # every node also reads the first node's output as a virtual input
        first = nodes[0].name
        nodes = [nodes[0]] + [
            Node(**{**n.__dict__, "linked": (f"node:{first}",)}) for n in nodes[1:]
        ]
    return Graph(
        sculpture="small",
        boards=tuple(boards),
        devices=tuple(devices),
        channels=tuple(channels),
        drivers=tuple(drivers),
        nodes=tuple(nodes),
        activities=(),
        links=(),
        clusters=tuple(cluster_list),
        link_set=None,
        link_sets=(),
        profile=None,
        profiles=(),
    )
