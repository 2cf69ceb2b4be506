"""No scenario text, however broken, produces anything but a ScenarioError or a Scenario."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from sculptor.backends.sim import Scenario, ScenarioError, parse_scenario

ROOT = Path(__file__).resolve().parents[2]
TEXTS = [p.read_text() for p in sorted((ROOT / "examples" / "scenarios").glob("*.toml"))]

toml_values = st.recursive(
    st.none().map(lambda _: '""') | st.integers(-5, 10**6).map(str) | st.floats(allow_nan=False, allow_infinity=False).map(repr)
    | st.text(max_size=8).map(lambda s: '"' + s.replace("\\", "").replace('"', "").replace("\n", "") + '"')
    | st.booleans().map(lambda b: str(b).lower()),
    lambda inner: st.lists(inner, max_size=3).map(lambda xs: "[" + ", ".join(xs) + "]"),
    max_leaves=6,
)
keys = st.sampled_from(["at", "x", "y", "near", "distance", "from", "until", "lux", "over", "fin", "in_front_of",
                        "engine", "target", "path", "duration", "steps", "name", "radius", "strength", "bogus"])
tables = st.sampled_from(["[scenario]", "[ambient]", "[[ambient.change]]", "[[visitor]]", "[[object]]", "[[touch]]",
                          "[[switch]]", "[[visitor.path]]", "[nonsense]"])


def _check(text: str) -> None:
    try:
        assert isinstance(parse_scenario(text, "fuzz.toml"), Scenario)
    except ScenarioError as exc:
        assert str(exc).startswith("fuzz.toml")


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(tables, st.lists(st.tuples(keys, toml_values), max_size=4)), max_size=5))
def test_random_structures(sections):
    _check("\n".join(h + "\n" + "\n".join(f"{k} = {v}" for k, v in kv) for h, kv in sections))


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(TEXTS), st.integers(0, 10**6), st.integers(1, 40), st.text(max_size=6))
def test_mutated_shipped_scenarios(text, at, length, insert):
    i = at % max(len(text), 1)
    _check(text[:i] + insert + text[i + length:])
