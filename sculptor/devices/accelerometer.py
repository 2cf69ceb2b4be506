"""``accelerometer``: a Fin's 3-axis accelerometer (ADXL345, thesis 4.5.2); each axis its own channel, in g."""

from sculptor.devices.base import DeviceKind

KIND = DeviceKind(
    name="accelerometer",
    title="accelerometer",
    direction="input",
    meaning="a Fin's 3-axis accelerometer (ADXL345-like); channels name.x, name.y, name.z in g",
    units="g",
    default_range=(-2.0, 2.0),
    axes=("x", "y", "z"),
    board_kind="acc",
    port_class="mux",
    sim_role="fin_sensor",
    sim_front=True,
)
