"""``ambient_light``: an ambient light sensor (TEMT6000-like, thesis 4.5.1), 12-bit counts."""

from sculptor.devices.base import DeviceKind

KIND = DeviceKind(
    name="ambient_light",
    title="ambient light sensor",
    direction="input",
    meaning="an ambient light sensor (TEMT6000-like); 12-bit counts",
    units="counts",
    default_range=(0.0, 4095.0),
    board_kind="als",
    port_class="adc",
    sim_role="light_sensor",
)
