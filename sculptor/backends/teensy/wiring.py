"""From the pins a `.sculpt` file names to the protocol's numbered ports.

A designer writes the Teensy pin an actuator or sensor is soldered to
(``pin = 3``, ``pin = 14 + j``); the protocol addresses numbered ports
(docs/protocol.md "Device kinds and ports"). The Control Module wiring
below translates one into the other; ``port:N`` names a port directly for
other boards. Every port is then checked against the port map the board
itself reports in IDENTIFY, so a wrong pin is caught on connect, named, and
never driven.
"""

from __future__ import annotations

from dataclasses import dataclass

from sculptor import devices
from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.errors import HardwareError
from sculptor.backends.teensy.layout import BoardLayout, Slot
from sculptor.devices import board as board_ports
from sculptor.devices.board import PIN_HINT
from sculptor.safety.ceilings import BOUNDS, DEFAULT_CEILINGS, LANGUAGE_OPTIONS, Ceilings


def kind_code(kind: str) -> int:
    """The protocol's code for a device kind (its ``board_kind``, docs/protocol.md)."""
    return p.KIND_NAMES.index(devices.kind(kind).board_kind)


@dataclass(frozen=True)
class Wiring:
    """A board's configuration and the channel of every wire position."""

    configure: p.Configure
    outputs: tuple[str, ...]  # channel of each WRITE value, in port order
    inputs: tuple[str, ...]  # channel of each INPUTS word, in port order
    input_layout: tuple[tuple[int, int, int], ...]
    safe_levels: tuple[int, ...]
    devices: tuple[str, ...]  # device on each configured port, in configure.ports order
    ceilings: Ceilings = DEFAULT_CEILINGS  # the board's declared ones: what the simulator limits its wires with


def port_of(slot: Slot) -> int | None:
    """The protocol port for a slot's pin label (sculptor.devices.board), or None when it names none."""
    return board_ports.port_of(slot.pin, devices.kind(slot.kind).port_class)


def _port_config(slot: Slot, port: int, ceilings: Ceilings) -> p.PortConfig:
    """A port's configuration: an SMA wire's declared on-time and cool-down and its board's declared duty,
    the limits the simulator applies (the compiler made sure they only tighten the declared ceilings; the
    board refuses them if they loosen its own)."""
    kind = kind_code(slot.kind)
    if kind != p.KIND_SMA or slot.sma is None:
        return p.PortConfig(port, kind)
    limits = ceilings.for_wire(slot.sma.max_on_time, slot.sma.cooldown)
    return p.PortConfig(port, kind, min(limits.max_on_ms, 0xFFFF), limits.min_cool_ms, limits.duty_permille)


def plan(layout: BoardLayout, host_timeout_ms: int = 200) -> Wiring:
    """Give every device of a board its port and build the board's configuration.

    Raises :class:`HardwareError` naming the device and pin when a pin names
    no port or two devices share one. Needs no board: a wrong pin is found
    before anything is opened.
    """
    board = layout.board.name
    ports: dict[str, int] = {}
    owner: dict[int, str] = {}
    slots = {s.device: s for s in layout.outputs + layout.inputs}
    for slot in slots.values():
        port = port_of(slot)
        where = f"device {slot.device} ({slot.kind}, pin {slot.pin}) on board {board}"
        if port is None:
            raise HardwareError(f"{where}: the pin names no port of the board", PIN_HINT)
        if port in owner:
            raise HardwareError(f"{where}: port {port} is already used by {owner[port]}", PIN_HINT)
        owner[port], ports[slot.device] = slot.device, port
    ceilings = layout.board.ceilings
    configs = tuple(sorted((_port_config(slots[d], port, ceilings) for d, port in ports.items()), key=lambda c: c.port))
    configure = p.Configure(host_timeout_ms=host_timeout_ms, ports=configs)
    axis_order = {None: 0, "x": 0, "y": 1, "z": 2}
    outputs = tuple(s.channel for s in sorted(layout.outputs, key=lambda s: ports[s.device]))
    inputs = tuple(s.channel for s in sorted(layout.inputs, key=lambda s: (ports[s.device], axis_order[s.axis])))
    devices = tuple(owner[c.port] for c in configs)
    return Wiring(configure, outputs, inputs, tuple(p.input_layout(configure)), (0,) * len(outputs), devices, ceilings)


