"""Test-bed-shaped sculptures built without the compiler, for benchmarks and physics tests.

Each cluster is one board with three Fin units (two SMA wires, Fin IR
``ir_f``, scout IR ``ir_s``, accelerometer ``acc``, vibration motor
``motor``, LED pair ``leds``) and three Light units (high-power LED ``led``,
ambient light sensor ``als``), named as in examples/testbed.sculpt
(``c1.f0.sma_l``, ``c1.l2.als`` ...) and placed by :mod:`layout`.
"""

from __future__ import annotations

from sculptor.devices.base import DeviceKind

from sculptor.backends.sim.layout import default_positions
from sculptor.backends.sim.sculpture import SimDevice, SimSculpture, SmaSpec
from sculptor.devices import accelerometer, ambient_light, high_power_led, ir_proximity, led, sma_wire, vibration_motor

FIN_DEVICES = (("sma_l", sma_wire.KIND), ("sma_r", sma_wire.KIND), ("ir_f", ir_proximity.KIND),
               ("ir_s", ir_proximity.KIND), ("acc", accelerometer.KIND), ("motor", vibration_motor.KIND),
               ("leds", led.KIND))
BOTTOM = ("ir_s", "motor", "leds")
"""A Fin's scout IR, motor and LED pair hang among its fronds at the bottom ..."""
BOTTOM_DROP = 0.6
"""... this many metres below the Fin's wires, accelerometer and Fin IR."""
LIGHT_DEVICES = (("led", high_power_led.KIND), ("als", ambient_light.KIND))


def generated_testbed(clusters: int = 4, fins: int = 3, lights: int = 3) -> SimSculpture:
    """``clusters`` boards ``c1``, ``c2`` ... of ``fins`` Fin and ``lights`` Light units each."""
    plan: dict[str, list[tuple[str, tuple[tuple[str, DeviceKind], ...]]]] = {}
    for k in range(1, clusters + 1):
        board = f"c{k}"
        plan[board] = [(f"{board}.f{j}", FIN_DEVICES) for j in range(fins)]
        plan[board] += [(f"{board}.l{j}", LIGHT_DEVICES) for j in range(lights)]
    units = {b: [u for u, _ in us] for b, us in plan.items()}
    kinds = {u: {k.name for _, k in ds} for us in plan.values() for u, ds in us}
    positions = default_positions(units, kinds)
    devices = []
    for board, us in plan.items():
        for unit, ds in us:
            for short, kind in ds:
                name = f"{unit}.{short}"
                sma = SmaSpec() if kind is sma_wire.KIND else None
                x, y, z = positions[unit]
                place = (x, y, z - BOTTOM_DROP) if short in BOTTOM else (x, y, z)
                devices.append(SimDevice(name, kind.name, board, unit, place, kind.channels(name), kind.axes, sma=sma))
    return SimSculpture(tuple(devices))
