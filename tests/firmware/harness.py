"""Build the host firmware and drive it on its pty with the real Python codec.

Shared by the firmware tests and usable by the host-side tests: ``build()``
runs make (under a lock, so parallel test sessions do not race) into the
git-ignored firmware/build/, and :class:`HostFirmware` starts one simulated
board, opens its pty with pyserial and records its stdout lines
(docs/firmware.md, "Host build").
"""

from __future__ import annotations

import fcntl
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import serial

from sculptor.backends.teensy import protocol as p

FIRMWARE = Path(__file__).resolve().parents[2] / "firmware"
BUILD = FIRMWARE / "build"


def build(*targets: str) -> Path:
    """Run ``make`` for the given targets; returns the build directory."""
    BUILD.mkdir(parents=True, exist_ok=True)
    with open(BUILD / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        done = subprocess.run(
            ["make", "-s", "-C", str(FIRMWARE), "-j2", f"BUILD={BUILD}", *targets], capture_output=True, text=True
        )
    if done.returncode != 0:
        raise AssertionError(f"make {' '.join(targets)} failed:\n{done.stdout}\n{done.stderr}")
    return BUILD


@dataclass
class Line:
    """One stdout line of the firmware, stamped with the host's monotonic clock."""

    at: float
    text: str

    @property
    def words(self) -> list[str]:
        return self.text.split()


class Link:
    """A pyserial connection to a board's port that speaks the protocol."""

    def __init__(self, pty: str) -> None:
        self.pty = pty
        # exclusive: another session reconnecting to a recycled /dev/pts number must not share this board
        self.port = serial.Serial(pty, timeout=0.01, exclusive=True)
        self.decoder = p.Decoder()
        self.seq = 0
        self.unsolicited: list[p.Frame] = []

    def close(self) -> None:
        self.port.close()

    def send(self, message: p.Message, version: int = p.PROTOCOL_VERSION) -> int:
        self.seq = (self.seq + 1) % 0xFFFF
        self.port.write(p.encode(message, self.seq, version))
        return self.seq

    def receive(self, seq: int, timeout: float = 1.0) -> p.Message:
        """The reply to request ``seq``; other frames are kept in :attr:`unsolicited`."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for frame in self.decoder.feed(self.port.read(self.port.in_waiting or 1)):
                if frame.seq == seq:
                    return frame.message
                self.unsolicited.append(frame)
        raise AssertionError(f"no reply to seq {seq} within {timeout} s")

    def request(self, message: p.Message, timeout: float = 1.0, version: int = p.PROTOCOL_VERSION) -> p.Message:
        return self.receive(self.send(message, version), timeout)


class HostFirmware(Link):
    """One host-built board on a pty and a link to it; use as a context manager."""

    def __init__(self, binary: Path, args: tuple[str, ...] = ()) -> None:
        self.lines: list[Line] = []
        self._cond = threading.Condition()
        self.proc = subprocess.Popen(
            [str(binary), *args], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1
        )
        threading.Thread(target=self._read_stdout, daemon=True).start()
        try:
            ready = self.wait_line(lambda w: w[0] == "ready", 5.0)
            super().__init__(ready.text.split("pty=", 1)[1])
        except BaseException:
            self.proc.kill()
            raise

    def __enter__(self) -> HostFirmware:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
        self.proc.kill()
        self.proc.wait(5)

    def _read_stdout(self) -> None:
        assert self.proc.stdout is not None
        for text in self.proc.stdout:
            with self._cond:
                self.lines.append(Line(time.monotonic(), text.strip()))
                self._cond.notify_all()

    def wait_line(self, match, timeout: float = 2.0, start: int = 0) -> Line:
        """The first line from index ``start`` whose words satisfy ``match``."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                for line in self.lines[start:]:
                    if line.words and match(line.words):
                        return line
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError(f"no matching firmware line within {timeout} s; last: {self.lines[-5:]}")
                self._cond.wait(left)

    def command(self, text: str) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.write(text + "\n")
        self.proc.stdin.flush()

    def outputs(self, port: int) -> list[tuple[int, int]]:
        """(board ms, value) of every change of one output port so far."""
        with self._cond:
            words = [line.words for line in self.lines]
        return [(int(w[1]), int(w[3])) for w in words if w[0] == "out" and int(w[2]) == port]
