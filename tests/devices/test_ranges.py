"""What `validate` accepts is what runs (issue 18, defect 4), for every bounded option of every declaration.

For every numeric option of a board, every device kind, every driver kind,
a node and an activity node (their bounds from their one home:
sculptor.devices, sculptor.safety.ceilings, sculptor.lang.schemas), a
generated sculpture takes the option at each end of its declared range
(the end itself when closed, just inside when open, a large value when
unbounded) and at a value inside. Whenever `validate` passes, a 50-step
simulation must run with no configuration error; the value just outside a
bounded end must fail `validate` at that value's file:line:col. Another test
draws every option at once (seeded hypothesis examples), where the options
meet, and the CLI runs `simulate --steps 50` on the extreme files.
"""

from __future__ import annotations

import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sculptor.backends.sim import SimBackend
from sculptor.contracts.iorate import MAX_IO_RATE
from sculptor.lang import compile_source
from sculptor.lang.options import Opt
from sculptor.lang.schemas import declaration_kinds, schema
from sculptor.runtime.simulate import simulate
from sculptor.safety.ceilings import MIN_COOL_RATIO

NUMERIC = ("time", "period", "level", "number", "int")
LARGE = {"time": 20.0, "period": 20.0, "int": 100}
"""What an unbounded upper end becomes: far beyond any default (seconds for a time, samples for an int,
else 1e4), still a number the user might write, and small enough that 50 steps of the slowest node
simulate in a moment (a whole I/O cycle per sample)."""
TINY = 1e-6
"""How far inside an open end the value lies (a whole 1 for an int)."""


def bounded_options() -> list[tuple[str, Opt]]:
    """Every numeric option of every declaration kind, but the device ``address`` (an I2C address, not a quantity)."""
    return [(kind, o) for kind in declaration_kinds() for o in schema(kind)
            if o.type in NUMERIC and o.name != "address"]


def inside_values(o: Opt) -> list[float]:
    """The ends of ``o``'s range (just inside an open one) and a value in between."""
    step = 1 if o.type == "int" else TINY
    large = LARGE.get(o.type, 1e4)
    lo = -large if o.lo is None else o.lo + (step if o.lo_open else 0)
    hi = (lo + large if o.type != "level" else 1.0) if o.hi is None else o.hi - (step if o.hi_open else 0)
    mid = (lo + hi) / 2 if o.type != "int" else (lo + hi) // 2
    return sorted({lo, mid, hi})


def outside_values(o: Opt) -> list[float]:
    """A value just beyond each bounded end (the end itself when it is open)."""
    step = 1 if o.type == "int" else 0.5 * (1 if o.hi is None or o.lo is None else min(1.0, o.hi - o.lo))
    out = []
    if o.lo is not None:
        out.append(o.lo if o.lo_open else o.lo - step)
    if o.hi is not None:
        out.append(o.hi if o.hi_open else o.hi + step)
    return out


def written(o: Opt, v: float) -> str:
    """``v`` as a `.sculpt` file writes a value of ``o``'s type."""
    text = str(int(v)) if o.type == "int" else repr(float(v))
    return text + (" s" if o.type in ("time", "period") else "")


@dataclass
class Sculpture:
    """A one-cluster sculpture with one of every device kind, every driver kind, nodes and an activity node."""

    values: dict[tuple[str, str], float]

    def option(self, kind: str, name: str) -> str:
        o = next(o for o in schema(kind) if o.name == name)
        return f"  {name} = {written(o, self.values[kind, name])}" if (kind, name) in self.values else ""

    def opts(self, kind: str) -> str:
        return "".join(self.option(kind, o.name) for o in schema(kind))

    def text(self) -> str:
        """The file, and where each option under test was written (line, column of its value)."""
        v = self.values
        wire_period = max(5.0, v.get(("sma_wire", "min_period"), 2.0))
        node_period = v.get(("node", "period"))
        sma_period = max(wire_period, node_period if node_period is not None else 0.0)
        period = f"  period = {written(Opt('period', 'period'), node_period)}" if node_period is not None else ""
        sma_node_period = f"  period = {written(Opt('period', 'period'), sma_period)}"
        samples = self.option("node", "samples")
        return "\n".join([
            'cluster c {',
            f'board b {{ {self.opts("board")} }}',
            f'led small {{ pin = "pwm0" {self.opts("led")} }}',
            f'high_power_led big {{ pin = "pwm1" {self.opts("high_power_led")} }}',
            f'vibration_motor motor {{ pin = "pwm2" {self.opts("vibration_motor")} }}',
            f'sma_wire wire {{ pin = "pwm3" {self.opts("sma_wire")} }}',
            f'ir_proximity ir {{ pin = "A0" {self.opts("ir_proximity")} }}',
            f'ambient_light als {{ pin = "A1" {self.opts("ambient_light")} }}',
            f'accelerometer acc {{ pin = "mux0" {self.opts("accelerometer")} }}',
            f'led_driver ramp {{ drives = small {self.opts("led_driver")} }}',
            f'led_driver ramp2 {{ drives = big {self.opts("led_driver")} }}',
            f'led_driver buzz {{ drives = motor {self.opts("led_driver")} }}',
            f'sma_controller ctl {{ drives = wire {self.opts("sma_controller")} }}',
            f'average smooth {{ reads = acc.x {self.opts("average")} }}',
            f'node glow : light {{ output = ramp  inputs = [als, smooth]{period}{samples}  cbla {{ }} }}',
            f'node shine : light {{ output = ramp2  inputs = [ir]{period}{samples}  cbla {{ }} }}',
            f'node hum : reflex {{ output = buzz  inputs = [ir]{period}{samples}  cbla {{ }} }}',
            f'node bend : half_fin {{ output = ctl  inputs = [ir, acc.y]{sma_node_period}{samples}  cbla {{ }} }}',
            f'activity act {{ {self.opts("activity")} }}',
            '}',
            '',
        ])

    def where(self, kind: str, name: str) -> tuple[int, int]:
        """Line and column of the value of option ``name`` of the first ``kind`` declaration."""
        for number, line in enumerate(self.text().splitlines(), 1):
            if line.startswith(f"{kind} ") or (kind == "node" and line.startswith("node ")):
                at = line.index(f" {name} = ") + len(f" {name} = ") + 1
                return number, at
        raise AssertionError(f"{kind}.{name} not written")


