"""Messages of the Teensy protocol as dataclasses, and a streaming decoder.

Every message has a type byte and a fixed little-endian payload layout
(docs/protocol.md). :func:`encode` turns a message into wire bytes;
:class:`Decoder` takes arbitrary byte chunks from a serial port and returns
the well-formed messages in them, counting every frame it rejects and never
raising on garbage. The firmware (firmware/core/messages.cpp) implements the
same layouts; tests/vectors/ pins both to identical bytes.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field, fields
from typing import ClassVar

from sculptor.backends.teensy.framing import (
    MAX_ENCODED,
    PROTOCOL_VERSION,
    RawFrame,
    check_body,
    cobs_decode,
    encode_frame,
)
from sculptor.safety.ceilings import Ceilings

UNSOLICITED_SEQ = 0xFFFF
MAX_VALUE = 4095  # outputs are 12-bit levels: 0 = safe state, 4095 = full
MAX_BOARD_ID = 32
MAX_ENTRIES = 64  # ports of an identify, entries of a configure or counters
MAX_WORDS = 128  # values of a write, words of an inputs reply

# Device kinds (configure) and bits of a port's kinds mask (identify).
KIND_NONE, KIND_LED, KIND_SMA, KIND_MOTOR, KIND_IR, KIND_ALS, KIND_ACC = range(7)
KIND_NAMES = ("none", "led", "sma", "motor", "ir", "als", "acc")
OUTPUT_KINDS = frozenset({KIND_LED, KIND_SMA, KIND_MOTOR})
INPUT_WORDS = {KIND_IR: 1, KIND_ALS: 1, KIND_ACC: 3}
ACC_LSB_PER_G = 256  # ADXL345 full resolution, 3.9 mg per LSB

# Capability bits (identify).
CAP_NATIVE_PWM, CAP_PCA9685, CAP_ADXL345, CAP_WATCHDOG, CAP_SIMULATED, CAP_SMA_LIMITS, CAP_OUTPUT_ENABLE = (
    1 << i for i in range(7)
)
CAPABILITY_NAMES = ("native PWM", "PCA9685", "ADXL345", "watchdog", "simulated", "SMA limits", "output enable")

# Reset causes (identify).
RESET_POWER_ON, RESET_PIN, RESET_WATCHDOG, RESET_SOFTWARE = range(4)

# INPUTS flags.
FLAG_LIMITED, FLAG_TIMED_OUT, FLAG_SENSOR_FAULT, FLAG_OUTPUT_FAULT = 1, 2, 4, 8

# HEARTBEAT_ACK states.
STATE_UNCONFIGURED, STATE_RUNNING, STATE_SAFE = range(3)

# ERROR codes.
ERR_BAD_FRAME = 1
ERR_UNKNOWN_TYPE = 2
ERR_VERSION_MISMATCH = 3
ERR_NOT_CONFIGURED = 4
ERR_CONFIG_INVALID = 5
ERR_WRITE_COUNT = 6
ERR_VALUE_RANGE = 7
ERR_HOST_TIMEOUT = 8
ERR_BAD_PAYLOAD = 9
ERR_STALE_SESSION = 10
ERR_BAD_CHALLENGE = 11
ERR_SESSION_RUNNING = 12
ERROR_NAMES = {
    ERR_BAD_FRAME: "bad frame",
    ERR_UNKNOWN_TYPE: "unknown message type",
    ERR_VERSION_MISMATCH: "protocol version mismatch",
    ERR_NOT_CONFIGURED: "board not configured",
    ERR_CONFIG_INVALID: "configuration refused",
    ERR_WRITE_COUNT: "wrong number of output values",
    ERR_VALUE_RANGE: "output value out of range",
    ERR_HOST_TIMEOUT: "host silent: outputs in safe state",
    ERR_BAD_PAYLOAD: "payload does not match its type",
    ERR_STALE_SESSION: "not the board's current session (it timed out, was replaced or never began)",
    ERR_BAD_CHALLENGE: "the request does not carry the challenge of the board's latest identify "
                       "(another program identified the board since, or the request came late)",
    ERR_SESSION_RUNNING: "a session is running: the layout cannot change under it",
}

# LAYOUT sources: the firmware's build default, stored by `layout write`, or the stored one damaged
# (a write cut short: every output port limited, the default ceilings, until a layout is written again).
LAYOUT_BUILD, LAYOUT_STORED, LAYOUT_DAMAGED = 0, 1, 2


class PayloadError(ValueError):
    """A payload whose bytes do not fit its message type's layout."""


