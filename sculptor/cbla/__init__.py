"""The Curiosity-Based Learning Algorithm engine (thesis chapter 3): pure numpy, no I/O."""

from sculptor.cbla.engine import CBLAEngine, RegionInfo, TickResult
from sculptor.cbla.params import DEFAULTS, DEFAULTS_BY_KIND, ParameterError, validate_params

__all__ = ["CBLAEngine", "DEFAULTS", "DEFAULTS_BY_KIND", "ParameterError", "RegionInfo",
           "TickResult", "validate_params"]
