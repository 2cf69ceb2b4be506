"""A new device kind is one module: registered here (as a new kind module would be), nothing else edited.

The kinds below exist only in this test. With no other change to sculptor
they validate (with their own option, bounds and pins checked), compile,
simulate (the light sensor sees the UV lamp), wire to a board, and appear
in the docs' tables: what docs/devices.md, "Adding a device kind", promises.
"""

from __future__ import annotations

import pytest

from sculptor import devices, doctables
from sculptor.backends.sim import SimBackend
from sculptor.backends.sim.from_graph import sculpture_from_graph
from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.layout import board_layouts
from sculptor.backends.teensy.wiring import plan
from sculptor.devices.base import DeviceKind, Property
from sculptor.lang import compile_source
from sculptor.lang.schemas import options_by_name, schema
from sculptor.runtime.simulate import simulate

UV_LAMP = DeviceKind(
    name="uv_lamp", title="UV lamp", direction="output", meaning="an ultraviolet lamp; 0..1 level", units="level",
    default_range=(0.0, 1.0), board_kind="led", port_class="pwm", sim_role="light", sim_brightness=0.5,
    driver="led_driver", big=True,
    properties=(Property("wavelength", "number", 365.0, "peak wavelength in nm", lo=315, hi=400),),
)
PHOTODIODE = DeviceKind(
    name="photodiode", title="photodiode", direction="input", meaning="a photodiode; 12-bit counts", units="counts",
    default_range=(0.0, 4095.0), board_kind="als", port_class="adc", sim_role="light_sensor",
)

SOURCE = """\
board b { }
uv_lamp uv { pin = "pwm5"  wavelength = 380  position = (0, 0, 2) }
photodiode eye { pin = "A3"  position = (0, 0.1, 2) }
led_driver ramp { drives = uv  rate = 0.2 }
node glow : light { output = ramp  inputs = [eye]  prescribed { otherwise { set 100 % } } }
"""


@pytest.fixture
def new_kinds():
    for kind in (UV_LAMP, PHOTODIODE):
        devices.register(kind)
    yield
    for kind in (UV_LAMP, PHOTODIODE):
        devices.unregister(kind.name)
    schema.cache_clear()
    options_by_name.cache_clear()


def _compiled(text: str):
    result = compile_source(text, "new.sculpt")
    assert result.graph is not None, [f"{d.code} {d.message}" for d in result.diagnostics]
    return result


def test_a_registered_kind_validates_and_lowers_into_the_graph(new_kinds):
    result = _compiled(SOURCE)
    assert [d for d in result.diagnostics if d.severity == "error"] == []
    uv = next(d for d in result.graph.devices if d.name == "uv")
    eye = next(d for d in result.graph.devices if d.name == "eye")
    assert (uv.kind, uv.units, uv.range, uv.channels) == ("uv_lamp", "level", (0.0, 1.0), ("uv",))
    assert (eye.kind, eye.units, eye.range) == ("photodiode", "counts", (0.0, 4095.0))
    assert {c.name: c.direction for c in result.graph.channels} == {"uv": "output", "eye": "input"}
    assert result.graph.activities == () and result.graph.drivers[0].channel == "uv"


def test_its_own_option_pins_and_driver_are_checked_with_file_line_and_column(new_kinds):
    bad = SOURCE.replace("wavelength = 380", "wavelength = 500").replace('"A3"', '"pwm3"').replace(
        "led_driver ramp", "sma_controller ramp")
    got = {(d.code, d.span.line, d.span.col) for d in compile_source(bad, "new.sculpt").diagnostics}
    assert ("E307", 2, 41) in got  # 500 nm is outside [315, 400]
    assert ("E314", 3, 24) in got  # a photodiode sits on an analog input
    assert ("E301", 4, 32) in got  # an sma_controller does not drive a UV lamp
    typo = compile_source(SOURCE.replace("wavelength", "wavelenght"), "new.sculpt").diagnostics
    assert [(d.code, "Did you mean 'wavelength'?" in d.hint) for d in typo] == [("E209", True)]


def test_it_simulates_and_the_light_sensor_sees_the_new_lamp(new_kinds):
    graph = _compiled(SOURCE).graph
    summary = simulate(graph, SimBackend(), steps=50, seed=1)
    assert summary.node_ticks == 50 and not summary.interrupted
    backend = SimBackend()
    backend.start_sculpture(sculpture_from_graph(graph), 1)
    dark = backend.exchange("b", {"uv": 0.0}, 1.0).values["eye"]
    backend.exchange("b", {"uv": 1.0}, 2.0)
    lit = backend.exchange("b", {"uv": 1.0}, 3.0).values["eye"]
    assert lit > dark + 100  # counts: the lamp, at half a high-power LED's brightness, lights the sensor


def test_it_wires_to_the_ports_its_pins_name_with_its_board_kind(new_kinds):
    graph = _compiled(SOURCE).graph
    wiring = plan(board_layouts(graph)["b"])
    assert [(c.port, c.kind) for c in wiring.configure.ports] == [(5, p.KIND_LED), (27, p.KIND_ALS)]
    assert wiring.outputs == ("uv",) and wiring.inputs == ("eye",)


def test_it_appears_in_the_generated_docs_tables(new_kinds):
    assert "| `uv_lamp` | output | `name` | 0..1 (level) | pwm | `led_driver` |" in doctables.device_kinds()
    assert "| `wavelength` | `365` | [315, 400] | peak wavelength in nm |" in doctables.device_options("uv_lamp")
    assert "UV lamp" in doctables.driver_options()  # what a led_driver drives