class _Reader:
    """Bounds-checked little-endian reads from one payload."""

    def __init__(self, data: bytes) -> None:
        self.data = data
        self.pos = 0

    def take(self, fmt: str) -> tuple:
        size = struct.calcsize("<" + fmt)
        if self.pos + size > len(self.data):
            raise PayloadError("payload too short")
        values = struct.unpack_from("<" + fmt, self.data, self.pos)
        self.pos += size
        return values

    def count(self, limit: int) -> int:
        (n,) = self.take("B")
        if n > limit:
            raise PayloadError(f"{n} entries, at most {limit}")
        return n

    def bytes(self, n: int) -> bytes:
        if self.pos + n > len(self.data):
            raise PayloadError("payload too short")
        self.pos += n
        return self.data[self.pos - n : self.pos]

    def done(self) -> None:
        if self.pos != len(self.data):
            raise PayloadError("payload too long")


class Message:
    """Base of all messages: a type byte and a payload layout."""

    TYPE: ClassVar[int]
    NAME: ClassVar[str]
    RESENDABLE: ClassVar[bool] = True
    """Whether sending the request twice does what sending it once does (link.py resends such a request
    the board reports damaged)."""

    def payload(self) -> bytes:
        return b""

    @classmethod
    def parse(cls, r: _Reader) -> Message:
        return cls()


@dataclass(frozen=True)
class IdentifyRequest(Message):
    """Host asks who the board is; answered in any protocol version.

    Not resendable: each IDENTIFY hands out a new challenge and revokes the
    last, so the reply to the first of two would carry a dead one.
    """

    TYPE: ClassVar[int] = 0x01
    NAME: ClassVar[str] = "identify_req"
    RESENDABLE: ClassVar[bool] = False


@dataclass(frozen=True)
class PortInfo:
    """One board port: which device kinds may sit on it, output resolution."""

    kinds: int
    bits: int

    def supports(self, kind: int) -> bool:
        return bool(self.kinds >> kind & 1)


@dataclass(frozen=True)
class Identify(Message):
    """The board's identity, firmware and protocol version and port map."""

    TYPE: ClassVar[int] = 0x81
    NAME: ClassVar[str] = "identify"
    protocol_version: int
    firmware: tuple[int, int, int]
    capabilities: int
    reset_cause: int
    board_id: str
    ports: tuple[PortInfo, ...]
    challenge: int = 0  # the next CONFIGURE must carry it; each IDENTIFY hands out a new one

    def payload(self) -> bytes:
        bid = self.board_id.encode("ascii")
        if len(bid) > MAX_BOARD_ID:
            raise ValueError(f"board id longer than {MAX_BOARD_ID} characters")
        head = struct.pack("<4BHBB", self.protocol_version, *self.firmware, self.capabilities, self.reset_cause, len(bid))
        ports = b"".join(struct.pack("<BB", p.kinds, p.bits) for p in self.ports)
        return head + bid + struct.pack("<B", len(self.ports)) + ports + struct.pack("<I", self.challenge)

    @classmethod
    def parse(cls, r: _Reader) -> Identify:
        pv, major, minor, patch, caps, cause, n = r.take("4BHBB")
        if n > MAX_BOARD_ID:
            raise PayloadError("board id too long")
        raw = r.bytes(n)
        if any(b < 0x20 or b > 0x7E for b in raw):
            raise PayloadError("board id is not printable ASCII")
        ports = tuple(PortInfo(*r.take("BB")) for _ in range(r.count(MAX_ENTRIES)))
        (challenge,) = r.take("I")
        return cls(pv, (major, minor, patch), caps, cause, raw.decode("ascii"), ports, challenge)


