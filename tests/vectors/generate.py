"""Regenerate the shared protocol test vectors (run deliberately, then review the diff).

    python tests/vectors/generate.py

The files are the pin: the Python codec (tests/firmware/test_codec.py) and
the C++ core (firmware/tools/vectors.cpp) must both reproduce them exactly.
The COBS and CRC cases are textbook values, independent of either codec.
legacy_v1.txt is not generated: it holds bytes recorded from the version 1 firmware.
"""

from __future__ import annotations

from pathlib import Path

from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.framing import CRC, HEADER, cobs_encode, crc32

HERE = Path(__file__).parent
V = p.PROTOCOL_VERSION
S = 0x5C0FFEE5  # a session number

FRAMES: list[tuple[str, p.Message, int, int, int]] = [
    ("identify_req", p.IdentifyRequest(), 1, S, V),
    ("identify_req_v9", p.IdentifyRequest(), 2, 0, 9),
    (
        "identify",
        p.Identify(V, (2, 0, 0), 0x6F, p.RESET_WATCHDOG, "c1",
                   (p.PortInfo(0x0E, 8), p.PortInfo(0x30, 12), p.PortInfo(0x40, 0)), 0xA1B2C3D4),
        1, S, V,
    ),
    ("identify_v3", p.Identify(3, (3, 1, 3), 0x01, 0, "teensy-123456", (), 7), 7, 1, 3),
    ("configure_empty", p.Configure(0xA1B2C3D4), 3, S, V),
    (
        "configure",
        p.Configure(
            0xA1B2C3D4,
            200,
            1,
            (
                p.PortConfig(0, p.KIND_LED),
                p.PortConfig(8, p.KIND_SMA, 2000, 8000, 200),
                p.PortConfig(9, p.KIND_SMA, 500, 70000),
                p.PortConfig(24, p.KIND_IR),
                p.PortConfig(36, p.KIND_ACC),
            ),
        ),
        4, S, V,
    ),
    ("configure_ack", p.ConfigureAck(3, 4), 4, S, V),
    ("write_empty", p.Write(()), 5, S, V),
    ("write", p.Write((0, 4095, 2048, 1, 256)), 0xFFFE, 0xFFFFFFFF, V),
    ("inputs", p.Inputs(123456789, p.FLAG_LIMITED | p.FLAG_TIMED_OUT | p.FLAG_OUTPUT_FAULT, (1000, 4095, 0xFF00, 256, 0)),
     0xFFFE, S, V),
    ("inputs_empty", p.Inputs(0, 0, ()), 0, S, V),
    ("heartbeat", p.Heartbeat(), 256, S, V),
    ("heartbeat_ack", p.HeartbeatAck(0xFFFFFFFF, p.STATE_SAFE), 256, S, V),
    ("counters_req", p.CountersRequest(), 9, 0, V),
    ("counters_reset", p.CountersReset(8), 10, 0, V),
    ("counters_reset_all", p.CountersReset(), 11, 0, V),
    (
        "counters",
        p.Counters(60000, 5000, 3, 1, 0, 2, (p.ActuatorCounters(8, p.KIND_SMA, 12, 24000, 2, 7500),
                                              p.ActuatorCounters(0, p.KIND_LED, 1, 5, 0, 0))),
        9, 0, V,
    ),
    ("layout_req", p.LayoutRequest(), 12, 0, V),
    ("layout", p.Layout(p.LAYOUT_STORED, 0x00FF00FF, 2000, 8000, 200, 20000), 12, 0, V),
    ("layout_set", p.LayoutSet(0, 0x0000000F, 1500, 6000, 150, 60000, 0xA1B2C3D4), 13, S, V),
    ("layout_set_erase", p.LayoutSet(1, challenge=7), 14, S, V),
    ("layout_damaged", p.Layout(p.LAYOUT_DAMAGED, 0, 2000, 8000, 200, 20000), 15, S, V),
    ("error_timeout", p.Error(p.ERR_HOST_TIMEOUT), 0xFFFF, S, V),
    ("error_version", p.Error(p.ERR_VERSION_MISMATCH, V, 17), 17, S, V),
    ("error_stale", p.Error(p.ERR_STALE_SESSION, p.STATE_SAFE, 18), 18, S, V),
    ("write_full", p.Write(tuple(range(0, 4096, 178))), 42, S, V),
]


def _raw(type_: int, seq: int, payload: bytes, version: int = V, crc_delta: int = 0, length: int | None = None) -> bytes:
    body = HEADER.pack(version, type_, seq, S, len(payload) if length is None else length) + payload
    return cobs_encode(body + CRC.pack(crc32(body) ^ crc_delta)) + b"\x00"


BAD: list[tuple[str, str, bytes]] = [
    ("bad_crc", "crc", _raw(0x04, 1, b"", crc_delta=1)),
    ("bad_crc_payload", "crc", _raw(0x03, 2, b"\x01\x00\x10", crc_delta=0x80000000)),
    ("short_body", "length", cobs_encode(b"\x02\x04\x00\x01\x02\x03\x04\x05\x06\x07\x08\x09\x0a") + b"\x00"),
    ("length_field", "length", _raw(0x04, 3, b"", length=1)),
    ("payload_layout", "length", _raw(0x03, 4, b"\x02\x00\x10")),
    ("payload_trailing", "length", _raw(0x84, 4, b"\x00\x00\x00\x00\x01\x99")),
    ("unknown_type", "unknown_type", _raw(0x42, 5, b"")),
    ("version", "version", _raw(0x03, 6, b"\x00", version=3)),
    ("version_1_error", "length", bytes.fromhex("0601e0ffff04070104ffff0f4900")),  # legacy_v1.txt bad_frame_v1
    ("bad_cobs_short", "cobs", b"\x05\x01\x02\x00"),
    ("bad_cobs_overrun", "cobs", b"\x09\x01\x01\x01\x00"),
    ("oversize", "oversize", b"\x01" * 600 + b"\x00"),
]

COBS = [b"", b"\x00", b"\x00\x00", b"\x11\x22\x00\x33", b"\x11\x22\x33\x44", b"\x11\x00\x00\x00",
        bytes(range(1, 255)), bytes(range(0, 255)), bytes(range(1, 256)), bytes(range(2, 256)) + b"\x00"]
CRC_CASES = [b"123456789", b"", b"\x00", b"\xff" * 4, bytes(range(256)) * 2]


def main() -> None:
    with open(HERE / "frames.txt", "w") as f:
        f.write("# name\tcanonical message (protocol.describe)\twire bytes (hex, delimiter included)\n")
        for name, message, seq, session, version in FRAMES:
            frame = p.Frame(seq, message, version, session)
            f.write(f"{name}\t{p.describe(frame)}\t{p.encode(message, seq, session, version).hex()}\n")
    with open(HERE / "bad_frames.txt", "w") as f:
        f.write("# name\treject reason\twire bytes (hex, delimiter included)\n")
        for name, reason, wire in BAD:
            f.write(f"{name}\t{reason}\t{wire.hex()}\n")
    with open(HERE / "cobs.txt", "w") as f:
        f.write("# data (hex, '-' = empty)\tCOBS encoding (hex, no delimiter)\n")
        for data in COBS:
            f.write(f"{data.hex() or '-'}\t{cobs_encode(data).hex()}\n")
    with open(HERE / "crc.txt", "w") as f:
        f.write("# data (hex, '-' = empty)\tCRC-32 (IEEE 802.3, as zlib.crc32; hex)\n")
        for data in CRC_CASES:
            f.write(f"{data.hex() or '-'}\t{crc32(data):08x}\n")


if __name__ == "__main__":
    main()
