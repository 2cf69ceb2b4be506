"""Physical constants of the simulated devices, each with its default and why.

All values are documented with their equations in docs/simulation.md. They
are plain frozen dataclasses so a test or a benchmark can vary one constant
without touching the models.
"""

from __future__ import annotations

from dataclasses import dataclass, field

ADC_MAX = 4095.0
"""Largest 12-bit ADC reading (Teensy 3.x, 3.3 V reference)."""


@dataclass(frozen=True)
class LightConstants:
    """LED emission and ambient light sensor (TEMT6000-like) response."""

    own_gain: float = 3000.0
    """Counts a unit's own high-power LED adds at full level (sensor on its flask)."""
    gamma: float = 0.7
    """Brightness = level**gamma: brightness rises fast at low duty (thesis C.2)."""
    led_brightness: float = 0.15
    """Relative brightness of a plain ``led`` (a Fin's LED pair) to a high-power LED."""
    neighbour_fraction: float = 0.08
    """Share of the own-unit gain a neighbouring LED at distance 0 would add."""
    neighbour_distance: float = 0.5
    """Metres at which a neighbour's contribution halves (1 / (1 + (d/d0)^2))."""
    cutoff: float = 2.0
    """Metres beyond which an LED adds nothing (keeps coupling sparse)."""
    lux_gain: float = 6.0
    """Counts per lux of ambient light."""
    dark: float = 20.0
    """Counts in darkness (sensor offset)."""
    noise_floor: float = 3.0
    """Noise standard deviation in counts in darkness."""
    noise_slope: float = 0.02
    """Extra noise standard deviation per count of light: noise grows with brightness."""


@dataclass(frozen=True)
class SmaConstants:
    """Thermal model of an SMA wire and how its temperature bends a Fin (thesis C.1)."""

    limit: float = 1.0
    """Normalised temperature of the wire's continuous limit; above it the wire is damaged."""
    rest_fraction: float = 0.05
    """Cooling time is measured from the limit down to this fraction of it."""
    bend_start: float = 0.25
    """Normalised temperature where contraction (austenite transformation) starts."""
    bend_end: float = 0.9
    """Normalised temperature where contraction is complete."""


@dataclass(frozen=True)
class FinConstants:
    """A Fin's geometry and its accelerometer (ADXL345-like)."""

    rest_pitch: float = 0.2
    """Radians the Fin's accelerometer is tilted at rest."""
    mount_spread: float = 0.05
    """Standard deviation (rad) of per-Fin mounting offsets of pitch and roll, drawn from the seed."""
    pitch_span: float = 0.9
    """Radians of pitch when both wires are fully contracted."""
    roll_span: float = 0.6
    """Radians of roll when one wire alone is fully contracted."""
    motor_amplitude: float = 0.35
    """Vibration (g, standard deviation per axis) a motor at full level gives its own Fin."""
    motor_neighbour_fraction: float = 0.25
    """Share of that vibration a neighbouring Fin at distance 0 would feel."""
    motor_neighbour_distance: float = 0.6
    """Metres at which a neighbour motor's vibration halves."""
    motor_cutoff: float = 1.5
    """Metres beyond which a motor shakes nothing."""
    noise: float = 0.01
    """Sensor noise, g (standard deviation per axis)."""
    lsb: float = 0.0039
    """Resolution, g per count (ADXL345 full resolution)."""
    full_scale: float = 16.0
    """Range limit, +- g."""
    touch_strength: float = 0.5
    """Default vibration (g) of a visitor's touch."""


@dataclass(frozen=True)
class IrConstants:
    """Sharp GP2Y0A21YK-like proximity sensor read by a 12-bit ADC."""

    curve_a: float = 27.86
    """Output voltage V = (a / d_cm) ** (1 / b): the common fit d_cm = a V^-b of the datasheet."""
    curve_b: float = 1.15
    peak_distance: float = 0.08
    """Metres below which the output falls again (blind zone); the fit gives ~3 V there, the datasheet's peak."""
    vref: float = 3.3
    """ADC reference voltage."""
    background: float = 1.5
    """Metres to the wall or floor an unobstructed sensor sees."""
    half_angle: float = 0.21
    """Half-angle of the beam in radians (12 degrees)."""
    visitor_radius: float = 0.2
    """Default visitor body radius in plan, metres."""
    object_radius: float = 0.05
    """Default radius of an object placed in front of a sensor, metres."""
    frond_reach: float = 0.15
    """Metres within which an IR sensor sits among a vibration motor's fronds (a Fin's scout IR)."""
    frond_flutter: float = 0.3
    """Chance per sample, at full motor level, that a shaken frond's tip is in the beam."""
    frond_distance: float = 0.45
    """Metres to a frond tip in the beam (reads ~820 counts: visible, under the 1000-count trigger)."""
    noise_floor: float = 6.0
    """Noise standard deviation in counts (after the firmware's 32x averaging)."""
    noise_slope: float = 0.01
    """Extra noise per count of signal."""


@dataclass(frozen=True)
class Physics:
    """Every constant of the simulated sculpture."""

    light: LightConstants = field(default_factory=LightConstants)
    sma: SmaConstants = field(default_factory=SmaConstants)
    fin: FinConstants = field(default_factory=FinConstants)
    ir: IrConstants = field(default_factory=IrConstants)
    ambient_lux: float = 40.0
    """Ambient light of a dim gallery when the scenario says nothing."""
