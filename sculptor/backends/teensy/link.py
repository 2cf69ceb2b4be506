"""Request and reply over one open serial port, in the protocol's frames.

Each link (one opening of a port) has its own random session number, which
every request carries and every reply echoes; every request gets a fresh
sequence number. Only an intact frame (COBS and CRC checked by the codec)
carrying both answers a request. Late, duplicated and stray replies, and
replies to an earlier link, are counted and dropped, so a reply can never be
matched to the wrong request, and a corrupted frame is never acted on.

When the board reports a damaged frame (ERROR ``bad_frame``, which cannot
say whose) before a request's reply, the request is sent again at once,
once, instead of waiting out the timeout, if a repeat does what it does
once: a WRITE carries all outputs, the reads change nothing, and a repeated
CONFIGURE or LAYOUT_SET is refused by the board (its challenge is used up)
after the first was answered. IDENTIFY_REQ is never resent: each IDENTIFY
revokes the challenge of the one before, so :func:`identify` asks again
only after a timeout, and the reply it matches carries the live challenge.

The board drives outputs only for the session of its latest CONFIGURE, which
must carry the challenge of its latest IDENTIFY (docs/protocol.md,
"Sessions"); once the board ends that session (host silence), every request
of it is refused with ERROR ``stale_session`` and the link must connect anew.
"""

from __future__ import annotations

import dataclasses
import secrets
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TypeVar

import serial

from sculptor.backends.teensy import legacy
from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.errors import HardwareError
from sculptor.backends.teensy.session import LinkError, LinkTimeout
from sculptor.backends.teensy.wiring import Wiring

FLAG_NOTES = {p.FLAG_LIMITED: "limited", p.FLAG_TIMED_OUT: "timed_out", p.FLAG_SENSOR_FAULT: "sensor_fault",
              p.FLAG_OUTPUT_FAULT: "output_fault"}


M = TypeVar("M", bound=p.Message)


class BoardRefused(LinkError):
    """The board answered a request with an ERROR frame."""

    def __init__(self, board: str, error: p.Error) -> None:
        super().__init__(f"board {board} refused the request: {error.describe()}")
        self.error = error


def new_session() -> int:
    """A session number for a new link: random, never 0 (which marks frames of no session)."""
    return secrets.randbits(32) | 1


@dataclass
class LinkStats:
    """Traffic of one link: what was sent, received, dropped and rejected."""

    requests: int = 0
    resends: int = 0  # requests sent again at once because the board reported a damaged frame
    timeouts: int = 0
    stray: int = 0  # intact frames answering no pending request (late, duplicated)
    host_timeouts: int = 0  # unsolicited "host silent" reports from the board
    decoder: p.DecoderStats = field(default_factory=p.DecoderStats)


class FrameLink:
    """Framed request/reply on an open port.

    Parameters
    ----------
    board : str
        Declared board name, for messages.
    port : serial.SerialBase
        An open port (see port.py); its read timeout bounds each wait.
    timeout : float
        Seconds to wait for the reply to one request.
    session : int, optional
        This link's session number (default: a new random one).
    """

    def __init__(self, board: str, port: serial.SerialBase, timeout: float, session: int | None = None) -> None:
        self.board = board
        self.port = port
        self.timeout = timeout
        self.session = new_session() if session is None else session
        self.stats = LinkStats()
        self._decoder = p.Decoder(stats=self.stats.decoder)
        self._seq = 0
        self._notes: set[str] = set()
        self._garbled = False  # the board reported a damaged frame since the last request
        self.resends = 1

    def request(self, message: p.Message, reply: type[M], timeout: float | None = None) -> M:
        """Send ``message``; return its reply of type ``reply`` (waiting ``timeout``, default the link's).

        Raises :class:`LinkTimeout` when no matching intact reply arrives in
        time, :class:`BoardRefused` on an ERROR reply and :class:`LinkError`
        when the port fails (unplugged, closed).
        """
        seq = self._seq
        self._seq = (seq + 1) % p.UNSOLICITED_SEQ  # 0..0xFFFE
        self.stats.requests += 1
        wire = p.encode(message, seq, self.session)
        resends, self._garbled = self.resends if message.RESENDABLE else 0, False
        try:
            self.port.write(wire)
            wait = self.timeout if timeout is None else timeout
            deadline = time.perf_counter() + wait
            while True:  # what arrived in time is read even if this process ran late
                late = time.perf_counter() >= deadline
                chunk = self.port.read(self.port.in_waiting or (0 if late else 1))
                for frame in self._decoder.feed(chunk):
                    found = self._match(frame, seq, reply)
                    if found is not None:
                        return found
                    if self._garbled and resends and not late:  # a frame arrived damaged, perhaps ours: send it again now
                        self._garbled = False
                        resends -= 1
                        self.stats.resends += 1
                        self.port.write(wire)
                if late:
                    break
        except (serial.SerialException, OSError) as exc:
            raise LinkError(f"board {self.board}: serial I/O failed: {exc}") from None
        self.stats.timeouts += 1
        raise LinkTimeout(f"no reply from board {self.board} within {wait * 1000:.0f} ms")

    def _match(self, frame: p.Frame, seq: int, reply: type[M]) -> M | None:
        """The reply to request ``seq``, if ``frame`` is it; notes a board's report of a damaged frame."""
        message = frame.message
        if frame.seq == p.UNSOLICITED_SEQ and isinstance(message, p.Error):
            if message.code == p.ERR_BAD_FRAME:  # the board cannot tell whose damaged frame it was
                self._garbled = True
            elif message.code == p.ERR_HOST_TIMEOUT and frame.session == self.session:
                self.stats.host_timeouts += 1
                self._notes.add("timed_out")
            return None
        if frame.session != self.session or frame.seq != seq:  # late, duplicated, or an earlier link's
            self.stats.stray += 1
            return None
        if isinstance(message, p.Error):
            raise BoardRefused(self.board, message)
        if not isinstance(message, reply):
            self.stats.stray += 1
            return None
        return message

    def take_notes(self, flags: int = 0) -> frozenset[str]:
        """Conditions the board reported since the last call (limited, timed_out ...)."""
        notes = self._notes | {name for bit, name in FLAG_NOTES.items() if flags & bit}
        self._notes = set()
        return frozenset(notes)

    def close(self) -> None:
        self.port.close()


