"""The boards' ports: what a pin label in a `.sculpt` file means on a board.

Every board model sculptor knows (Teensy 3.1 to 3.6 on the test bed's
Control Module, docs/hardware.md) numbers its ports the same way
(docs/protocol.md, "Device kinds and ports"): ports 0-23 are the PWM
outputs (0-7 native Teensy PWM pins, 8-23 the PCA9685's channels), 24-35
the analog inputs, 36-41 the accelerometer multiplexer's channels. A device
kind names its ``port_class`` (``pwm``, ``adc``, ``mux``); :func:`port_of`
turns a label of that class into its port. `validate` checks every pin with
it (E314) and the Teensy backend wires with it, so a pin `validate` accepts
is one `run` can wire; the board still checks each port against the port
map it reports on connect.
"""

from __future__ import annotations

import functools
import re

BOARD_MODELS = ("teensy3.1", "teensy3.2", "teensy3.5", "teensy3.6")
"""The board models a `.sculpt` file may declare; all of them use the port numbering below."""

NATIVE_PWM_PINS = (3, 4, 5, 6, 9, 10, 25, 32)
"""Teensy pins of the native PWM outputs, ports 0-7 in this order."""
PWM_PORTS = 24
PCA9685_PORT0, PCA9685_CHANNELS = 8, 16
ADC_PORT0, ADC_PORTS = 24, 12
ANALOG_PIN0, ANALOG_PINS = 14, 10  # Teensy 3.x: A0..A9 are digital pins 14..23
ACC_PORT0, ACC_PORTS = 36, 6
MAX_PORT = 255
"""``port:N`` names any port a board may report (the protocol's port number is one byte)."""

PORT_CLASSES = {
    "pwm": ("PWM output", "pwm0..pwm23, a native PWM pin (3, 4, 5, 6, 9, 10, 25, 32) or pca:0..15"),
    "adc": ("analog input", "A0..A11 or pin 14..23"),
    "mux": ("accelerometer channel", "mux0..mux5"),
}
"""Each port class: what its ports are called, and the pin labels that name one."""

PIN_HINT = (
    "use pwm0..pwm23 (or a native PWM pin 3, 4, 5, 6, 9, 10, 25, 32, or pca:0..15) for outputs, "
    "A0..A11 (or pin 14..23) for IR and light sensors, mux0..mux5 for an accelerometer, "
    "or port:N; see docs/hardware.md"
)


def pin_hint(port_class: str) -> str:
    """What to write for a device of ``port_class``, in a sentence."""
    return f"Use {PORT_CLASSES[port_class][1]}, or port:N for a port the board reports (docs/hardware.md)."


@functools.lru_cache(maxsize=4096)
def port_of(pin: str | None, port_class: str) -> int | None:
    """The port a pin label names for a device of ``port_class``, or None when it names none.

    ``pwm``: ``pwmN`` (the N-th PWM output, ports 0-23), ``pca:N`` (PCA9685
    channel N) or a native Teensy PWM pin number. ``adc``: ``AN`` or Teensy
    pin 14..23. ``mux``: ``muxN`` or N. Any class: ``port:N``. Remembered: a large
    sculpture repeats the same few labels in every cluster.
    """
    label = (pin or "").strip().lower()
    if m := re.fullmatch(r"port:(\d+)", label):
        return int(m.group(1)) if int(m.group(1)) <= MAX_PORT else None
    if port_class == "pwm":
        if label.isdigit():
            return NATIVE_PWM_PINS.index(int(label)) if int(label) in NATIVE_PWM_PINS else None
        if label.startswith("pwm"):
            return _numbered(label, r"pwm(\d+)", PWM_PORTS, 0)
        return _numbered(label, r"pca(?:9685)?:?(\d+)", PCA9685_CHANNELS, PCA9685_PORT0)
    if port_class == "mux":
        return _numbered(label, r"(?:mux:?)?(\d+)", ACC_PORTS, ACC_PORT0)
    if port_class == "adc":
        if label.isdigit():
            pin_number = int(label) - ANALOG_PIN0
            return ADC_PORT0 + pin_number if 0 <= pin_number < ANALOG_PINS else None
        return _numbered(label, r"a(\d+)", ADC_PORTS, ADC_PORT0)
    raise ValueError(f"unknown port class {port_class!r}; one of {', '.join(PORT_CLASSES)}")


def _numbered(label: str, pattern: str, count: int, first: int) -> int | None:
    m = re.fullmatch(pattern, label)
    return first + int(m.group(1)) if m and int(m.group(1)) < count else None
