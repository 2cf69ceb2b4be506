"""The link's reply matching, property-tested with real bytes over a pty.

A scripted board answers every request with distractors first (garbage,
replies to other requests, replies of an earlier link, a damaged copy of the
right reply, unsolicited errors) and the right reply last: the link must
return exactly that reply.
"""

import os
import time
import threading
import tty

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sculptor.backends.teensy import protocol as p
from sculptor.backends.teensy.link import FrameLink
from sculptor.backends.teensy.port import open_port

RIGHT = (1234, 777, 4095)

distractor = st.one_of(
    st.binary(min_size=1, max_size=40).map(lambda b: ("garbage", b)),
    st.integers(1, 50).map(lambda d: ("other_seq", d)),
    st.integers(1, 2**32 - 1).map(lambda d: ("other_session", d)),
    st.integers(0, 8 * 20 - 1).map(lambda bit: ("damaged", bit)),
    st.just(("unsolicited", 0)),
)


def script(seq, session, distractors):
    """The bytes the board sends back for request ``seq`` of link ``session``."""
    right = p.encode(p.Inputs(5, 0, RIGHT), seq, session)
    out = b""
    for kind, arg in distractors:
        if kind == "garbage":
            out += arg + b"\x00"
        elif kind == "other_seq":
            out += p.encode(p.Inputs(5, 0, (1, 2, 3)), (seq - arg) % p.UNSOLICITED_SEQ, session)
        elif kind == "other_session":  # the same request number, of an earlier link: a late reply
            out += p.encode(p.Inputs(5, 0, (1, 2, 3)), seq, (session + arg) % 2**32)
        elif kind == "damaged":
            body = bytearray(right[:-1])
            body[arg // 8 % len(body)] ^= 1 << (arg % 8)
            out += bytes(body).replace(b"\x00", b"\x01") + b"\x00"
        elif kind == "bad_frame":  # the board saw a damaged frame: it cannot say whose
            out += p.encode(p.Error(p.ERR_BAD_FRAME, 4), p.UNSOLICITED_SEQ, 0)
        else:  # another link's host timeout: not news for this one
            out += p.encode(p.Error(p.ERR_HOST_TIMEOUT), p.UNSOLICITED_SEQ, (session + 1) % 2**32)
    return out + right


class ScriptedBoard:
    def __init__(self):
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.path = os.ttyname(self.slave)
        self.distractors = []
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self):
        decoder = p.Decoder()
        while True:
            try:
                data = os.read(self.master, 4096)
            except OSError:
                return
            for frame in decoder.feed(data):
                os.write(self.master, script(frame.seq, frame.session, self.distractors))


    def close(self):
        os.close(self.master)
        os.close(self.slave)


@pytest.fixture(scope="module")
def rig():
    board = ScriptedBoard()
    link = FrameLink("b0", open_port("b0", board.path, timeout=0.01), timeout=0.5)
    yield board, link
    link.close()
    board.close()


@settings(max_examples=60, deadline=None)
@given(distractors=st.lists(distractor, max_size=8))
def test_only_the_intact_reply_to_this_request_is_returned(rig, distractors):
    board, link = rig
    board.distractors = distractors
    reply = link.request(p.Write((0, 0)), p.Inputs)
    assert reply.words == RIGHT
    assert link.take_notes() == frozenset()  # another link's host timeout is none of this one's business


def test_a_late_reply_of_an_earlier_link_is_not_taken_by_the_next(rig):
    # defect 6: sequence numbers restart at 0 on every reconnect; a 300 ms-delayed reply
    # of the previous link was taken as the answer to the new link's first WRITE
    board, old = rig
    board.distractors = []
    new = FrameLink("b0", old.port, timeout=0.5)
    assert new.session != old.session and new._seq == 0
    board.distractors = [("other_session", (old.session - new.session) % 2**32)]  # old's reply to seq 0 first
    assert new.request(p.Write((0, 0)), p.Inputs).words == RIGHT
    assert new.stats.stray == 1


class LateAfterWrite:
    """A port whose writes return only once the board's answer is waiting: a host descheduled after sending."""

    def __init__(self, port):
        self._port = port

    def write(self, data):
        self._port.write(data)
        for _ in range(2000):
            if self._port.in_waiting:
                return
            time.sleep(0.001)

    def __getattr__(self, name):
        return getattr(self._port, name)


def test_a_reply_waiting_when_the_deadline_passed_is_still_taken(rig):
    board, link = rig
    board.distractors = []
    late = FrameLink("b0", LateAfterWrite(link.port), timeout=0.0)  # the deadline has passed before the first read
    assert late.request(p.Write((0, 0)), p.Inputs).words == RIGHT


@pytest.mark.parametrize("message,resent", [(p.Write((0, 0)), 1), (p.CountersRequest(), 1), (p.IdentifyRequest(), 0)])
def test_a_request_is_resent_after_a_damaged_frame_only_if_a_repeat_does_what_one_does(rig, message, resent):
    # a second IDENTIFY_REQ would revoke the challenge the first one's reply carries (review 17, finding 6)
    board, link = rig
    board.distractors = [("bad_frame", 0)]
    before = link.stats.resends
    assert link.request(message, p.Inputs).words == RIGHT  # the scripted board answers everything with INPUTS
    assert link.stats.resends - before == resent
