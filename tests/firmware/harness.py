"""Build the host firmware and run simulated boards on ptys, for every test that needs a board.

``build()`` runs make (under a lock, so parallel test sessions do not race)
into the git-ignored firmware/build/. :class:`HostFirmware` starts one board
(``sculptor-fw``) and records its stdout lines: every change of a driven
output (``out <ms> <port> <value>``) and every event (docs/firmware.md,
"Host build"). :meth:`HostFirmware.link` opens its pty with pyserial and
speaks the protocol through the real Python codec; tests of the backend
leave the pty to it. With ``--clock MS`` the board's clock only moves when a
test ticks it (:meth:`HostFirmware.tick`), so limits are checked to the
millisecond; a sanitizer build fails the test on any report it prints.
"""

from __future__ import annotations

import dataclasses
import fcntl
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import serial

from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.link import new_session
from tests.conftest import require

FIRMWARE = Path(__file__).resolve().parents[2] / "firmware"
BUILD = FIRMWARE / "build"
SANITIZER_REPORTS = ("runtime error", "AddressSanitizer", "LeakSanitizer", "UndefinedBehaviorSanitizer")


def build(*targets: str) -> Path:
    """Run ``make`` for the given targets; returns the build directory (skips the test without g++ and make)."""
    require("make", "g++")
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
    """A pyserial connection to a board's port that speaks the protocol in one session."""

    def __init__(self, pty: str, session: int | None = None) -> None:
        self.pty = pty
        # exclusive: another session reconnecting to a recycled /dev/pts number must not share this board
        self.port = serial.Serial(pty, timeout=0.01, exclusive=True)
        self.decoder = p.Decoder()
        self.session = new_session() if session is None else session
        self.seq = 0
        self.unsolicited: list[p.Frame] = []

    def close(self) -> None:
        self.port.close()

    def send(self, message: p.Message, version: int = p.PROTOCOL_VERSION, session: int | None = None) -> int:
        self.seq = (self.seq + 1) % 0xFFFF
        self.port.write(p.encode(message, self.seq, self.session if session is None else session, version))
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

    def request(self, message: p.Message, timeout: float = 1.0, version: int = p.PROTOCOL_VERSION,
                session: int | None = None) -> p.Message:
        return self.receive(self.send(message, version, session), timeout)

    def connect(self, config: p.Configure) -> p.Message:
        """Start a session: identify, then configure with the board's challenge; the board's answer."""
        return self.request(dataclasses.replace(config, challenge=self.challenge()))

    def set_layout(self, layout: p.LayoutSet) -> p.Message:
        """Send a LAYOUT_SET as a host must: identify, then carry the board's challenge; the board's answer."""
        return self.request(dataclasses.replace(layout, challenge=self.challenge()))

    def challenge(self) -> int:
        """A fresh challenge of the board (an IDENTIFY, which revokes the one before)."""
        identity = self.request(p.IdentifyRequest())
        assert isinstance(identity, p.Identify), identity
        return identity.challenge


