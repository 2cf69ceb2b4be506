"""Driver banks and the prescribed engine: cost per step at test-bed and larger sizes.

Run: python bench/drivers.py
Prints, per case, the median and the spread (min .. max) of several repeats.
The test bed has 36 LED drivers (12 Light LEDs, 12 Reflex motors, 12 Reflex
LED pairs) and 24 SMA controllers. The first case replays the targets the
banks get in `sculptor simulate examples/testbed.sculpt` (900 s, seed 1, the
runtime's 16 Hz I/O cycle: 14,399 steps); the synthetic cases change every
target every 20 steps, so the SMA on-time limiter is busy on every step.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from sculptor.backends.sim import SimBackend
from sculptor.drivers import LedDriverBank, SmaControllerBank
from sculptor.lang import compile_file
from sculptor.runtime.simulate import simulate
from sculptor.graph import Action, Compare, Prescribed, RandomActivation, Rule, Trigger
from sculptor.prescribed import PrescribedEngine

REPEATS = 7


def timed(fn, repeats: int = REPEATS) -> list[float]:
    """Wall seconds of `repeats` calls of fn()."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return times


def report(label: str, times: list[float], per: int, unit: str = "step") -> None:
    med = statistics.median(times)
    print(
        f"{label:<44} median {med:8.4f} s  (min {min(times):.4f} .. max {max(times):.4f})"
        f"  {med / per * 1e6:8.2f} us/{unit}"
    )


def drive(n_led: int, n_sma: int, steps: int, dt: float = 0.05):
    """A run of `steps` I/O steps of both banks with targets that change every 20 steps."""
    rng = np.random.default_rng(0)
    led, sma = LedDriverBank(np.full(n_led, 0.05)), SmaControllerBank(np.ones(n_sma))
    led_targets, sma_targets = rng.random((50, n_led)), rng.random((50, n_sma))

    def run():
        for i in range(steps):
            led.step(led_targets[(i // 20) % 50], dt)
            sma.step(sma_targets[(i // 20) % 50], dt)

    return run


def testbed_replay():
    """A run of both banks on the (targets, dt) sequence each gets in a 900 s test-bed simulation."""
    recorded = {}
    originals = {cls: cls.step for cls in (LedDriverBank, SmaControllerBank)}

    def recorder(original):
        def step(bank, targets, dt):
            recorded.setdefault(type(bank), (bank, []))[1].append((np.array(targets), dt))
            return original(bank, targets, dt)

        return step

    try:
        for cls, original in originals.items():
            cls.step = recorder(original)
        simulate(compile_file("examples/testbed.sculpt").graph, SimBackend(), duration=900, seed=1)
    finally:
        for cls, original in originals.items():
            cls.step = original

    def fresh(bank):
        meta, arrays = bank.get_state()
        return type(bank).from_state(meta, {k: np.zeros_like(v) if k.endswith("_") else v for k, v in arrays.items()})

    def run():
        for bank, sequence in recorded.values():
            step = fresh(bank).step
            for targets, dt in sequence:
                step(targets, dt)

    return run, len(next(iter(recorded.values()))[1])


def prescribed_run(ticks: int):
    rule = Rule(Trigger((Compare("ir", ">", 1000),), (Compare("ir", "<", 800),)), Action("set", 1.0, hold=3.0), ())
    spec = Prescribed((rule,), Action("set", 0.0), RandomActivation(1.0, 0.1, Action("set", 1.0), (), 0.05))
    readings = np.random.default_rng(0).choice([0.0, 900.0, 1500.0], size=ticks).tolist()

    def run():
        engine = PrescribedEngine(spec, seed=1)
        for i, r in enumerate(readings):
            engine.tick(float(i), {"ir": r})

    return run


def main() -> None:
    run, cycles = testbed_replay()
    report("test bed replay, 36 LED + 24 SMA, 900 s at 16 Hz", timed(run), cycles)
    steps = 18_000
    report("36 LED + 24 SMA, 900 s at 0.05 s", timed(drive(36, 24, steps)), steps)
    for scale in (10, 100, 1000):
        n = 60 * scale
        report(f"{n} LED + {n} SMA, 1,000 steps", timed(drive(n, n, 1000), 5), 1000)
    ticks = 60 * 900  # 60 Light-like nodes at 1 s for 900 s
    report("prescribed: 54,000 ticks (60 nodes x 900 s)", timed(prescribed_run(ticks)), ticks, "tick")


if __name__ == "__main__":
    main()
