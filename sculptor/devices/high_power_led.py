"""``high_power_led``: a Light unit's high-power LED (thesis 4.5.1), the brightest light the physics knows."""

from sculptor.devices.base import DeviceKind

KIND = DeviceKind(
    name="high_power_led",
    title="high-power LED",
    direction="output",
    meaning="a Light unit's high-power LED (thesis 4.5.1); 0..1 level",
    units="level",
    default_range=(0.0, 1.0),
    board_kind="led",
    port_class="pwm",
    sim_role="light",
    sim_brightness=1.0,
    driver="led_driver",
    big=True,
)
