"""INTERIM engines for runtime tests until sculptor.cbla / sculptor.prescribed are committed.
To be deleted when the real engines land."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np


class InterimLearner:
    def __init__(self, node, seed):
        self.rng = np.random.default_rng(seed)
        self.n = len(node.sensors)
        self.ticks = 0
        self.resumes = 0
        self.seen = []

    def _result(self, sensors):
        self.seen.append(np.array(sensors))
        a = self.rng.uniform()
        return SimpleNamespace(
            action=np.array([a]), prediction=np.zeros(self.n), error=0.1, region=0, regions=1,
            action_value=0.0, best_action=np.array([a]), epsilon=0.3, explored=False,
            relative_action_value=0.0, m_max=1.0, idle=False,
        )

    def tick(self, sensors):
        self.ticks += 1
        return self._result(sensors)

    def resume(self, sensors):
        self.resumes += 1
        return self._result(sensors)


class InterimRules:
    def __init__(self, graph, node, seed):
        self.compare = node.prescribed.rules[0].trigger.on[0]

    def tick(self, t, inputs):
        return 1.0 if inputs[self.compare.input] > self.compare.value else 0.0


FACTORIES = {"learner_factory": InterimLearner, "rule_factory": InterimRules}
