"""Comparisons of raw readings against thresholds (the `Compare` of the runtime graph)."""

from __future__ import annotations

import operator
from collections.abc import Callable, Iterable, Mapping

from sculptor.graph import Compare

OPERATORS: dict[str, Callable[[float, float], bool]] = {
    ">": operator.gt,
    "<": operator.lt,
    ">=": operator.ge,
    "<=": operator.le,
}


def check_compare(compare: Compare, where: str) -> None:
    """Refuse a comparison the engine cannot evaluate, naming where it sits."""
    if compare.op not in OPERATORS:
        raise ValueError(f"{where}: comparison operator {compare.op!r} is not one of {', '.join(OPERATORS)}")


def reading(inputs: Mapping[str, float], name: str) -> float:
    """The reading called `name`, or a ValueError saying which input the tick lacks."""
    try:
        return float(inputs[name])
    except KeyError:
        raise ValueError(f"prescribed rule reads '{name}' but the tick's inputs have no such channel") from None


def holds(compare: Compare, inputs: Mapping[str, float]) -> bool:
    """Whether `compare` holds for this tick's inputs (a NaN reading never holds)."""
    return OPERATORS[compare.op](reading(inputs, compare.input), compare.value)


def all_hold(compares: Iterable[Compare], inputs: Mapping[str, float]) -> bool:
    """Every comparison holds (True for none)."""
    return all(holds(c, inputs) for c in compares)


def any_holds(compares: Iterable[Compare], inputs: Mapping[str, float]) -> bool:
    """At least one comparison holds (False for none)."""
    return any(holds(c, inputs) for c in compares)
