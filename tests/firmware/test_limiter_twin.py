"""The simulator's limiter is the board's: sculptor/safety/limiter.py against firmware/core/sma_limiter.cpp.

``fw-limiter`` replays step sequences through the C++ SmaLimiter; the numpy
twin must give the same allowed values, cool-downs and hit counts at every
step, for stepping all ports together or a few at a time, for equal or
different windows, across the clock's wraps and long gaps.
"""

from __future__ import annotations

import random
import subprocess

import numpy as np
import pytest

from sculptor.safety.ceilings import DEFAULT_CEILINGS, Ceilings
from sculptor.safety.limiter import SmaLimiterBank

DAY_MS = 86_400_000


def replay(build_dir, limits, holds, start, steps) -> list[str]:
    """The C++ limiter's answers: one line "allowed | cool-down left | hits" per step."""
    lines = [f"port {c.max_on_ms} {c.min_cool_ms} {c.duty_permille} {c.window_ms} {h} {start}" for c, h in zip(limits, holds)]
    lines += [f"step {t} {' '.join(map(str, req))}" for t, req in steps]
    done = subprocess.run([str(build_dir / "host" / "fw-limiter")], input="\n".join(lines) + "\n", capture_output=True,
                          text=True, check=True)
    return [" ".join(line.split()) for line in done.stdout.splitlines()]


def twin(bank: SmaLimiterBank, allowed) -> str:
    return " ".join(" ".join(map(str, v)) for v in (allowed, ["|"], bank.cool_left, ["|"], bank.hits))


def random_case(seed: int, same_window: bool):
    r = random.Random(seed)
    n = r.randint(1, 6)
    window = r.randint(1000, 30000)
    limits = [Ceilings(r.randint(50, 3000), r.randint(100, 20000), r.randint(1, 400),
                       window if same_window else r.randint(1000, 30000)) for _ in range(n)]
    holds = [r.choice([0, 0, r.randint(0, 20000)]) for _ in range(n)]
    start = r.choice([0, 2**31 - 50_000, 2**32 - 50_000, r.randrange(2**32)])
    steps, t = [], start
    for _ in range(2000):
        t = (t + r.choice([0, 0, 1, 1, 1, 2, 5, 62, 63, r.randint(0, 70_000)])) % 2**32
        steps.append((t, [r.choice([0, 4095, r.randint(0, 4095)]) if r.random() < 0.9 else 0 for _ in range(n)]))
    return r, limits, holds, start, steps


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("mode", ["together", "apart", "windows"])
def test_the_numpy_limiter_is_the_firmware_limiter(build_dir, seed, mode):
    r, limits, holds, start, steps = random_case(seed, same_window=mode != "windows")
    expected = replay(build_dir, limits, holds, start, steps)
    bank = SmaLimiterBank(limits, start, holds)
    n = len(limits)
    for k, ((t, req), want) in enumerate(zip(steps, expected)):
        if mode == "apart" and k > len(steps) // 2:  # some ports now, the others after, at the same time
            first = np.array(sorted(r.sample(range(n), r.randint(1, n))))
            rest = np.array([i for i in range(n) if i not in first], dtype=np.intp)
            allowed = np.zeros(n, dtype=np.int64)
            allowed[first] = bank.step(np.array(req)[first], t, first)
            if len(rest):
                allowed[rest] = bank.step(np.array(req)[rest], t, rest)
        else:
            allowed = bank.step(np.array(req), t)
        assert twin(bank, allowed) == want, (k, t, req)
    assert len(expected) == len(steps)


def test_a_port_idle_for_25_days_is_not_locked_out(build_dir):
    # defect 3: after 24.8 days without an on-period, before() compared against a stale deadline
    on = DEFAULT_CEILINGS.for_wire(2.0, 10.0)
    steps = [(t, [4095]) for t in range(0, 2500)]  # an on-period, cut at 2 s
    # 25 days off: stepped each minute here (steps of a port off and asked to stay off can be left out, exactly),
    # then each millisecond as on the board
    steps += [(2500 + k * 60_000, [0]) for k in range(1, 25 * DAY_MS // 60_000)]
    later = steps[-1][0] + 60_000
    steps += [(later - 1, [0]), (later, [4095]), (later + 1, [4095])]
    expected = replay(build_dir, [on], [0], 0, steps)
    assert expected[-1].split()[0] == "4095" and expected[-2].split()[0] == "4095"  # driven at once
    bank = SmaLimiterBank([on], 0, [0])
    answers = [twin(bank, bank.step(np.array(req), t)) for t, req in steps]
    assert answers == expected
