"""The Curiosity-Based Learning Algorithm engine (thesis chapter 3): pure numpy, no I/O.

The engine's names load on first use, so the compiler can read the
parameter defaults (sculptor.cbla.params, no numpy) without importing the
engine.
"""

from __future__ import annotations

import importlib
from typing import Any

_HOME = {
    "CBLAEngine": "engine", "RegionInfo": "engine", "TickResult": "engine",
    "DEFAULTS": "params", "DEFAULTS_BY_KIND": "params", "ParameterError": "params",
    "validate_params": "params",
}

__all__ = sorted(_HOME)


def __getattr__(name: str) -> Any:
    if name in _HOME:
        return getattr(importlib.import_module(f"sculptor.cbla.{_HOME[name]}"), name)
    raise AttributeError(f"module 'sculptor.cbla' has no attribute {name!r}")
