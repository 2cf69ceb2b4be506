"""udev rules giving each declared board a stable name (``/dev/sculptor-<board>``).

A board's ``/dev/ttyACM*`` number changes with plug order; a symlink chosen
by its USB serial number does not. ``ID_MM_DEVICE_IGNORE`` keeps
ModemManager from probing the Teensy as a modem (which garbles the first
frames after a plug-in).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from sculptor.backends.teensy.discovery import TEENSY_PID, TEENSY_VID, BoardTarget

RULES_PATH = "/etc/udev/rules.d/49-sculptor.rules"


def link_name(board: str) -> str:
    """The symlink name under /dev for ``board`` (safe characters only)."""
    return "sculptor-" + re.sub(r"[^A-Za-z0-9_.-]", "_", board)


def udev_rules(boards: Sequence[BoardTarget], group: str = "dialout") -> str:
    """The text of a udev rules file for the boards that declare a serial number.

    Boards declared only by port get a comment saying why they have no rule.
    """
    lines = [
        f"# sculptor: stable names for the declared boards; install as {RULES_PATH}",
        "# then run: sudo udevadm control --reload-rules && sudo udevadm trigger",
    ]
    for board in boards:
        if not board.serial:
            lines.append(f"# board {board.name}: no serial number declared, so no stable name")
            continue
        lines.append(
            f'SUBSYSTEM=="tty", ATTRS{{idVendor}}=="{TEENSY_VID:04x}", '
            f'ATTRS{{idProduct}}=="{TEENSY_PID:04x}", ATTRS{{serial}}=="{board.serial}", '
            f'SYMLINK+="{link_name(board.name)}", MODE="0660", GROUP="{group}", '
            f'ENV{{ID_MM_DEVICE_IGNORE}}="1"'
        )
    return "\n".join(lines) + "\n"
