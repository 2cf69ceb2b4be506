"""Every device kind module is complete: each part of sculptor that reads a kind finds what it needs.

A kind is one module of sculptor/devices (docs/devices.md); these tests fail
when a module leaves out a part (a title, a driver for an actuator, a board
kind the protocol knows, a role the physics models, a documented example) or
gives one that does not fit the rest.
"""

from __future__ import annotations

import importlib
import math
from pathlib import Path

import pytest

from sculptor import devices
from sculptor.backends.sim.physics import ROLES
from sculptor.backends.teensy import protocol as p
from sculptor.devices import board
from sculptor.devices.base import Property
from sculptor.devices.drivers import DRIVERS, READERS, WRITERS
from sculptor.lang.options import TYPES

REPO = Path(__file__).resolve().parents[2]
KINDS = list(devices.KINDS.values())
TYPED_PROPERTIES = [(k.name, prop) for k in KINDS for prop in devices.DEVICE_PROPERTIES + k.properties] + [
    (d.name, prop) for d in DRIVERS.values() for prop in d.options]


@pytest.mark.parametrize("module", devices.MODULES)
def test_every_kind_module_defines_its_kind_under_its_own_name(module: str):
    kind = importlib.import_module(f"sculptor.devices.{module}").KIND
    assert kind.name == module and devices.KINDS[module] is kind
    assert importlib.import_module(f"sculptor.devices.{module}").__doc__.startswith(f"``{module}``")


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: k.name)
def test_every_kind_has_what_the_compiler_the_docs_and_the_editor_read(kind):
    assert kind.title and kind.meaning and kind.units
    assert kind.direction in ("input", "output")
    lo, hi = kind.default_range
    assert math.isfinite(lo) and math.isfinite(hi) and lo < hi
    assert len(set(kind.axes)) == len(kind.axes)
    assert {prop.name for prop in kind.properties}.isdisjoint(prop.name for prop in devices.DEVICE_PROPERTIES)


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: k.name)
def test_every_kind_has_a_driver_that_fits_its_direction(kind):
    if kind.is_sensor:
        assert kind.driver is None and kind.direct and not kind.big
        assert kind.min_node_period is None
    else:
        assert kind.driver in WRITERS and kind.name in devices.driven_by(kind.driver)
    assert kind.direct or kind.driver is not None  # what may not be written directly has a driver to go through


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: k.name)
def test_every_kind_wires_to_a_port_class_and_a_board_kind_the_protocol_knows(kind):
    assert kind.port_class in board.PORT_CLASSES
    code = p.KIND_NAMES.index(kind.board_kind)
    assert (code in p.OUTPUT_KINDS) == (not kind.is_sensor)
    if kind.is_sensor:
        assert p.INPUT_WORDS[code] == len(kind.channels("d"))  # one word per channel on the wire


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: k.name)
def test_every_kind_has_a_role_the_physics_models(kind):
    assert kind.sim_role in ROLES
    if kind.sim_role == "fin_sensor":
        assert kind.axes == ("x", "y", "z")
    assert kind.sim_brightness is None or (kind.sim_role == "light" and 0 < kind.sim_brightness <= 1)


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: k.name)
def test_every_kind_is_declared_in_a_shipped_example_or_a_documented_one(kind):
    texts = [f.read_text() for f in (REPO / "examples").glob("*.sculpt")] + [(REPO / "docs" / "language.md").read_text()]
    assert any(f"\n{kind.name} " in text or f"    {kind.name} " in text for text in texts)


@pytest.mark.parametrize("owner,prop", TYPED_PROPERTIES, ids=lambda v: v if isinstance(v, str) else v.name)
def test_every_property_has_a_language_type_a_meaning_and_a_default_within_its_bounds(owner: str, prop: Property):
    assert prop.type in TYPES and prop.meaning
    assert prop.lo is None or prop.hi is None or prop.lo < prop.hi
    if isinstance(prop.default, (int, float)) and not isinstance(prop.default, bool):
        assert prop.admits(prop.default), f"{owner}.{prop.name} = {prop.default} is outside {prop.interval()}"


def test_every_driver_kind_targets_drives_or_reads_and_a_bank_or_an_average_runs_it():
    from sculptor.drivers import WRITER_BANKS

    assert set(WRITERS) | set(READERS) == set(DRIVERS)
    assert set(WRITER_BANKS) == set(WRITERS)
    for name in WRITERS:
        assert devices.driven_by(name), f"no kind names {name} as its driver"


@pytest.mark.parametrize("port_class", board.PORT_CLASSES)
def test_every_port_class_names_distinct_ports_and_refuses_the_others(port_class: str):
    labels = {"pwm": [f"pwm{i}" for i in range(24)] + [f"pca:{i}" for i in range(16)] + list(map(str, board.NATIVE_PWM_PINS)),
              "adc": [f"A{i}" for i in range(12)] + [str(14 + i) for i in range(10)],
              "mux": [f"mux{i}" for i in range(6)] + [str(i) for i in range(6)]}[port_class]
    ports = {board.port_of(label, port_class) for label in labels}
    assert None not in ports
    assert ports == {"pwm": set(range(24)), "adc": set(range(24, 36)), "mux": set(range(36, 42))}[port_class]
    for wrong in ("pwm24", "pca:16", "A12", "mux6", "p9999", "", "port:256"):
        assert board.port_of(wrong, port_class) is None, wrong
    assert board.port_of("port:200", port_class) == 200
