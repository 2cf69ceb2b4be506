"""The options each kind of declaration takes, with defaults and ranges.

A device's options come from its kind's module and a driver's from its row
(sculptor.devices, their one home); a board's SMA ceilings from
sculptor.safety.ceilings. The rest are here: boards, nodes, the cluster
activity node (its Gaussian), the header.
"""

from __future__ import annotations

import functools
from typing import Any

from sculptor import devices
from sculptor.devices.base import Property
from sculptor.contracts.switching import ENGINES
from sculptor.devices.drivers import DRIVERS
from sculptor.graph import BOARD_PROTOCOL
from sculptor.lang.options import REQUIRED, Opt
from sculptor.safety.ceilings import BOUNDS, DEFAULT_CEILINGS, LANGUAGE_OPTIONS

BOARD_MODELS = ("teensy3.1", "teensy3.2", "teensy3.5", "teensy3.6")



def _opt(p: Property) -> Opt:
    """A device's or driver's property as the language's option."""
    return Opt(p.name, p.type, REQUIRED if p.default is devices.REQUIRED else p.default, p.lo, p.hi, p.lo_open,
               p.hi_open, p.choices)


def _ceiling(field: str) -> Opt:
    """A board's SMA ceiling as an option: default and bounds from sculptor.safety.ceilings."""
    lo, hi, unit = BOUNDS[field]
    scale = 1000  # ms -> s, permille -> fraction
    kind = "time" if unit == "ms" else "level"
    return Opt(LANGUAGE_OPTIONS[field], kind, getattr(DEFAULT_CEILINGS, field) / scale, lo=lo / scale, hi=hi / scale)


SCHEMAS: dict[str, tuple[Opt, ...]] = {
    "board": (
        Opt("model", "choice", "teensy3.2", choices=BOARD_MODELS),
        Opt("serial", "string"),
        Opt("port", "string"),
        Opt("protocol", "int", BOARD_PROTOCOL, lo=1),
        *(_ceiling(field) for field in LANGUAGE_OPTIONS),
    ),
    "cluster": (),
    "node": (
        Opt("output", "any", REQUIRED),
        Opt("inputs", "refs", ()),
        Opt("period", "period", None, lo=0, lo_open=True),
        Opt("samples", "int", None, lo=1),
        Opt("start", "choice", None, choices=ENGINES),
        Opt("position", "position"),
    ),
    "activity": (
        Opt("counts", "refs"),
        Opt("active_above", "level", 0.5, lo=0, hi=1),
        Opt("peak", "level", 0.5, lo=0, hi=1),
        Opt("mean", "number", 4.5, lo=0),
        Opt("sigma", "number", 0.9, lo=0, lo_open=True),
        Opt("clamp", "range", (0.0, 0.5)),
    ),
    "header": (
        Opt("default_links", "ref"),
        Opt("default_profile", "ref"),
    ),
}
"""The options of the declarations that are neither devices nor drivers."""


@functools.lru_cache(maxsize=None)
def schema(kind: str) -> tuple[Opt, ...]:
    """The options of a declaration kind: a device's and a driver's from their own modules (sculptor.devices)."""
    if kind in devices.KINDS:
        return tuple(map(_opt, devices.DEVICE_PROPERTIES + devices.kind(kind).properties))
    if kind in DRIVERS:
        return tuple(map(_opt, DRIVERS[kind].options))
    return SCHEMAS[kind]


@functools.lru_cache(maxsize=None)
def options_by_name(kind: str) -> dict[str, Opt]:
    """:func:`schema` of ``kind`` by option name (built once per kind; read, never changed)."""
    return {o.name: o for o in schema(kind)}


@functools.lru_cache(maxsize=None)
def option_defaults(kind: str) -> tuple[dict[str, Any], tuple[Opt, ...]]:
    """The defaults of ``kind``'s optional options and its required options (built once per kind)."""
    opts = schema(kind)
    return {o.name: o.default for o in opts if not o.required}, tuple(o for o in opts if o.required)


def declaration_kinds() -> tuple[str, ...]:
    """Every kind a declaration may have, the registered device kinds included (asked once per declaration)."""
    return _with_others(devices.names(None, *_DRIVER_KINDS))


@functools.lru_cache(maxsize=None)
def _with_others(kinds: tuple[str, ...]) -> tuple[str, ...]:
    return ("board", "cluster", "node", "activity") + kinds


_DRIVER_KINDS = tuple(DRIVERS)