@dataclass(frozen=True)
class PortConfig:
    """What sits on one port, and limits of its own for an output on a limited port.

    A zero limit means the board's ceiling; a host may only tighten them
    (docs/protocol.md, CONFIGURE).
    """

    port: int
    kind: int
    max_on_ms: int = 0
    min_cool_ms: int = 0
    duty_permille: int = 0


_PORT_CONFIG = "BBHIH"


@dataclass(frozen=True)
class Configure(Message):
    """Host declares the devices on the board's ports and the safety timing, answering a challenge.

    ``challenge`` is the one of the board's latest IDENTIFY: a CONFIGURE that
    does not carry it (a late one of an old link) starts no session.
    """

    TYPE: ClassVar[int] = 0x02
    NAME: ClassVar[str] = "configure"
    challenge: int = 0
    host_timeout_ms: int = 0
    sample_period_ms: int = 0
    ports: tuple[PortConfig, ...] = ()

    def payload(self) -> bytes:
        head = struct.pack("<IHHB", self.challenge, self.host_timeout_ms, self.sample_period_ms, len(self.ports))
        return head + b"".join(
            struct.pack("<" + _PORT_CONFIG, p.port, p.kind, p.max_on_ms, p.min_cool_ms, p.duty_permille)
            for p in self.ports
        )

    @classmethod
    def parse(cls, r: _Reader) -> Configure:
        challenge, timeout, period = r.take("IHH")
        ports = tuple(PortConfig(*r.take(_PORT_CONFIG)) for _ in range(r.count(MAX_ENTRIES)))
        return cls(challenge, timeout, period, ports)


@dataclass(frozen=True)
class ConfigureAck(Message):
    """Board accepted a configuration: how many output values and input words."""

    TYPE: ClassVar[int] = 0x82
    NAME: ClassVar[str] = "configure_ack"
    n_outputs: int
    n_input_words: int

    def payload(self) -> bytes:
        return struct.pack("<BB", self.n_outputs, self.n_input_words)

    @classmethod
    def parse(cls, r: _Reader) -> ConfigureAck:
        return cls(*r.take("BB"))


def _pack_words(values: tuple[int, ...], fmt: str) -> bytes:
    return struct.pack(f"<B{len(values)}{fmt}", len(values), *values)


@dataclass(frozen=True)
class Write(Message):
    """All outputs of the board, one 12-bit level per configured output port."""

    TYPE: ClassVar[int] = 0x03
    NAME: ClassVar[str] = "write"
    values: tuple[int, ...] = ()

    def payload(self) -> bytes:
        return _pack_words(self.values, "H")

    @classmethod
    def parse(cls, r: _Reader) -> Write:
        return cls(r.take(f"{r.count(MAX_WORDS)}H"))


@dataclass(frozen=True)
class Inputs(Message):
    """Reply to a write: every configured input, sampled on the board's schedule.

    ``words`` are raw 16-bit words in port order: one unsigned 12-bit count
    per IR or light sensor, three signed words (x, y, z, 1/256 g) per
    accelerometer; :func:`input_values` interprets them.
    """

    TYPE: ClassVar[int] = 0x83
    NAME: ClassVar[str] = "inputs"
    board_ms: int
    flags: int
    words: tuple[int, ...]

    def payload(self) -> bytes:
        return struct.pack("<IB", self.board_ms, self.flags) + _pack_words(self.words, "H")

    @classmethod
    def parse(cls, r: _Reader) -> Inputs:
        board_ms, flags = r.take("IB")
        return cls(board_ms, flags, r.take(f"{r.count(MAX_WORDS)}H"))


@dataclass(frozen=True)
class Heartbeat(Message):
    """Host is alive; resets the board's host-silence timer."""

    TYPE: ClassVar[int] = 0x04
    NAME: ClassVar[str] = "heartbeat"


