"""The options each kind of declaration takes, with defaults and ranges.

Defaults are the test bed's (docs/original-system-facts): 12-bit sensor
ranges, the SMA's 2 s full-power on-time and 10 s cool-down, the thermal
model and PI gains of the SMA controller (thesis C.1), the LED driver's
ramp rate (thesis C.15), the cluster activity node's Gaussian. A board's SMA
ceilings come from sculptor.safety.ceilings, their one home.
"""

from __future__ import annotations

from sculptor.graph import BOARD_PROTOCOL
from sculptor.lang.options import REQUIRED, Opt
from sculptor.safety.ceilings import BOUNDS, DEFAULT_CEILINGS, LANGUAGE_OPTIONS

BOARD_MODELS = ("teensy3.1", "teensy3.2", "teensy3.5", "teensy3.6")

_DEVICE = (
    Opt("board", "ref"),
    Opt("pin", "pin"),
    Opt("address", "int", lo=0, hi=127),
    Opt("range", "range"),
    Opt("position", "position"),
)

#: default (lo, hi) and units of each device kind's raw readings or levels
DEVICE_RANGES = {
    "ir_proximity": ((0.0, 4095.0), "counts"),
    "ambient_light": ((0.0, 4095.0), "counts"),
    "accelerometer": ((-2.0, 2.0), "g"),
    "led": ((0.0, 1.0), "level"),
    "high_power_led": ((0.0, 1.0), "level"),
    "vibration_motor": ((0.0, 1.0), "level"),
    "sma_wire": ((0.0, 1.0), "level"),
}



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
    **{kind: _DEVICE for kind in ("led", "high_power_led", "vibration_motor", "ir_proximity", "accelerometer", "ambient_light")},
    "sma_wire": _DEVICE + (
        Opt("max_on_time", "time", 2.0, lo=0, lo_open=True),
        Opt("cooldown", "time", 10.0, lo=0),
        Opt("max_level", "level", 1.0, lo=0, hi=1, lo_open=True),
        Opt("min_period", "time", 2.0, lo=0, lo_open=True),
    ),
    "led_driver": (
        Opt("drives", "ref", REQUIRED),
        Opt("rate", "number", 0.05, lo=0, hi=1, lo_open=True),
    ),
    "sma_controller": (
        Opt("drives", "ref", REQUIRED),
        Opt("k_heat", "number", 1.0, lo=0, lo_open=True),
        Opt("k_cool", "number", 0.22, lo=0, lo_open=True),
        Opt("kp", "number", 12.0, lo=0),
        Opt("ki", "number", 0.0001, lo=0),
        Opt("max_level", "level", None, lo=0, hi=1, lo_open=True),
    ),
    "average": (
        Opt("reads", "ref", REQUIRED),
        Opt("window", "int", 1, lo=1),
    ),
    "node": (
        Opt("output", "any", REQUIRED),
        Opt("inputs", "refs", ()),
        Opt("period", "period", None, lo=0, lo_open=True),
        Opt("samples", "int", None, lo=1),
        Opt("start", "choice", None, choices=("cbla", "prescribed")),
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
