"""Find a declared board's serial port: by USB serial number, explicit port or URL.

Teensy 3.x boards running USB serial enumerate as VID:PID 16C0:0483 and
report their unique serial number (decimal) over USB, so a `.sculpt` file can
name a board by serial number and not care which ``/dev/ttyACM*`` it got.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from serial.tools import list_ports

from sculptor.backends.teensy.errors import HardwareError
from sculptor.errors import USAGE

TEENSY_VID = 0x16C0
TEENSY_PID = 0x0483
FIND_HINT = "run `sculptor devices` to list the boards found"


@dataclass(frozen=True)
class BoardTarget:
    """Where a board is declared to be: a serial number and/or a port or URL."""

    name: str
    serial: str | None = None
    port: str | None = None


@dataclass(frozen=True)
class PortInfo:
    """One USB serial port as the operating system reports it."""

    device: str
    serial: str | None
    vid: int | None
    pid: int | None

    @property
    def is_teensy(self) -> bool:
        return self.vid == TEENSY_VID and self.pid == TEENSY_PID


def is_url(target: str) -> bool:
    """True for a pyserial URL such as ``socket://host:port`` or ``loop://``."""
    return "://" in target


def list_serial_ports() -> list[PortInfo]:
    """Every serial port the operating system lists, Teensy or not."""
    return [
        PortInfo(p.device, p.serial_number, p.vid, p.pid)
        for p in list_ports.comports()
    ]


def teensy_ports(ports: Iterable[PortInfo] | None = None) -> list[PortInfo]:
    """The ports whose USB VID:PID is a Teensy in serial mode (16C0:0483)."""
    return [p for p in (list_serial_ports() if ports is None else ports) if p.is_teensy]


def resolve(target: BoardTarget, ports: Sequence[PortInfo] | None = None) -> str:
    """The port path or pyserial URL to open for ``target``.

    An explicit port or URL wins; otherwise the Teensy with the declared
    serial number is looked up. Raises :class:`HardwareError` naming the
    board when it cannot be found.
    """
    if target.port:
        return target.port
    if not target.serial:
        raise HardwareError(
            f"board {target.name} declares neither a serial number nor a port",
            f"add `serial \"<number>\"` or `port \"/dev/...\"` to board {target.name}; {FIND_HINT}",
        )
    found = [p for p in teensy_ports(ports) if p.serial == target.serial]
    if not found:
        raise HardwareError(
            f"board {target.name}: no Teensy with serial number {target.serial} is plugged in",
            f"check its USB cable and power; {FIND_HINT}",
        )
    return found[0].device


def resolve_cli(board: str, declared: Sequence[BoardTarget] = ()) -> BoardTarget:
    """Interpret a BOARD argument: a declared board name, a port path or a URL.

    A cluster's name stands for its board when it has exactly one (``c1``
    for ``c1.teensy``).
    """
    for target in declared:
        if target.name == board:
            return target
    inside = [t for t in declared if t.name.startswith(board + ".")]
    if len(inside) == 1:
        return inside[0]
    if is_url(board) or board.startswith("/") or board.upper().startswith("COM"):
        return BoardTarget(name=board, port=board)
    names = ", ".join(t.name for t in declared) or "none (pass --file FILE.sculpt)"
    raise HardwareError(
        f"unknown board {board!r}: not a declared board, a port or a pyserial URL",
        f"declared boards: {names}; {FIND_HINT}", exit_code=USAGE,
    )
