"""``vibration_motor``: a Fin's vibration motor (thesis 4.5.2), which shakes its fronds and its Fin."""

from sculptor.devices.base import DeviceKind

KIND = DeviceKind(
    name="vibration_motor",
    title="vibration motor",
    direction="output",
    meaning="a Fin's vibration motor (thesis 4.5.2); 0..1 level",
    units="level",
    default_range=(0.0, 1.0),
    board_kind="motor",
    port_class="pwm",
    sim_role="motor",
    sim_front=True,
    driver="led_driver",
)
