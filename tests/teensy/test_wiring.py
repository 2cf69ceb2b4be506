"""Pin labels of a .sculpt file to protocol ports, and the refusals that name the device."""

import dataclasses

import pytest

from sculptor.backends.teensy.errors import HardwareError
from sculptor.backends.teensy.layout import board_layouts
from sculptor.backends.teensy.wiring import plan, port_of
from sculptor.backends.teensy.layout import Slot

from .hostfw import board_graph


@pytest.mark.parametrize(
    "kind, pin, port",
    [
        ("led", "pwm0", 0), ("sma_wire", "pwm23", 23), ("led", "3", 0), ("led", "32", 7), ("led", "pca:0", 8),
        ("vibration_motor", "pca15", 23), ("led", "port:5", 5), ("ir_proximity", "A0", 24),
        ("ambient_light", "A11", 35), ("ir_proximity", "14", 24), ("ir_proximity", "23", 33),
        ("accelerometer", "mux0", 36), ("accelerometer", "5", 41),
    ],
)
def test_pin_labels_name_ports(kind, pin, port):
    assert port_of(Slot("c", "d", kind, pin, None)) == port


@pytest.mark.parametrize(
    "kind, pin",
    [("led", "pwm24"), ("led", "7"), ("led", "A0"), ("led", "pca:16"), ("ir_proximity", "A12"),
     ("ir_proximity", "13"), ("ir_proximity", "pwm0"), ("accelerometer", "mux6"), ("led", None)],
)
def test_pins_without_a_port_are_none(kind, pin):
    assert port_of(Slot("c", "d", kind, pin, None)) is None


def test_plan_orders_the_wire_by_port_and_keeps_declared_sma_limits():
    w = plan(board_layouts(board_graph("/dev/null"))["b0"])
    assert w.outputs == ("b0.led", "b0.sma")
    assert w.inputs == ("b0.ir", "b0.als", "b0.acc.x", "b0.acc.y", "b0.acc.z")
    sma = next(c for c in w.configure.ports if c.port == 8)
    assert (sma.max_on_ms, sma.min_cool_ms, sma.duty_permille) == (2000, 10000, 200)  # the duty: the board's declared


def test_two_devices_on_one_port_are_refused_by_name():
    import dataclasses

    g = board_graph("/dev/null")
    clash = dataclasses.replace(g.devices[1], pin="pwm0")  # the SMA onto the LED's port
    g = dataclasses.replace(g, devices=(g.devices[0], clash) + g.devices[2:])
    with pytest.raises(HardwareError, match="b0.sma .* port 0 is already used by b0.led"):
        plan(board_layouts(g)["b0"])


def test_a_board_layout_unlike_the_declared_ceilings_is_refused_or_warned_of():
    # review 17, finding 7: the simulator limits the wires with the declared duty and window, the board with its layout's
    from sculptor.backends.teensy import protocol as p
    from sculptor.backends.teensy.wiring import check_layout

    wiring = plan(board_layouts(board_graph("/dev/null"))["b0"])
    d = wiring.ceilings
    same = p.Layout(p.LAYOUT_STORED, 1 << 0, d.max_on_ms, d.min_cool_ms, d.duty_permille, d.window_ms)
    assert check_layout("b0", wiring, same) == ()
    looser = dataclasses.replace(same, duty_permille=d.duty_permille + 50)
    assert check_layout("b0", wiring, looser) == ()  # the board is told the declared duty: it holds to it
    with pytest.raises(HardwareError, match="duty_permille = 100 permille") as refused:
        check_layout("b0", wiring, dataclasses.replace(same, duty_permille=100))  # the board would refuse the duty
    assert "sma_duty" in refused.value.hint
    [warning] = check_layout("b0", wiring, dataclasses.replace(same, window_ms=5000))
    assert "over 5 s, the file declares 20 s (sma_window)" in warning
    [warning] = check_layout("b0", wiring, dataclasses.replace(same, source=p.LAYOUT_DAMAGED))
    assert "stored layout is damaged" in warning and "sculptor layout write -f" in warning