@dataclass(frozen=True)
class HeartbeatAck(Message):
    """Board is alive: its clock and whether it is configured or safe."""

    TYPE: ClassVar[int] = 0x84
    NAME: ClassVar[str] = "heartbeat_ack"
    board_ms: int
    state: int

    def payload(self) -> bytes:
        return struct.pack("<IB", self.board_ms, self.state)

    @classmethod
    def parse(cls, r: _Reader) -> HeartbeatAck:
        return cls(*r.take("IB"))


@dataclass(frozen=True)
class CountersRequest(Message):
    """Host asks for the maintenance counters."""

    TYPE: ClassVar[int] = 0x05
    NAME: ClassVar[str] = "counters_req"


@dataclass(frozen=True)
class CountersReset(Message):
    """Technician replaced an actuator: zero its counters (0xFF: every output port).

    Answered with COUNTERS; the board stores the zeroed counters at once.
    """

    TYPE: ClassVar[int] = 0x06
    NAME: ClassVar[str] = "counters_reset"
    port: int = 0xFF

    def payload(self) -> bytes:
        return struct.pack("<B", self.port)

    @classmethod
    def parse(cls, r: _Reader) -> CountersReset:
        return cls(*r.take("B"))


@dataclass(frozen=True)
class ActuatorCounters:
    """Wear of one actuator port (kept across power cycles) and its cool-down left now."""

    port: int
    kind: int
    activations: int
    on_ms: int
    limit_hits: int
    hold_ms: int = 0  # a limited port's cool-down left: it cannot be driven before


@dataclass(frozen=True)
class Counters(Message):
    """Board health and per-actuator maintenance counters."""

    TYPE: ClassVar[int] = 0x85
    NAME: ClassVar[str] = "counters"
    uptime_ms: int
    frames_ok: int
    frames_bad: int
    host_timeouts: int
    tx_dropped: int
    output_faults: int = 0  # writes that did not reach an output (I2C errors), retried until they did
    actuators: tuple[ActuatorCounters, ...] = ()

    def payload(self) -> bytes:
        head = struct.pack(
            "<6IB", self.uptime_ms, self.frames_ok, self.frames_bad, self.host_timeouts, self.tx_dropped,
            self.output_faults, len(self.actuators),
        )
        return head + b"".join(
            struct.pack("<BB4I", a.port, a.kind, a.activations, a.on_ms, a.limit_hits, a.hold_ms) for a in self.actuators
        )

    @classmethod
    def parse(cls, r: _Reader) -> Counters:
        head = r.take("6I")
        return cls(*head, tuple(ActuatorCounters(*r.take("BB4I")) for _ in range(r.count(MAX_ENTRIES))))


@dataclass(frozen=True)
class LayoutRequest(Message):
    """Host asks for the board's layout: its free ports and SMA ceilings."""

    TYPE: ClassVar[int] = 0x07
    NAME: ClassVar[str] = "layout_req"


class _LayoutFrame(Message):
    """LAYOUT and LAYOUT_SET: one byte (source or op), free_mask and the four ceilings, then their own fields,
    in declaration order."""

    FORMAT: ClassVar[str] = "BIHHHH"

    def payload(self) -> bytes:
        return struct.pack("<" + self.FORMAT, *(getattr(self, f.name) for f in fields(self)))

    @classmethod
    def parse(cls, r: _Reader) -> Message:
        return cls(*r.take(cls.FORMAT))


@dataclass(frozen=True)
class Layout(_LayoutFrame):
    """The board's own layout (docs/firmware.md, "SMA limits").

    Bit p of ``free_mask``: output port p carries no SMA wire and is not
    limited; every other output port is driven only within the ceilings.
    ``source`` says whether it is the firmware's build default, stored, or
    the safe layout of a board whose stored one is damaged (``LAYOUT_DAMAGED``).
    """

    TYPE: ClassVar[int] = 0x87
    NAME: ClassVar[str] = "layout"
    source: int
    free_mask: int
    max_on_ms: int
    min_cool_ms: int
    duty_permille: int
    window_ms: int

    @property
    def ceilings(self) -> Ceilings:
        return Ceilings(self.max_on_ms, self.min_cool_ms, self.duty_permille, self.window_ms)

    def free(self, port: int) -> bool:
        return bool(self.free_mask >> port & 1)


