"""Recognise a board still running the protocol version 1 firmware (sculptor 0.1).

Version 2 changed the frame envelope (a session number in the header, CRC-32
instead of CRC-16), so a version 1 board cannot read a version 2 IDENTIFY_REQ
and a version 2 host cannot read its answer. When a board does not answer,
the host asks once more in version 1's framing: a board that answers that is
named with its firmware and the fix (reflash), instead of "does not answer".
Only this probe speaks version 1; tests/vectors/legacy_v1.txt holds bytes
recorded from that firmware.
"""

from __future__ import annotations

import binascii
import struct
import time

import serial

from sculptor.backends.teensy.framing import cobs_decode, cobs_encode

V1_HEADER = struct.Struct("<BBHH")  # version, type, seq, payload length
V1_IDENTIFY_REQ, V1_IDENTIFY = 0x01, 0x81


def _crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE, version 1's frame check (binascii.crc_hqx with init 0xFFFF)."""
    return binascii.crc_hqx(data, 0xFFFF)


def probe_request(seq: int = 1) -> bytes:
    """A version 1 IDENTIFY_REQ on the wire."""
    body = V1_HEADER.pack(1, V1_IDENTIFY_REQ, seq, 0)
    return cobs_encode(body + struct.pack("<H", _crc16(body))) + b"\x00"


def parse_identify(segment: bytes) -> tuple[int, tuple[int, int, int]] | None:
    """(protocol version, firmware version) from a version 1 IDENTIFY segment, or None."""
    body = cobs_decode(segment)
    if body is None or len(body) < V1_HEADER.size + 2 + 4:
        return None
    (crc,) = struct.unpack_from("<H", body, len(body) - 2)
    if crc != _crc16(body[:-2]):
        return None
    _, type_, _, length = V1_HEADER.unpack_from(body)
    if type_ != V1_IDENTIFY or length != len(body) - V1_HEADER.size - 2:
        return None
    protocol, major, minor, patch = body[V1_HEADER.size : V1_HEADER.size + 4]
    return protocol, (major, minor, patch)


def probe(port: serial.SerialBase, timeout: float = 0.2) -> tuple[int, tuple[int, int, int]] | None:
    """Ask ``port`` in version 1's framing who it is; (protocol, firmware) when a version 1 board answers."""
    port.write(b"\x00" + probe_request())
    deadline = time.perf_counter() + timeout
    buffer = b""
    while time.perf_counter() < deadline:
        buffer += port.read(port.in_waiting or 1)
        *segments, buffer = buffer.split(b"\x00")
        for segment in segments:
            found = parse_identify(segment) if segment else None
            if found is not None:
                return found
    return None
