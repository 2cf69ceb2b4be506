"""Frame layer of the Teensy protocol (version 2): CRC-32, COBS and the frame envelope.

A frame on the wire is ``COBS(header + payload + crc) + b"\\x00"`` (see
docs/protocol.md). COBS leaves no zero byte inside a frame, so a receiver
resynchronises at the next ``0x00`` after any amount of garbage. The check is
CRC-32 as ``zlib.crc32`` computes it and COBS is the ``cobs`` package's (both
compiled code, ~1 us a frame); the firmware (firmware/core/frame.cpp,
cobs.cpp, crc32.cpp) has its own, and tests/vectors/ pins both to identical bytes.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass

from cobs import cobs

from sculptor.graph import BOARD_PROTOCOL as PROTOCOL_VERSION
HEADER = struct.Struct("<BBHIH")  # version, type, seq, session, payload length
HEADER_SIZE = HEADER.size
CRC = struct.Struct("<I")
CRC_SIZE = CRC.size
MAX_BODY = 512
MAX_PAYLOAD = MAX_BODY - HEADER_SIZE - CRC_SIZE
MAX_ENCODED = MAX_BODY + (MAX_BODY + 253) // 254
DELIMITER = 0

crc32 = zlib.crc32
"""CRC-32 (IEEE 802.3, reflected, init and final XOR 0xFFFFFFFF): crc32(b"123456789") == 0xCBF43926."""

cobs_encode = cobs.encode
"""Consistent Overhead Byte Stuffing, canonical form: the result holds no zero byte."""


def cobs_decode(data: bytes) -> bytes | None:
    """Invert :func:`cobs_encode`; None when ``data`` is not valid COBS."""
    try:
        return cobs.decode(data)
    except cobs.DecodeError:
        return None


@dataclass(frozen=True)
class RawFrame:
    """A frame whose envelope checked out: CRC and length are right."""

    version: int
    type: int
    seq: int
    session: int
    payload: bytes


def encode_frame(type_: int, seq: int, session: int, payload: bytes, version: int = PROTOCOL_VERSION) -> bytes:
    """Wire bytes of one frame, delimiter included."""
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"payload of {len(payload)} bytes exceeds the {MAX_PAYLOAD}-byte limit")
    body = HEADER.pack(version, type_, seq, session, len(payload)) + payload
    return cobs_encode(body + CRC.pack(crc32(body))) + b"\x00"


def check_body(body: bytes) -> RawFrame | str:
    """Split a decoded body into a :class:`RawFrame`, or name why it is bad.

    Checks in this order (the firmware uses the same): at least a header and
    a CRC (``"length"``), the CRC (``"crc"``), then the header's payload
    length against the body (``"length"``).
    """
    if len(body) < HEADER_SIZE + CRC_SIZE:
        return "length"
    (crc,) = CRC.unpack_from(body, len(body) - CRC_SIZE)
    if crc != crc32(memoryview(body)[:-CRC_SIZE]):
        return "crc"
    version, type_, seq, session, length = HEADER.unpack_from(body)
    if length != len(body) - HEADER_SIZE - CRC_SIZE:
        return "length"
    return RawFrame(version, type_, seq, session, body[HEADER_SIZE:-CRC_SIZE])
