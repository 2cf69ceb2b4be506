"""Safety property: whatever the targets and engine switches, no modelled SMA wire passes its limit.

The targets come from a scripted learner (hypothesis draws its levels, full
power included) and from the prescribed rules (an object in front of a Fin
IR asks for full power); switches between the two are random too. The
wires are the simulated sculpture's thermal models (docs/simulation.md).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings, strategies as st

from .graphs import small_graph
from sculptor.backends.sim import Scenario, SimBackend
from sculptor.backends.sim.scenario import PlacedObject
from sculptor.runtime import Switch, simulate


class WatchedSim(SimBackend):
    """The simulated sculpture, keeping each wire's hottest temperature past close()."""

    def close(self):
        self.peaks = self.sma_peaks()
        super().close()


class ScriptedLearner:
    """Plays back drawn levels as CBLA actions (the input of the property, not a model of CBLA)."""

    def __init__(self, levels):
        self.levels, self.i = levels, 0

    def _next(self):
        a = self.levels[self.i % len(self.levels)]
        self.i += 1
        return SimpleNamespace(action=np.array([a]), prediction=np.zeros(1), error=None, region=0, regions=1,
                               action_value=0.0, best_action=np.array([a]), epsilon=0.0, explored=False,
                               relative_action_value=0.0, m_max=1.0, idle=False)

    def tick(self, sensors):
        return self._next()

    def resume(self, sensors):
        return self._next()


levels = st.lists(st.one_of(st.just(1.0), st.just(0.0), st.floats(0.0, 1.0)), min_size=1, max_size=30)
switches = st.lists(
    st.tuples(st.floats(0.0, 60.0), st.sampled_from(["cbla", "prescribed"]),
              st.sampled_from([None, "c1", "c2", "c1.f0.half_fin", "c2.f1.half_fin"])),
    max_size=8,
)


@settings(max_examples=25, deadline=None)
@given(levels=levels, switches=switches, direct=st.booleans(), seed=st.integers(0, 2**16))
def test_no_sma_wire_ever_passes_its_limit(levels, switches, direct, seed):
    g = small_graph(clusters=2, lights=1, fins=2, fin_period=0.5, sma_driver=not direct)
    backend = WatchedSim(Scenario(objects=(PlacedObject("c1.f0.ir_f", 5.0, 40.0), PlacedObject("c2.f1.ir_f", 0.0, 60.0))))
    learners = {n.name: ScriptedLearner(levels) for n in g.nodes if n.kind == "half_fin"}
    simulate(g, backend, duration=60.0, seed=seed, learners=learners,
             switches=[Switch(t, e, s) for t, e, s in switches])
    limit = backend.physics.sma.limit
    assert len(backend.peaks) == 4 and max(backend.peaks.values()) <= limit


def test_the_property_can_fail_without_the_limits():
    """The same drive with the wire's declared max_level raised to full power does overheat
    the modelled wire: the property above is not vacuous."""
    import dataclasses

    g = small_graph(fins=1, fin_period=0.5, sma_driver=False)
    unsafe = dataclasses.replace(g, devices=tuple(
        dataclasses.replace(d, sma=dataclasses.replace(d.sma, max_level=1.0)) if d.sma else d for d in g.devices))
    backend = WatchedSim()
    learners = {n.name: ScriptedLearner([1.0]) for n in unsafe.nodes if n.kind == "half_fin"}
    simulate(unsafe, backend, duration=20.0, seed=0, learners=learners)
    assert max(backend.peaks.values()) > backend.physics.sma.limit