def check_ports(board: str, wiring: Wiring, identity: p.Identify) -> None:
    """Refuse a configuration the board's own port map cannot take, naming the port."""
    for config, device in zip(wiring.configure.ports, wiring.devices):
        if config.port >= len(identity.ports) or not identity.ports[config.port].supports(config.kind):
            raise HardwareError(
                f"device {device} on board {board} ({identity.board_id}): the board's port {config.port} "
                f"cannot take a {p.KIND_NAMES[config.kind]} (the board reports {len(identity.ports)} ports)",
                PIN_HINT,
            )


def board_layout(wiring: Wiring, ceilings: Ceilings) -> p.LayoutSet:
    """The layout a board needs for this wiring: output ports without an SMA wire free, every other limited."""
    free = sum(1 << c.port for c in wiring.configure.ports if c.kind in p.OUTPUT_KINDS and c.kind != p.KIND_SMA)
    return p.LayoutSet(0, free, ceilings.max_on_ms, ceilings.min_cool_ms, ceilings.duty_permille, ceilings.window_ms)


LAYOUT_HINT = ("write the board's layout from the .sculpt file: sculptor layout write -f FILE.sculpt (it lists the "
               "ports it frees of SMA limits and asks first; docs/hardware.md)")


def check_layout(board: str, wiring: Wiring, layout: p.Layout) -> tuple[str, ...]:
    """Refuse a wiring the board's own layout contradicts; warn of where the board will not do as simulated.

    Raises :class:`HardwareError` for an SMA wire on a port the layout marks
    free, or declared limits (on-time, cool-down, duty) looser than the
    board's ceilings (the board would refuse the configuration). Returns
    warnings when outputs that are no SMA wire sit on limited ports (the board
    cuts them like wires), when the board's duty window is not the declared
    one (a host cannot change it: the simulator counts the duty over another
    window than the board), and when the board's stored layout is damaged.
    """
    warnings = []
    if layout.source == p.LAYOUT_DAMAGED:
        warnings.append(f"board {board}'s stored layout is damaged (a write was cut short), so it limits every "
                        f"output port with its default ceilings; {LAYOUT_HINT}")
    limited = []
    for config, device in zip(wiring.configure.ports, wiring.devices):
        if config.kind not in p.OUTPUT_KINDS:
            continue
        if config.kind == p.KIND_SMA and layout.free(config.port):
            raise HardwareError(
                f"device {device} (sma_wire) is on port {config.port}, which board {board}'s layout marks free "
                "of SMA limits: the board refuses to drive a wire there", LAYOUT_HINT)
        if config.kind == p.KIND_SMA:
            ceiling = layout.ceilings.looser(config.max_on_ms or layout.max_on_ms, config.min_cool_ms or layout.min_cool_ms,
                                             config.duty_permille or layout.duty_permille)
            if ceiling is not None:
                unit = BOUNDS[ceiling][2]
                raise HardwareError(
                    f"device {device}'s limits ({config.max_on_ms} ms on, {config.min_cool_ms} ms cool-down, "
                    f"{config.duty_permille} permille duty) are looser than board {board}'s ceiling {ceiling} = "
                    f"{getattr(layout, ceiling)} {unit}",
                    f"declare the board's real ceilings in the .sculpt file ({LANGUAGE_OPTIONS[ceiling]}), or "
                    + LAYOUT_HINT)
        elif not layout.free(config.port):
            limited.append(f"{device} (port {config.port})")
    c = layout.ceilings
    if limited:
        warnings.append(f"board {board}'s layout limits {', '.join(limited)} like SMA wires: at most "
                        f"{c.max_on_ms / 1000:g} s at full power, then {c.min_cool_ms / 1000:g} s off; {LAYOUT_HINT}")
    wires = any(not layout.free(config.port) for config in wiring.configure.ports if config.kind in p.OUTPUT_KINDS)
    if wires and c.window_ms != wiring.ceilings.window_ms:
        warnings.append(f"board {board}'s layout counts the SMA duty over {c.window_ms / 1000:g} s, the file declares "
                        f"{wiring.ceilings.window_ms / 1000:g} s ({LANGUAGE_OPTIONS['window_ms']}): the board will cut "
                        f"its wires otherwise than the simulator; declare the board's real ceilings, or {LAYOUT_HINT}")
    return tuple(warnings)