def runs(text: str) -> tuple[bool, str]:
    """Whether ``text`` validates, and when it does, that 50 simulated steps raise nothing."""
    result = compile_source(text, "ranges.sculpt")
    if result.graph is None:
        return False, "; ".join(f"{d.code} {d.message}" for d in result.diagnostics if d.severity == "error")
    summary = simulate(result.graph, SimBackend(), steps=50, seed=0)
    assert summary.node_ticks > 0
    return True, ""


CASES = [(kind, o, v) for kind, o in bounded_options() for v in inside_values(o)]


@pytest.mark.parametrize("kind,o,value", CASES, ids=[f"{k}.{o.name}={v:g}" for k, o, v in CASES])
def test_a_value_validate_accepts_simulates(kind: str, o: Opt, value: float):
    ok, why = runs(Sculpture({(kind, o.name): value}).text())
    if not ok:  # refused in validate (another rule, such as E313 or E304): fine, as long as it says where
        assert "E9" not in why, why


def test_most_single_option_extremes_validate_so_the_implication_is_not_vacuous():
    accepted = sum(compile_source(Sculpture({(k, o.name): v}).text(), "r.sculpt").graph is not None for k, o, v in CASES)
    assert accepted >= 0.75 * len(CASES), f"only {accepted} of {len(CASES)} cases validate"


OUTSIDE = [(kind, o, v) for kind, o in bounded_options() for v in outside_values(o)]


@pytest.mark.parametrize("kind,o,value", OUTSIDE, ids=[f"{k}.{o.name}={v:g}" for k, o, v in OUTSIDE])
def test_a_value_outside_the_range_fails_validate_at_its_place(kind: str, o: Opt, value: float):
    sculpture = Sculpture({(kind, o.name): value})
    result = compile_source(sculpture.text(), "ranges.sculpt")
    line, col = sculpture.where(kind, o.name)
    assert result.graph is None
    assert any(d.code in ("E307", "E308") and (d.span.line, d.span.col) == (line, col) for d in result.diagnostics), (
        [(d.code, d.span.line, d.span.col, d.message) for d in result.diagnostics], (line, col))


def _draw(o: Opt) -> st.SearchStrategy[float]:
    ends = st.sampled_from(inside_values(o))
    lo, hi = inside_values(o)[0], inside_values(o)[-1]
    between = st.integers(int(lo), int(hi)) if o.type == "int" else st.floats(lo, hi, allow_nan=False)
    return st.one_of(ends, between)


def fitted(values: dict[tuple[str, str], float]) -> dict[tuple[str, str], float]:
    """``values`` with the rules between options met, as a designer who read the errors would write them:
    a board's cool-down at least twice its on-time (E307), the wire within its board's ceilings (E313), the
    controller within the wire's level (E306), a node period long enough for its samples (E304)."""
    v = dict(values)
    board_on = v[("board", "sma_max_on")]
    v[("board", "sma_cooldown")] = board_cool = max(v[("board", "sma_cooldown")], MIN_COOL_RATIO * board_on)
    v[("sma_wire", "max_on_time")] = on = min(v[("sma_wire", "max_on_time")], board_on)
    v[("sma_wire", "cooldown")] = min(3600.0, max(v[("sma_wire", "cooldown")], board_cool * on / board_on + 0.002))
    v[("sma_controller", "max_level")] = min(v[("sma_controller", "max_level")], v[("sma_wire", "max_level")])
    v[("node", "period")] = max(v[("node", "period")], (v[("node", "samples")] + 1) / MAX_IO_RATE)
    return v


VALIDATED: list[bool] = []


@settings(max_examples=12, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.fixed_dictionaries({(k, o.name): _draw(o) for k, o in bounded_options()}))
def test_every_option_drawn_at_once_validates_only_what_simulates(values):
    ok, why = runs(Sculpture(fitted(values)).text())
    assert ok or "E9" not in why, why
    VALIDATED.append(ok)


def test_most_drawn_sculptures_validate_so_the_implication_is_not_vacuous():
    assert len(VALIDATED) >= 12 and sum(VALIDATED) >= 0.5 * len(VALIDATED), (sum(VALIDATED), len(VALIDATED))


@pytest.mark.parametrize("end", [0, -1])
def test_the_cli_simulates_the_extreme_files_it_validates(end: int, tmp_path):
    values = {(k, o.name): inside_values(o)[end] for k, o in bounded_options()
              if k in ("led_driver", "sma_controller", "average")}
    path = tmp_path / "extreme.sculpt"
    path.write_text(Sculpture(values).text())
    sculptor = str(Path(sys.executable).with_name("sculptor"))
    check = subprocess.run([sculptor, "validate", str(path)], capture_output=True, text=True)
    assert check.returncode == 0, check.stdout + check.stderr
    run = subprocess.run([sculptor, "simulate", str(path), "--steps", "50"], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