class BoardLink:
    """A board that is identified, version-checked and configured: ready to exchange."""

    def __init__(self, link: FrameLink, identity: p.Identify, wiring: Wiring, layout: p.Layout | None = None,
                 warnings: tuple[str, ...] = ()) -> None:
        self.frames = link
        self.identity = identity
        self.wiring = wiring
        self.layout = layout
        self.warnings = warnings  # what the board's layout means for this wiring (LEDs it will limit ...)

    def exchange(self, levels: Sequence[int]) -> tuple[list[float], frozenset[str]]:
        """One WRITE of every output, its INPUTS reply as raw readings (counts, g)."""
        inputs = self.frames.request(p.Write(tuple(levels)), p.Inputs)
        try:
            values = p.input_values(inputs.words, list(self.wiring.input_layout))
        except p.PayloadError as exc:
            raise LinkError(f"board {self.frames.board}: {exc}") from None
        return values, self.frames.take_notes(inputs.flags)

    def heartbeat(self) -> None:
        """Keep the session alive; a board that ended it (or rebooted) refuses, and the link must connect anew."""
        self.frames.request(p.Heartbeat(), p.HeartbeatAck)

    @property
    def rejected(self) -> int:
        stats = self.frames.stats
        return stats.decoder.rejected + stats.stray

    def close(self) -> None:
        self.frames.close()


SETUP_TIMEOUT = 0.2  # identify and configure: a board just plugged in, or a busy host, may be slow once


def identify(link: FrameLink, attempts: int = 3) -> p.Identify:
    """Ask the board who it is, retrying a lost or corrupted reply a few times.

    A board that never answers is asked once more in protocol version 1's
    framing, so a board with old firmware is named with the fix (reflash).
    """
    wait = max(link.timeout, SETUP_TIMEOUT / attempts)
    for _ in range(attempts):
        try:
            return link.request(p.IdentifyRequest(), p.Identify, wait)
        except LinkTimeout as exc:
            last = exc
    try:
        old = legacy.probe(link.port)
    except (serial.SerialException, OSError):
        old = None
    if old is not None:
        protocol, firmware = old
        raise HardwareError(
            f"board {link.board} runs firmware {'.'.join(map(str, firmware))} with protocol version {protocol}; "
            f"this sculptor speaks protocol version {p.PROTOCOL_VERSION}",
            "reflash the board with the firmware of this sculptor version (docs/firmware.md)",
        )
    raise last


def check_version(board: str, target: str, identity: p.Identify) -> None:
    """Refuse a board whose firmware speaks another protocol version."""
    if identity.protocol_version != p.PROTOCOL_VERSION:
        fw = ".".join(map(str, identity.firmware))
        raise HardwareError(
            f"board {board} ({target}) runs firmware {fw} with protocol version "
            f"{identity.protocol_version}; this sculptor speaks protocol version {p.PROTOCOL_VERSION}",
            "reflash the board with the firmware of this sculptor version (docs/firmware.md)",
        )


def configure(link: FrameLink, wiring: Wiring, identity: p.Identify) -> None:
    """Start a session: send the board its configuration with the challenge of ``identity``.

    A refusal names the device concerned.
    """
    message = dataclasses.replace(wiring.configure, challenge=identity.challenge)
    try:
        ack = link.request(message, p.ConfigureAck, max(link.timeout, SETUP_TIMEOUT))
    except BoardRefused as exc:
        if exc.error.code != p.ERR_CONFIG_INVALID:
            raise  # a lost identify reply or a reset in between: connect again
        entry = exc.error.detail
        ports = wiring.configure.ports
        what = (f"port {ports[entry].port} (device {wiring.devices[entry]})" if entry < len(ports)
                else "the timing fields")
        raise HardwareError(
            f"board {link.board} refused its configuration at {what}: {exc.error.describe()}",
            "check the device's pin and limits against the board's layout (`sculptor devices` shows it; "
            "docs/hardware.md)",
        ) from None
    words = len(wiring.input_layout)
    if (ack.n_outputs, ack.n_input_words) != (len(wiring.outputs), words):
        raise LinkError(
            f"board {link.board} configured {ack.n_outputs} outputs and {ack.n_input_words} input words, "
            f"expected {len(wiring.outputs)} and {words}"
        )