class HostFirmware:
    """One host-built board on its own pty; use as a context manager (or call :meth:`stop`).

    ``free`` lists the output ports its build leaves free of SMA limits
    (``--free-ports``); ``cold`` starts it as a board idle for longer than
    its hold after a reset (``--cold-wires``), as most tests want.
    """

    def __init__(self, binary: Path, args: tuple[str, ...] = (), board_id: str = "b0",
                 free: tuple[int, ...] = (), cold: bool = True) -> None:
        self.binary = Path(binary)
        self.lines: list[Line] = []
        self.stderr = ""
        self._cond = threading.Condition()
        options = ["--id", board_id, *args]
        if free:
            options += ["--free-ports", ",".join(map(str, free))]
        if cold:
            options.append("--cold-wires")
        self.proc = subprocess.Popen([str(binary), *options], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True, bufsize=1)
        threading.Thread(target=self._read_stdout, daemon=True).start()
        self._stderr = threading.Thread(target=self._read_stderr, daemon=True)
        self._stderr.start()
        try:
            ready = self.wait_line(lambda w: w[0] == "ready", 5.0)
        except BaseException:
            self.proc.kill()
            raise
        self.pty = ready.text.split("pty=", 1)[1]
        self._link: Link | None = None

    # --- the protocol, through the Python codec -----------------------------------
    def link(self) -> Link:
        """This board's pty opened as a :class:`Link` (one per board, closed by :meth:`stop`)."""
        if self._link is None:
            self._link = Link(self.pty)
        return self._link

    def request(self, message: p.Message, timeout: float = 1.0, **kw) -> p.Message:
        return self.link().request(message, timeout, **kw)

    def send(self, message: p.Message, **kw) -> int:
        return self.link().send(message, **kw)

    def receive(self, seq: int, timeout: float = 1.0) -> p.Message:
        return self.link().receive(seq, timeout)

    def connect(self, config: p.Configure) -> p.Message:
        return self.link().connect(config)

    def set_layout(self, layout: p.LayoutSet) -> p.Message:
        return self.link().set_layout(layout)

    def challenge(self) -> int:
        return self.link().challenge()

    @property
    def seq(self) -> int:
        return self.link().seq

    @property
    def unsolicited(self) -> list[p.Frame]:
        return self.link().unsolicited

    # --- the process ---------------------------------------------------------------
    def __enter__(self) -> HostFirmware:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def stop(self) -> None:
        """Quit the board and check that a sanitizer build reported nothing."""
        if self._link is not None:
            self._link.close()
            self._link = None
        if self.proc.poll() is None:
            self.command("quit")
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._stderr.join(timeout=5)
        reports = [r for r in SANITIZER_REPORTS if r in self.stderr]
        assert not reports, f"{self.binary.name} printed a sanitizer report:\n{self.stderr[-3000:]}"

    @property
    def alive(self) -> bool:
        return self.proc.poll() is None

    def _read_stdout(self) -> None:
        assert self.proc.stdout is not None
        for text in self.proc.stdout:
            with self._cond:
                self.lines.append(Line(time.monotonic(), text.strip()))
                self._cond.notify_all()

    def _read_stderr(self) -> None:
        assert self.proc.stderr is not None
        self.stderr = self.proc.stderr.read()

    def command(self, text: str) -> None:
        assert self.proc.stdin is not None
        try:
            self.proc.stdin.write(text + "\n")
            self.proc.stdin.flush()
        except BrokenPipeError:
            pass  # the board has gone: what it printed tells why

    def set_input(self, port: int, *words: int) -> None:
        """Set a simulated input: one 12-bit count, or three int16 words for an accelerometer."""
        self.command("in " + " ".join(str(w) for w in (port, *words)))

    def tick(self, ms: int, timeout: float = 60.0) -> int:
        """Advance a fake clock (``--clock``) by ``ms``, polling the board twice per ms; the clock after."""
        mark = len(self.lines)
        self.command(f"tick {ms}")
        return int(self.wait_line(lambda w: w[0] == "ticked", timeout, start=mark).words[1])

    # --- what it printed ---------------------------------------------------------------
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

    def wait_for(self, predicate, timeout: float = 2.0) -> bool:
        """Poll ``predicate()`` until it holds or ``timeout`` seconds pass."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return True
            time.sleep(0.005)
        return predicate()

    def sync(self) -> None:
        """Wait until every line the board printed so far has been read.

        Its output lines and its replies travel apart (stdout, the pty): a
        reply may be read before the line of the write it applied. ``pins``
        is answered after everything printed before it.
        """
        if self.proc.poll() is not None:
            return  # a board that has gone printed all it will
        mark = len(self.lines)
        self.command("pins")
        try:
            self.wait_line(lambda w: w[0] == "pins", start=mark)
        except AssertionError:
            pass  # a board re-executing after a reset drops the command: what it printed is all there is

    def words(self) -> list[list[str]]:
        self.sync()
        with self._cond:
            return [line.words for line in self.lines]

    def outputs(self, port: int) -> list[tuple[int, int]]:
        """(board ms, value) of every change of one output port so far."""
        return [(int(w[1]), int(w[3])) for w in self.words() if w and w[0] == "out" and int(w[2]) == port]

    def output(self, port: int) -> int:
        changes = self.outputs(port)
        return changes[-1][1] if changes else 0

    def values_seen(self, port: int) -> set[int]:
        return {v for _, v in self.outputs(port)}

    def events(self) -> list[str]:
        """Every event line as "name detail" (without its time)."""
        return [" ".join(w[2:]) for w in self.words() if w and w[0] == "event"]

    def switched_off_by_host(self, port: int) -> bool:
        """True when ``port`` last went from on to 0 before the board's own host timeout fired.

        Tells a host's safe-state command apart from the firmware making
        itself safe after its host timeout, however slow the machine is.
        """
        words = self.words()
        on = [i for i, w in enumerate(words) if w and w[0] == "out" and int(w[2]) == port and w[3] != "0"]
        if not on:
            return False
        after = words[on[-1] + 1 :]
        off = next((i for i, w in enumerate(after) if w and w[0] == "out" and int(w[2]) == port), None)
        timeout = next((i for i, w in enumerate(after) if w and w[0] == "event" and w[2] == "safe"), None)
        return off is not None and (timeout is None or off < timeout)


def on_periods(changes: list[tuple[int, int]], end_ms: int) -> list[tuple[int, int]]:
    """(start, end) board-ms spans where an output was non-zero."""
    spans, start = [], None
    for at, value in changes:
        if value and start is None:
            start = at
        elif not value and start is not None:
            spans.append((start, at))
            start = None
    if start is not None:
        spans.append((start, end_ms))
    return spans
