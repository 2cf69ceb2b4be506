"""Open a board's serial port exclusively, with errors a user can act on.

Two runs driving one board would interleave frames and fight over the
actuators, so every port is opened with ``exclusive=True`` (an advisory
``flock`` on POSIX) and a second opener fails loudly.
"""

from __future__ import annotations

import errno
import os

import serial

from sculptor.backends.teensy.discovery import FIND_HINT, is_url
from sculptor.backends.teensy.errors import HardwareError


WRITE_TIMEOUT = 0.5  # pyserial checks it after each write; a busy machine must not turn a sent frame into an error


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
        if "exclusively lock" in str(exc) or exc.errno == errno.EAGAIN:
            raise HardwareError(
                f"board {board}: port {target} is already in use by another program",
                "stop the other `sculptor run`/`poke`/`sample` (or serial monitor) using it",
            ) from None
        if exc.errno in (errno.ENOENT, errno.ENODEV, errno.ENXIO, errno.EIO):
            raise HardwareError(
                f"board {board}: cannot open port {target}: {text}",
                f"is the board plugged in? {FIND_HINT}",
            ) from None
        raise HardwareError(f"board {board}: cannot open {target}: {text}", FIND_HINT) from None
    except ValueError as exc:  # malformed URL
        raise HardwareError(f"board {board}: bad port or URL {target!r}: {exc}", FIND_HINT) from None
    return port


def _reason(exc: serial.SerialException) -> str:
    """The operating system's reason, without pyserial's repeated prefixes."""
    return os.strerror(exc.errno).lower() if isinstance(exc.errno, int) else str(exc)
