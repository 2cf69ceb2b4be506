"""``led``: a small LED (a Fin's LED pair), driven through an ``led_driver``'s brightness ramp."""

from sculptor.devices.base import DeviceKind

KIND = DeviceKind(
    name="led",
    title="LED",
    direction="output",
    meaning="a small LED (a Fin's LED pair); 0..1 level",
    units="level",
    default_range=(0.0, 1.0),
    board_kind="led",
    port_class="pwm",
    sim_role="light",
    driver="led_driver",
)
