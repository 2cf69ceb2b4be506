"""Values at and just beyond each end of every CBLA parameter's declared range, for the table's tests.

A closed end is probed at the bound (inside) and at the next float, or
integer, beyond it (outside); an open end at the bound (outside) and a hair
inside it. Each probe carries the other parameters it needs to be judged on
its own: the form that makes the parameter matter (``activation = idle``
for the idle thresholds) and, where a rule ties it to another parameter, a
partner that keeps the rule (``eps_max = 1`` beside ``eps_min = 1``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from sculptor.cbla.params import FORMS, PARAMETERS, Param

#: Partners that keep a rule at a probe: (parameter, which end) -> other parameters.
PARTNERS: dict[tuple[str, str], dict[str, Any]] = {
    ("eps_min", "hi"): {"eps_max": 1.0},
    ("eps_max", "lo"): {"eps_min": 0.0},
    ("idle_exit_threshold", "lo"): {"idle_enter_threshold": 0.0},
    ("sigmoid_b", "hi"): {"sigmoid_d": 1 - 1e-10},
    ("sigmoid_d", "lo"): {"sigmoid_b": 1e-10},
    ("sigmoid_k", "lo"): {"sigmoid_c": None, "sigmoid_d": None},  # k, or c with d: the language clears the other
}
#: The form each parameter needs to take effect (its choice parameter set to the form's name).
_NEEDS = {param: {f.parameter: f.name} for f in FORMS for _, param in f.options}


@dataclass(frozen=True)
class Probe:
    """One value of one parameter, with what it needs beside it, and whether the table allows it."""

    name: str
    value: Any
    inside: bool
    end: str

    @property
    def overrides(self) -> dict[str, Any]:
        """The parameters to set: the probe's own, its form's and its partners'."""
        return {**_NEEDS.get(self.name, {}), **PARTNERS.get((self.name, self.end), {}), self.name: self.value}

    def __str__(self) -> str:
        return f"{self.name}={self.value!r}({'in' if self.inside else 'out'})"


def _beyond(param: Param, bound: float, direction: float) -> float:
    return int(bound + direction) if param.type == "int" else math.nextafter(bound, direction * math.inf)


def _hair(bound: float, direction: float) -> float:
    return bound + direction * 1e-9 * max(1.0, abs(bound))


def probes(param: Param) -> list[Probe]:
    """The probes of ``param``'s numeric bounds (none for a parameter without any)."""
    out = []
    for end, bound, is_open, direction in (("lo", param.lo, param.lo_open, -1.0), ("hi", param.hi, param.hi_open, 1.0)):
        if bound is None:
            continue
        if is_open:
            out += [Probe(param.name, bound, False, end), Probe(param.name, _hair(bound, -direction), True, end)]
        else:
            out += [Probe(param.name, bound, True, end), Probe(param.name, _beyond(param, bound, direction), False, end)]
    return out


#: Every probe of every bounded parameter.
ALL_PROBES: list[Probe] = [p for param in PARAMETERS for p in probes(param)]
