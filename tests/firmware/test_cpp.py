"""The C++ side: shared vectors, fuzzing under ASan/UBSan, the Cortex-M4 compile check."""

from __future__ import annotations

import random
import subprocess
import time

from sculptor.backends.teensy import protocol as p
from tests.firmware.harness import BUILD, FIRMWARE, HostFirmware
from tests.conftest import require
from tests.firmware.vectors import VECTORS, rows


def test_cpp_core_agrees_with_every_shared_vector(build_dir):
    done = subprocess.run([str(build_dir / "host" / "fw-vectors"), str(VECTORS)], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    cases = sum(len(rows(name)) for name in ("crc.txt", "cobs.txt", "frames.txt", "bad_frames.txt"))
    lines = done.stdout.splitlines()
    assert len(lines) == cases and all(line.startswith("ok ") for line in lines)


def test_fuzz_frame_parser_and_core_under_sanitizers(build_dir):
    for seed in (1, 2, 3):
        done = subprocess.run(
            [str(build_dir / "asan" / "fw-fuzz"), str(seed), "20000"], capture_output=True, text=True, timeout=120
        )
        assert done.returncode == 0 and done.stderr == "", done.stderr[-3000:]
        words = done.stdout.split()
        stats = dict(zip(words[::2], map(int, words[1::2])))
        assert stats["ok"] > 1000 and stats["rejected"] > 1000  # both paths exercised
        assert stats["ok"] + stats["rejected"] == stats["segments"]


def test_sanitized_firmware_survives_garbage_on_its_pty(build_dir):
    # the harness fails the test on any sanitizer report the board prints
    rng = random.Random(7)
    with HostFirmware(build_dir / "asan" / "sculptor-fw", ("--quiet",)) as board:
        board.connect(p.Configure(ports=(p.PortConfig(8, p.KIND_SMA), p.PortConfig(24, p.KIND_IR))))
        for i in range(300):
            wire = bytearray(p.encode(p.Write((rng.randrange(5000),)), i, board.link().session))
            for _ in range(rng.randrange(4)):
                wire[rng.randrange(len(wire))] = rng.randrange(256)
            board.link().port.write(bytes(wire) + bytes(rng.randrange(256) for _ in range(rng.randrange(40))))
        board.link().port.write(b"\x00")
        time.sleep(0.2)
        assert isinstance(board.request(p.IdentifyRequest()), p.Identify)
        counters = board.request(p.CountersRequest())
        assert counters.frames_bad > 100
        assert board.proc.poll() is None


def test_arm_cortex_m4_compile_check():
    require("make", "arm-none-eabi-g++")
    done = subprocess.run(["make", "-s", "-C", str(FIRMWARE), f"BUILD={BUILD}", "arm-check"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "teensy_hal.o" in done.stdout and "board.o" in done.stdout
    assert "-DSCULPTOR_PCA_OE_PIN=2 -c teensy/teensy_hal.cpp" in done.stdout  # the output-enable variant too


def _stream(rng: random.Random) -> bytes:
    """Valid frames of every type, mutated frames and noise, in one stream."""
    frames = [bytes.fromhex(w) for _, _, w in rows("frames.txt")] + [bytes.fromhex(w) for _, _, w in rows("bad_frames.txt")]
    out = bytearray()
    for _ in range(200):
        pick = rng.random()
        if pick < 0.2:
            out += bytes(rng.randrange(256) for _ in range(rng.randrange(60)))
        else:
            frame = bytearray(rng.choice(frames))
            if pick < 0.6:
                for _ in range(rng.randrange(1, 4)):
                    frame[rng.randrange(len(frame))] = rng.randrange(256)
            out += frame
    return bytes(out) + b"\x00"


def test_cpp_and_python_decoders_count_the_same_on_mixed_streams(build_dir):
    for seed in range(25):
        data = _stream(random.Random(seed))
        done = subprocess.run([str(build_dir / "host" / "fw-vectors"), "--stream"], input=data, capture_output=True)
        assert done.returncode == 0
        words = done.stdout.decode().split()
        cpp = dict(zip(words[::2], map(int, words[1::2])))
        dec = p.Decoder()
        dec.feed(data)
        python = {name: getattr(dec.stats, name) for name in cpp}
        assert cpp == python, seed
        assert cpp["ok"] > 0 and sum(cpp.values()) > cpp["ok"]