@dataclass(frozen=True)
class LayoutSet(_LayoutFrame):
    """Store a layout on the board (``op`` 0), or erase the stored one (1: back to the build default).

    ``challenge`` is the one of the board's latest IDENTIFY, as a CONFIGURE
    carries it: only the host that just identified the board changes which
    ports are limited, once. Refused without it (ERROR ``bad_challenge``),
    while a session runs (ERROR ``session_running``) and outside the
    firmware's bounds (ERROR ``config_invalid``); answered with LAYOUT.
    """

    TYPE: ClassVar[int] = 0x08
    NAME: ClassVar[str] = "layout_set"
    FORMAT: ClassVar[str] = _LayoutFrame.FORMAT + "I"
    op: int = 0
    free_mask: int = 0
    max_on_ms: int = 0
    min_cool_ms: int = 0
    duty_permille: int = 0
    window_ms: int = 0
    challenge: int = 0


@dataclass(frozen=True)
class Error(Message):
    """Board reports a refused request or an event such as a host timeout.

    ``ref_seq`` is the offending request's sequence number, or 0xFFFF.
    """

    TYPE: ClassVar[int] = 0xE0
    NAME: ClassVar[str] = "error"
    code: int
    detail: int = 0
    ref_seq: int = UNSOLICITED_SEQ

    def payload(self) -> bytes:
        return struct.pack("<BBH", self.code, self.detail, self.ref_seq)

    @classmethod
    def parse(cls, r: _Reader) -> Error:
        return cls(*r.take("BBH"))

    def describe(self) -> str:
        return f"{ERROR_NAMES.get(self.code, f'error {self.code}')} (detail {self.detail})"


MESSAGE_TYPES: dict[int, type[Message]] = {
    cls.TYPE: cls
    for cls in (
        IdentifyRequest,
        Identify,
        Configure,
        ConfigureAck,
        Write,
        Inputs,
        Heartbeat,
        HeartbeatAck,
        CountersRequest,
        CountersReset,
        Counters,
        LayoutRequest,
        Layout,
        LayoutSet,
        Error,
    )
}
# Types whose layout never changes between protocol versions.
VERSION_FREE_TYPES = frozenset({IdentifyRequest.TYPE, Identify.TYPE, Error.TYPE})


def encode(message: Message, seq: int, session: int = 0, version: int = PROTOCOL_VERSION) -> bytes:
    """Wire bytes of ``message`` with sequence number ``seq`` (0..0xFFFF) in ``session`` (0..2**32 - 1)."""
    return encode_frame(message.TYPE, seq, session, message.payload(), version)


def decode_payload(type_: int, payload: bytes) -> Message:
    """The message of a given type from its payload; raises PayloadError."""
    r = _Reader(payload)
    message = MESSAGE_TYPES[type_].parse(r)
    r.done()
    return message


@dataclass(frozen=True)
class Frame:
    """One received message with its envelope."""

    seq: int
    message: Message
    version: int = PROTOCOL_VERSION
    session: int = 0


@dataclass
class DecoderStats:
    """Frames accepted and rejected, by reason."""

    ok: int = 0
    cobs: int = 0
    crc: int = 0
    length: int = 0
    unknown_type: int = 0
    oversize: int = 0
    version: int = 0

    @property
    def rejected(self) -> int:
        return sum(getattr(self, f.name) for f in fields(self) if f.name != "ok")


