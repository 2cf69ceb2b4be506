"""Where units go when the sculpture file gives no positions.

Boards (one per cluster on the test bed) stand in a row along x, 1.5 m
apart, in the graph's board order. On each board, units with moving parts
or proximity sensors (Fins) hang in a front row (y = 0, z = 2.0 m) and
units with only lights and light sensors in a back row (y = 0.3 m,
z = 2.4 m), 0.4 m apart and centred on the board. Visitors are on the
y < 0 side; IR sensors face -y.
"""

from __future__ import annotations

from sculptor import devices

BOARD_SPACING = 1.5
UNIT_SPACING = 0.4
FRONT = (0.0, 2.0)
BACK = (0.3, 2.4)


def default_positions(units: dict[str, list[str]], unit_kinds: dict[str, set[str]]) -> dict[str, tuple[float, float, float]]:
    """Position of every unit.

    Parameters
    ----------
    units : dict
        Board name -> its units in declaration order (boards in order).
    unit_kinds : dict
        Unit -> the device kinds it holds.
    """
    positions: dict[str, tuple[float, float, float]] = {}
    in_front = {u: any(devices.kind(k).sim_front for k in ks) for u, ks in unit_kinds.items()}
    for k, (board, names) in enumerate(units.items()):
        front = [u for u in names if in_front[u]]
        back = [u for u in names if not in_front[u]]
        for row, (y, z) in ((front, FRONT), (back, BACK)):
            for j, unit in enumerate(row):
                x = k * BOARD_SPACING + (j - (len(row) - 1) / 2) * UNIT_SPACING
                positions[unit] = (x, y, z)
    return positions
