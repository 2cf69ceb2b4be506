"""Device kinds: one module each, and the registry everything reads them from.

``KINDS`` maps every kind name to its :class:`~sculptor.devices.base.DeviceKind`
(led.py, high_power_led.py, sma_wire.py, vibration_motor.py, ir_proximity.py,
ambient_light.py, accelerometer.py); ``drivers.DRIVERS`` holds the driver kinds.
Adding a kind is one new module plus its tests (docs/devices.md, "Adding a
device kind"): list it in :data:`MODULES` and everything else finds it here.
"""

from __future__ import annotations

import importlib

from sculptor.devices.base import DEVICE_PROPERTIES, REQUIRED, BoardLimits, DeviceKind, Problem, Property

MODULES = ("led", "high_power_led", "sma_wire", "vibration_motor", "ir_proximity", "accelerometer", "ambient_light")
"""The kind modules, in the order the docs list them."""

KINDS: dict[str, DeviceKind] = {}


# names() and driven_by() by question, until the next register()
_NAMES: dict[tuple[str | None, ...], tuple[str, ...]] = {}


def register(kind: DeviceKind) -> DeviceKind:
    """Add a kind to the registry (a kind module's ``KIND``, or a test's own)."""
    KINDS[kind.name] = kind
    _NAMES.clear()
    return kind


def unregister(name: str) -> None:
    """Remove a kind (a test's own, once the test is done)."""
    del KINDS[name]
    _NAMES.clear()


for _module in MODULES:
    register(importlib.import_module(f"sculptor.devices.{_module}").KIND)


def kind(name: str) -> DeviceKind:
    """The kind called ``name`` (KeyError when there is none)."""
    return KINDS[name]


def names(direction: str | None = None, *more: str) -> tuple[str, ...]:
    """Every kind's name, or those of one direction (``input``: sensors, ``output``: actuators), then ``more``.

    Built once per question until the next :func:`register` (the compiler asks per reference).
    """
    key = (direction, *more)
    if key not in _NAMES:
        _NAMES[key] = tuple(k.name for k in KINDS.values() if direction is None or k.direction == direction) + more
    return _NAMES[key]


def driven_by(driver: str) -> tuple[str, ...]:
    """The kinds a driver of kind ``driver`` may drive (those that name it as their driver), built once
    until the next :func:`register` (the compiler asks per driver)."""
    key = ("driven by", driver)
    if key not in _NAMES:
        _NAMES[key] = tuple(k.name for k in KINDS.values() if k.driver == driver)
    return _NAMES[key]


def with_role(role: str) -> tuple[str, ...]:
    """The kinds the simulated physics treats as ``role`` (``light``, ``wire``, ``ir`` ...)."""
    return tuple(k.name for k in KINDS.values() if k.sim_role == role)


__all__ = ["DEVICE_PROPERTIES", "KINDS", "MODULES", "REQUIRED", "BoardLimits", "DeviceKind", "Problem", "Property",
           "driven_by", "kind", "names", "register", "unregister", "with_role"]
