"""``ir_proximity``: a Sharp IR proximity sensor (thesis 4.5), 12-bit counts, higher when something is near."""

from sculptor.devices.base import DeviceKind

KIND = DeviceKind(
    name="ir_proximity",
    title="IR proximity sensor",
    direction="input",
    meaning="an IR proximity sensor (Sharp GP2Y0A21YK-like); 12-bit counts, higher when something is near",
    units="counts",
    default_range=(0.0, 4095.0),
    board_kind="ir",
    port_class="adc",
    sim_role="ir",
    sim_front=True,
)
