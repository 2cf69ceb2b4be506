"""Regenerate the shared protocol test vectors (run deliberately, then review the diff).

    python tests/vectors/generate.py

The files are the pin: the Python codec (tests/firmware/test_vectors.py) and
the C++ core (firmware/tools/vectors.cpp) must both reproduce them exactly.
The COBS and CRC cases are textbook values, independent of either codec.
"""

from __future__ import annotations

from pathlib import Path

from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.framing import HEADER, cobs_encode, crc16

HERE = Path(__file__).parent

FRAMES: list[tuple[str, p.Message, int, int]] = [
    ("identify_req", p.IdentifyRequest(), 1, 1),
    ("identify_req_v9", p.IdentifyRequest(), 2, 9),
    (
        "identify",
        p.Identify(1, (1, 0, 0), 0x2F, p.RESET_WATCHDOG, "c1", (p.PortInfo(0x0E, 8), p.PortInfo(0x30, 12), p.PortInfo(0x40, 0))),
        1,
        1,
    ),
    ("identify_v2", p.Identify(2, (2, 1, 3), 0x01, 0, "teensy-123456", ()), 7, 2),
    ("configure_empty", p.Configure(), 3, 1),
    (
        "configure",
        p.Configure(
            200,
            1,
            (
                p.PortConfig(0, p.KIND_LED),
                p.PortConfig(8, p.KIND_SMA, 2000, 8000, 200, 60000),
                p.PortConfig(9, p.KIND_SMA),
                p.PortConfig(24, p.KIND_IR),
                p.PortConfig(36, p.KIND_ACC),
            ),
        ),
        4,
        1,
    ),
    ("configure_ack", p.ConfigureAck(3, 4), 4, 1),
    ("write_empty", p.Write(()), 5, 1),
    ("write", p.Write((0, 4095, 2048, 1, 256)), 0xFFFE, 1),
    ("inputs", p.Inputs(123456789, p.FLAG_LIMITED | p.FLAG_TIMED_OUT, (1000, 4095, 0xFF00, 256, 0)), 0xFFFE, 1),
    ("inputs_empty", p.Inputs(0, 0, ()), 0, 1),
    ("heartbeat", p.Heartbeat(), 256, 1),
    ("heartbeat_ack", p.HeartbeatAck(0xFFFFFFFF, p.STATE_SAFE), 256, 1),
    ("counters_req", p.CountersRequest(), 9, 1),
    ("counters_reset", p.CountersReset(8), 10, 1),
    ("counters_reset_all", p.CountersReset(), 11, 1),
    (
        "counters",
        p.Counters(60000, 5000, 3, 1, 0, (p.ActuatorCounters(8, p.KIND_SMA, 12, 24000, 2), p.ActuatorCounters(0, p.KIND_LED, 1, 5, 0))),
        9,
        1,
    ),
    ("error_timeout", p.Error(p.ERR_HOST_TIMEOUT), 0xFFFF, 1),
    ("error_version", p.Error(p.ERR_VERSION_MISMATCH, 1, 17), 17, 1),
    ("write_full", p.Write(tuple(range(0, 4096, 178))), 42, 1),
]


def _raw(type_: int, seq: int, payload: bytes, version: int = 1, crc_delta: int = 0, length: int | None = None) -> bytes:
    body = HEADER.pack(version, type_, seq, len(payload) if length is None else length) + payload
    crc = (crc16(body) ^ crc_delta).to_bytes(2, "little")
    return cobs_encode(body + crc) + b"\x00"


BAD: list[tuple[str, str, bytes]] = [
    ("bad_crc", "crc", _raw(0x04, 1, b"", crc_delta=1)),
    ("bad_crc_payload", "crc", _raw(0x03, 2, b"\x01\x00\x10", crc_delta=0x8000)),
    ("short_body", "length", cobs_encode(b"\x01\x04\x00") + b"\x00"),
    ("length_field", "length", _raw(0x04, 3, b"", length=1)),
    ("payload_layout", "length", _raw(0x03, 4, b"\x02\x00\x10")),
    ("payload_trailing", "length", _raw(0x84, 4, b"\x00\x00\x00\x00\x01\x99")),
    ("unknown_type", "unknown_type", _raw(0x42, 5, b"")),
    ("version", "version", _raw(0x03, 6, b"\x00", version=2)),
    ("bad_cobs_short", "cobs", b"\x05\x01\x02\x00"),
    ("bad_cobs_overrun", "cobs", b"\x09\x01\x01\x01\x00"),
    ("oversize", "oversize", b"\x01" * 600 + b"\x00"),
]

COBS = [b"", b"\x00", b"\x00\x00", b"\x11\x22\x00\x33", b"\x11\x22\x33\x44", b"\x11\x00\x00\x00",
        bytes(range(1, 255)), bytes(range(0, 255)), bytes(range(1, 256)), bytes(range(2, 256)) + b"\x00"]
CRC = [b"123456789", b"", b"\x00", b"\xff" * 4]


def main() -> None:
    with open(HERE / "frames.txt", "w") as f:
        f.write("# name\tcanonical message (protocol.describe)\twire bytes (hex, delimiter included)\n")
        for name, message, seq, version in FRAMES:
            f.write(f"{name}\t{p.describe(p.Frame(seq, message, version))}\t{p.encode(message, seq, version).hex()}\n")
    with open(HERE / "bad_frames.txt", "w") as f:
        f.write("# name\treject reason\twire bytes (hex, delimiter included)\n")
        for name, reason, wire in BAD:
            f.write(f"{name}\t{reason}\t{wire.hex()}\n")
    with open(HERE / "cobs.txt", "w") as f:
        f.write("# data (hex, '-' = empty)\tCOBS encoding (hex, no delimiter)\n")
        for data in COBS:
            f.write(f"{data.hex() or '-'}\t{cobs_encode(data).hex()}\n")
    with open(HERE / "crc.txt", "w") as f:
        f.write("# data (hex, '-' = empty)\tCRC-16/CCITT-FALSE (hex)\n")
        for data in CRC:
            f.write(f"{data.hex() or '-'}\t{crc16(data):04x}\n")


if __name__ == "__main__":
    main()
