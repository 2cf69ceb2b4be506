"""Open a board's serial port exclusively, with errors a user can act on.

Two programs driving one board would interleave frames and fight over the
actuators. Three things stand in the way, and what each catches is said
honestly (docs/hardware.md, "One program per board"):

- before opening, the programs that already hold the port open are looked
  up in /proc (Linux): every process of the same user, and every process
  when run as root; a serial monitor or a plain ``serial.Serial(port)``
  is refused with its name and pid. They are looked up again once the port
  is exclusive (below), for one that opened it in between. Processes of
  other users are invisible to a normal user, and other systems have no
  /proc: there only the next two apply;
- an advisory ``flock`` (pyserial's ``exclusive=True``), which every other
  sculptor run, poke and sample takes too;
- the terminal's exclusive mode (TIOCEXCL) once open, so any later open by
  a process without CAP_SYS_ADMIN fails with EBUSY (root is not stopped).

pyserial URLs (``socket://`` ...) cannot be checked or locked.
"""

from __future__ import annotations

import errno
import fcntl
import os
import stat
import termios

import serial

from sculptor.backends.teensy.discovery import FIND_HINT, is_url
from sculptor.backends.teensy.errors import HardwareError

WRITE_TIMEOUT = 0.5  # pyserial checks it after each write; a busy machine must not turn a sent frame into an error
BUSY_HINT = "stop the other `sculptor run`/`poke`/`sample` (or serial monitor) using it"


def _terminal_majors() -> set[int]:
    """Major numbers of the terminal drivers (tty, ttyACM, ttyUSB, pts ...) from /proc/devices."""
    majors = set()
    try:
        with open("/proc/devices") as f:
            text = f.read().split("Block devices:")[0]
    except OSError:
        return majors
    for line in text.splitlines():
        number, _, name = line.strip().partition(" ")
        if number.isdigit() and (name.startswith("tty") or name in ("pts", "usb_serial")):
            majors.add(int(number))
    return majors


def holders(path: str) -> list[tuple[int, str]]:
    """(pid, program) of every other process that has the terminal at ``path`` open, as far as /proc shows."""
    try:
        device = os.stat(path)
    except OSError:
        return []
    if not stat.S_ISCHR(device.st_mode) or os.major(device.st_rdev) not in _terminal_majors():
        return []
    found = []
    me = os.getpid()
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit() or int(entry.name) == me:
            continue
        try:
            for fd in os.scandir(f"/proc/{entry.name}/fd"):
                target = os.stat(fd.path)
                if stat.S_ISCHR(target.st_mode) and target.st_rdev == device.st_rdev:
                    found.append((int(entry.name), _program(entry.name)))
                    break
        except OSError:  # gone meanwhile, or another user's (not visible without root)
            continue
    return found


def _program(pid: str) -> str:
    try:
        with open(f"/proc/{pid}/comm") as f:
            return f.read().strip()
    except OSError:
        return "?"


def open_port(board: str, target: str, timeout: float = 0.05) -> serial.SerialBase:
    """Open ``target`` (a port path or pyserial URL) for ``board``, exclusively.

    Parameters
    ----------
    board : str
        The board's declared name, used in error messages.
    target : str
        Port path (``/dev/ttyACM0``, ``/dev/sculptor-c1``) or pyserial URL.
    timeout : float
        Read timeout in seconds for each read call.
    """
    if not is_url(target):
        _refuse_if_held(board, target)
    try:
        if is_url(target):
            port = serial.serial_for_url(target, do_not_open=True, timeout=timeout, write_timeout=WRITE_TIMEOUT)
        else:
            port = serial.Serial(timeout=timeout, write_timeout=WRITE_TIMEOUT)
            port.port = target
            port.exclusive = True
        port.baudrate = 115200  # ignored by USB CDC; set so a UART bridge also works
        port.open()
    except serial.SerialException as exc:
        text = _reason(exc)
        if "Could not configure port" in str(exc):  # opened, but the terminal settings do not apply
            raise HardwareError(f"board {board}: {target} is not a serial port", FIND_HINT) from None
        if "exclusively lock" in str(exc) or exc.errno in (errno.EAGAIN, errno.EBUSY):
            raise HardwareError(f"board {board}: port {target} is already in use by another program", BUSY_HINT) from None
        if exc.errno in (errno.ENOENT, errno.ENODEV, errno.ENXIO, errno.EIO):
            raise HardwareError(
                f"board {board}: cannot open port {target}: {text}",
                f"is the board plugged in? {FIND_HINT}",
            ) from None
        raise HardwareError(f"board {board}: cannot open {target}: {text}", FIND_HINT) from None
    except ValueError as exc:  # malformed URL
        raise HardwareError(f"board {board}: bad port or URL {target!r}: {exc}", FIND_HINT) from None
    if not is_url(target):
        try:
            fcntl.ioctl(port.fileno(), termios.TIOCEXCL)
        except OSError:  # not a terminal (a plain file, a pipe): the lock above still holds
            pass
        try:
            _refuse_if_held(board, target)  # one that opened it between the first look and TIOCEXCL
        except HardwareError:
            port.close()
            raise
    return port


def _refuse_if_held(board: str, target: str) -> None:
    """Refuse a port another process has open, naming it."""
    others = holders(target)
    if others:
        who = ", ".join(f"{name} (pid {pid})" for pid, name in others)
        raise HardwareError(f"board {board}: port {target} is already in use by another program: {who}", BUSY_HINT)


def _reason(exc: serial.SerialException) -> str:
    """The operating system's reason, without pyserial's repeated prefixes."""
    return os.strerror(exc.errno).lower() if isinstance(exc.errno, int) else str(exc)
