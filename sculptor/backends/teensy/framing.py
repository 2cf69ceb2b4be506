"""Frame layer of the Teensy protocol: CRC-16, COBS and the frame envelope.

A frame on the wire is ``COBS(header + payload + crc) + b"\\x00"`` (see
docs/protocol.md). COBS leaves no zero byte inside a frame, so a receiver
resynchronises at the next ``0x00`` after any amount of garbage. The same
rules are implemented in C++ in firmware/core/ (frame.cpp, cobs.cpp,
crc16.cpp); tests/vectors/ pins both to identical bytes.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

PROTOCOL_VERSION = 1
HEADER = struct.Struct("<BBHH")  # version, type, seq, payload length
HEADER_SIZE = HEADER.size
CRC_SIZE = 2
MAX_BODY = 512
MAX_PAYLOAD = MAX_BODY - HEADER_SIZE - CRC_SIZE
MAX_ENCODED = MAX_BODY + (MAX_BODY + 253) // 254
DELIMITER = 0


def _crc16_table() -> tuple[int, ...]:
    """The CRC of every byte value, so each data byte costs one lookup."""
    table = []
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
        table.append(crc)
    return tuple(table)


_CRC16_TABLE = _crc16_table()


def crc16(data: bytes, crc: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, xorout 0.

    Table-driven (one lookup per byte; the bit-by-bit loop cost 14 % of an
    exchange's host time). Check value: crc16(b"123456789") == 0x29B1.
    """
    table = _CRC16_TABLE
    for byte in data:
        crc = ((crc << 8) & 0xFFFF) ^ table[(crc >> 8) ^ byte]
    return crc


def cobs_encode(data: bytes) -> bytes:
    """Consistent Overhead Byte Stuffing: the result holds no zero byte.

    Canonical COBS: a run of 254 non-zero bytes is a 0xFF block, and no empty
    block follows one at the very end of the data.
    """
    out = bytearray()
    block = bytearray()
    ended_full = False
    for byte in data:
        ended_full = False
        if byte == 0:
            out.append(len(block) + 1)
            out += block
            block.clear()
            continue
        block.append(byte)
        if len(block) == 0xFE:
            out.append(0xFF)
            out += block
            block.clear()
            ended_full = True
    if block or not ended_full:
        out.append(len(block) + 1)
        out += block
    return bytes(out)


def cobs_decode(data: bytes) -> bytes | None:
    """Invert :func:`cobs_encode`; None when ``data`` is not valid COBS."""
    out = bytearray()
    i = 0
    while i < len(data):
        code = data[i]
        end = i + code
        if code == 0 or end > len(data) or 0 in data[i + 1 : end]:
            return None
        out += data[i + 1 : end]
        i = end
        if code < 0xFF and i < len(data):
            out.append(0)
    return bytes(out)


@dataclass(frozen=True)
class RawFrame:
    """A frame whose envelope checked out: CRC and length are right."""

    version: int
    type: int
    seq: int
    payload: bytes


def encode_frame(type_: int, seq: int, payload: bytes, version: int = PROTOCOL_VERSION) -> bytes:
    """Wire bytes of one frame, delimiter included."""
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"payload of {len(payload)} bytes exceeds the {MAX_PAYLOAD}-byte limit")
    body = HEADER.pack(version, type_, seq, len(payload)) + payload
    return cobs_encode(body + struct.pack("<H", crc16(body))) + b"\x00"


def check_body(body: bytes) -> RawFrame | str:
    """Split a decoded body into a :class:`RawFrame`, or name why it is bad.

    Checks in this order (the firmware uses the same): at least a header and
    a CRC (``"length"``), the CRC (``"crc"``), then the header's payload
    length against the body (``"length"``).
    """
    if len(body) < HEADER_SIZE + CRC_SIZE:
        return "length"
    (crc,) = struct.unpack_from("<H", body, len(body) - CRC_SIZE)
    if crc != crc16(body[:-CRC_SIZE]):
        return "crc"
    version, type_, seq, length = HEADER.unpack_from(body)
    if length != len(body) - HEADER_SIZE - CRC_SIZE:
        return "length"
    return RawFrame(version, type_, seq, body[HEADER_SIZE:-CRC_SIZE])
