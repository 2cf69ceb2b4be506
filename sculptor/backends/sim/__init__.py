"""The simulated sculpture: physics of its devices and of its visitors, and scenario files.

The default backend, so every part of sculptor runs without hardware. See
docs/simulation.md for every model, its equations and constants, and the
scenario file format.
"""

from sculptor.backends.sim.backend import SimBackend
from sculptor.backends.sim.constants import Physics
from sculptor.backends.sim.scenario import EngineSwitch, Problem, Scenario, ScenarioError
from sculptor.backends.sim.scenario_file import load_scenario, parse_scenario
from sculptor.backends.sim.sculpture import SimDevice, SimSculpture, SmaSpec

__all__ = [
    "SimBackend",
    "Physics",
    "Scenario",
    "ScenarioError",
    "Problem",
    "EngineSwitch",
    "load_scenario",
    "parse_scenario",
    "SimDevice",
    "SimSculpture",
    "SmaSpec",
]