@dataclass
class Decoder:
    """Streaming decoder: feed any byte chunks, get the good frames back.

    Bytes before the first delimiter after a start or an oversize frame are
    treated like any other segment. Empty segments (back-to-back ``0x00``)
    are ignored. Every other segment is either returned as a :class:`Frame`
    or counted once in :attr:`stats` under the reason it was rejected.
    """

    stats: DecoderStats = field(default_factory=DecoderStats)
    _buf: bytearray = field(default_factory=bytearray)
    _overflow: bool = False

    def feed(self, chunk: bytes) -> list[Frame]:
        frames: list[Frame] = []
        start = 0
        while True:
            end = chunk.find(0, start)
            if end < 0:
                self._collect(chunk[start:])
                return frames
            self._collect(chunk[start:end])
            frame = self._finish()
            if frame is not None:
                frames.append(frame)
            start = end + 1

    def _collect(self, part: bytes) -> None:
        if self._overflow:
            return
        self._buf += part
        if len(self._buf) > MAX_ENCODED:
            self._overflow = True
            self._buf.clear()

    def _finish(self) -> Frame | None:
        segment, overflow = bytes(self._buf), self._overflow
        self._buf.clear()
        self._overflow = False
        if overflow:
            self.stats.oversize += 1
            return None
        if not segment:
            return None
        return self._accept(segment)

    def _accept(self, segment: bytes) -> Frame | None:
        body = cobs_decode(segment)
        if body is None:
            self.stats.cobs += 1
            return None
        raw = check_body(body)
        if isinstance(raw, str):
            setattr(self.stats, raw, getattr(self.stats, raw) + 1)
            return None
        return self._message(raw)

    def _message(self, raw: RawFrame) -> Frame | None:
        if raw.type not in MESSAGE_TYPES:
            self.stats.unknown_type += 1
            return None
        if raw.version != PROTOCOL_VERSION and raw.type not in VERSION_FREE_TYPES:
            self.stats.version += 1
            return None
        try:
            message = decode_payload(raw.type, raw.payload)
        except PayloadError:
            self.stats.length += 1
            return None
        self.stats.ok += 1
        return Frame(raw.seq, message, raw.version, raw.session)


def input_layout(config: Configure) -> list[tuple[int, int, int]]:
    """(port, kind, axis) of every word of an INPUTS reply under ``config``."""
    layout = []
    for p in sorted(config.ports, key=lambda p: p.port):
        layout += [(p.port, p.kind, axis) for axis in range(INPUT_WORDS.get(p.kind, 0))]
    return layout


def output_ports(config: Configure) -> list[int]:
    """Ports in the order a WRITE under ``config`` carries their values."""
    return sorted(p.port for p in config.ports if p.kind in OUTPUT_KINDS)


def input_values(words: tuple[int, ...], layout: list[tuple[int, int, int]]) -> list[float]:
    """Raw readings from INPUTS words: 12-bit counts, or g for accelerometer axes."""
    if len(words) != len(layout):
        raise PayloadError(f"{len(words)} input words, configuration expects {len(layout)}")
    return [
        ((w - 0x10000 if w & 0x8000 else w) / ACC_LSB_PER_G) if kind == KIND_ACC else float(w)
        for w, (_, kind, _) in zip(words, layout)
    ]


def level_to_value(level: float) -> int:
    """A 0..1 output level as the 12-bit value a WRITE carries (clamped)."""
    return round(min(max(level, 0.0), 1.0) * MAX_VALUE)


def describe(frame: Frame) -> str:
    """One canonical line per frame; tests/vectors/ and the C++ tool print the same."""
    m = frame.message
    parts = [m.NAME, f"v={frame.version}", f"seq={frame.seq}", f"session={frame.session}"]
    for f in fields(m):
        value = getattr(m, f.name)
        if isinstance(value, tuple) and value and not isinstance(value[0], int):
            value = ";".join(",".join(str(getattr(item, g.name)) for g in fields(item)) for item in value)
        elif isinstance(value, tuple):
            value = ",".join(str(v) for v in value)
        parts.append(f"{f.name}={value}")
    return " ".join(parts)
