"""The Python codec: shared vectors, round trips, and a decoder that never raises."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy import legacy
from sculptor.backends.teensy.framing import MAX_ENCODED, cobs_decode, cobs_encode, crc32
from tests.firmware.vectors import rows, unhex


@pytest.mark.parametrize("data,crc", rows("crc.txt"))
def test_crc_vectors(data, crc):
    assert crc32(unhex(data)) == int(crc, 16)


@pytest.mark.parametrize("data,encoded", rows("cobs.txt"))
def test_cobs_vectors(data, encoded):
    assert cobs_encode(unhex(data)) == unhex(encoded)
    assert cobs_decode(unhex(encoded)) == unhex(data)


@pytest.mark.parametrize("name,text,wire", rows("frames.txt"), ids=lambda v: v if len(v) < 20 else "")
def test_frame_vectors_decode(name, text, wire):
    dec = p.Decoder()
    frames = dec.feed(unhex(wire))
    assert len(frames) == 1, dec.stats
    assert p.describe(frames[0]) == text
    f = frames[0]
    assert p.encode(f.message, f.seq, f.session, f.version) == unhex(wire)


@pytest.mark.parametrize("name,reason,wire", rows("bad_frames.txt"), ids=lambda v: v if len(v) < 20 else "")
def test_bad_frame_vectors_rejected_for_their_reason(name, reason, wire):
    dec = p.Decoder()
    assert dec.feed(unhex(wire)) == []
    assert getattr(dec.stats, reason) == 1
    assert dec.stats.rejected == 1 and dec.stats.ok == 0


def test_all_vectors_in_one_stream_byte_by_byte():
    good = [unhex(w) for _, _, w in rows("frames.txt")]
    bad = [unhex(w) for _, _, w in rows("bad_frames.txt")]
    stream = b"".join(g + b for g, b in zip(good, bad * (len(good) // len(bad) + 1)))
    dec = p.Decoder()
    out = [f for i in range(len(stream)) for f in dec.feed(stream[i : i + 1])]
    assert len(out) == len(good)
    assert dec.stats.rejected == len(good)


# --- hypothesis: round trips of every message -------------------------------------

u8 = st.integers(0, 0xFF)
u16 = st.integers(0, 0xFFFF)
u32 = st.integers(0, 0xFFFFFFFF)
sessions = st.one_of(st.just(0), u32)
words = st.lists(u16, max_size=p.MAX_WORDS).map(tuple)
messages = st.one_of(
    st.just(p.IdentifyRequest()),
    st.just(p.Heartbeat()),
    st.just(p.CountersRequest()),
    st.just(p.LayoutRequest()),
    st.builds(p.CountersReset, u8),
    st.builds(p.Layout, u8, u32, u16, u16, u16, u16),
    st.builds(p.LayoutSet, u8, u32, u16, u16, u16, u16, u32),
    st.builds(
        p.Identify,
        u8,
        st.tuples(u8, u8, u8),
        u16,
        u8,
        st.text(alphabet=st.characters(min_codepoint=0x20, max_codepoint=0x7E), max_size=32),
        st.lists(st.builds(p.PortInfo, u8, u8), max_size=p.MAX_ENTRIES).map(tuple),
        u32,
    ),
    # 48 entries fill a payload
    st.builds(p.Configure, u32, u16, u16, st.lists(st.builds(p.PortConfig, u8, u8, u16, u32, u16), max_size=48).map(tuple)),
    st.builds(p.ConfigureAck, u8, u8),
    st.builds(p.Write, words),
    st.builds(p.Inputs, u32, u8, words),
    st.builds(p.HeartbeatAck, u32, u8),
    st.builds(
        p.Counters, u32, u32, u32, u32, u32, u32,
        st.lists(st.builds(p.ActuatorCounters, u8, u8, u32, u32, u32, u32), max_size=24).map(tuple),
    ),
    st.builds(p.Error, u8, u8, u16),
)


@settings(max_examples=300, deadline=None)
@given(messages, u16, sessions, st.data())
def test_round_trip_through_arbitrary_chunks(message, seq, session, data):
    wire = p.encode(message, seq, session)
    assert 0 not in wire[:-1] and len(wire) - 1 <= MAX_ENCODED
    cuts = sorted(data.draw(st.lists(st.integers(0, len(wire)), max_size=6)))
    dec = p.Decoder()
    out = []
    for a, b in zip([0, *cuts], [*cuts, len(wire)]):
        out += dec.feed(wire[a:b])
    assert out == [p.Frame(seq, message, p.PROTOCOL_VERSION, session)]


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=2000), st.lists(st.integers(1, 64), max_size=40))
def test_garbage_never_raises_and_every_segment_is_accounted(garbage, sizes):
    dec = p.Decoder()
    out, pos = [], 0
    for size in [*sizes, len(garbage)]:
        out += dec.feed(garbage[pos : pos + size])
        pos += size
    out += dec.feed(b"\x00")  # flush the last segment
    segments = [s for s in garbage.split(b"\x00")]
    assert dec.stats.ok == len(out)
    # every non-empty segment (oversize ones merge no further) is either a frame or one reject
    assert dec.stats.ok + dec.stats.rejected == sum(1 for s in segments if s)


@settings(max_examples=300, deadline=None)
@given(messages, u16, st.lists(st.integers(0, 8 * 520 - 1), min_size=1, max_size=3, unique=True))
def test_errors_of_up_to_three_bits_in_a_body_are_rejected(message, seq, bits):
    body = bytearray(cobs_decode(p.encode(message, seq)[:-1]))
    for bit in {b % (8 * len(body)) for b in bits}:
        body[bit // 8] ^= 1 << bit % 8  # CRC-32 detects every error of up to 3 bits in frames this short
    dec = p.Decoder()
    assert dec.feed(cobs_encode(bytes(body)) + b"\x00") == []
    assert dec.stats.rejected == 1


def test_random_multi_byte_damage_is_rejected():
    # 2-4 random bytes replaced in a frame's body: CRC-16 let 2.5e-6 of such frames through
    # (some of them in-range WRITEs); CRC-32 lets through about 2.3e-10, none of these 200,000.
    rng = random.Random(17)
    accepted = damaged = 0
    for i in range(200_000):
        message = p.Write(tuple(rng.randrange(4096) for _ in range(rng.randrange(1, 16))))
        intact = cobs_decode(p.encode(message, i & 0xFFFF, 0x5C0FFEE5)[:-1])
        body = bytearray(intact)
        for _ in range(rng.randint(2, 4)):
            body[rng.randrange(len(body))] = rng.randrange(256)
        if body == intact:  # the new bytes happened to be the old ones: no damage
            continue
        damaged += 1
        accepted += len(p.Decoder().feed(cobs_encode(bytes(body)) + b"\x00"))
    assert damaged > 199_000 and accepted == 0


def test_oversize_is_counted_once_and_decoder_recovers():
    dec = p.Decoder()
    good = p.encode(p.Heartbeat(), 3)
    assert dec.feed(b"\x07" * 5000) == []
    assert dec.feed(b"\x07" * 5000 + b"\x00" + good) == [p.Frame(3, p.Heartbeat())]
    assert dec.stats.oversize == 1 and dec.stats.rejected == 1


def test_foreign_version_identify_and_error_still_decode():
    dec = p.Decoder()
    ident = p.Identify(3, (9, 0, 0), 0, 0, "x", (), 5)
    frames = dec.feed(p.encode(ident, 1, 7, version=3) + p.encode(p.Write((1,)), 2, 7, version=3))
    assert frames == [p.Frame(1, ident, 3, 7)]
    assert dec.stats.version == 1


def test_a_version_1_board_is_recognised_from_its_recorded_bytes():
    legacy_rows = {name: unhex(wire) for name, _, wire in rows("legacy_v1.txt")}
    assert legacy.probe_request() == legacy_rows["identify_req_v1"]
    assert legacy.parse_identify(legacy_rows["identify_v1"][:-1]) == (1, (1, 0, 0))
    assert legacy.parse_identify(legacy_rows["bad_frame_v1"][:-1]) is None  # not an identify
    dec = p.Decoder()  # a version 2 decoder rejects what a version 1 board says
    assert dec.feed(b"".join(legacy_rows.values())) == [] and dec.stats.rejected == 3


def test_input_values_and_layout():
    cfg = p.Configure(ports=(p.PortConfig(36, p.KIND_ACC), p.PortConfig(24, p.KIND_IR), p.PortConfig(3, p.KIND_LED)))
    layout = p.input_layout(cfg)
    assert layout == [(24, p.KIND_IR, 0), (36, p.KIND_ACC, 0), (36, p.KIND_ACC, 1), (36, p.KIND_ACC, 2)]
    assert p.input_values((1000, 256, 0xFF00, 0), layout) == [1000.0, 1.0, -1.0, 0.0]
    assert p.output_ports(cfg) == [3]
    with pytest.raises(p.PayloadError):
        p.input_values((1,), layout)


def test_level_to_value_clamps():
    assert [p.level_to_value(x) for x in (-1, 0, 0.5, 1, 2)] == [0, 0, 2048, 4095, 4095]


def test_entry_limits_are_layout_errors():
    dec = p.Decoder()
    assert dec.feed(p.encode(p.Write(tuple(range(p.MAX_WORDS + 1))), 1)) == []
    assert dec.stats.length == 1


def test_encode_refuses_oversize_payload():
    with pytest.raises(ValueError, match="498-byte"):
        p.encode(p.Write(tuple(range(249))), 0)
