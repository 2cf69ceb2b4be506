"""The cluster activity node: a Gaussian of how many big outputs are on (thesis 4.5.5).

Random activations become likelier as a few outputs of a cluster come on and
rarer again when most are on, so a cluster flickers into group behaviour
without ever all firing at once.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from sculptor.graph import ClusterActivity


def activation_probability(n: int, peak: float, mean: float, sigma: float, clamp: tuple[float, float]) -> float:
    """p = peak * exp(-(n - mean)^2 / (2 sigma^2)), clamped to `clamp` (thesis 4.5.5).

    The test bed used peak 0.5, mean 4.5, sigma 0.9 over 9 outputs, clamp (0, 0.5).
    """
    p = peak * math.exp(-((n - mean) ** 2) / (2.0 * sigma**2))
    return min(max(p, clamp[0]), clamp[1])


class ClusterActivityNode:
    """Counts the cluster's outputs above `active_above` and turns the count into p.

    Parameters
    ----------
    spec : ClusterActivity
        The node as compiled: which outputs count, the threshold and the Gaussian.
    """

    def __init__(self, spec: ClusterActivity):
        if not spec.sigma > 0:
            raise ValueError(f"cluster activity {spec.name}: 'sigma' must be positive, got {spec.sigma!r}")
        lo, hi = spec.clamp
        if not 0.0 <= lo <= hi <= 1.0:
            raise ValueError(f"cluster activity {spec.name}: 'clamp' must satisfy 0 <= lo <= hi <= 1, got {spec.clamp!r}")
        self.spec = spec
        self.count_ = 0
        self.probability_ = self._p(0)

    def _p(self, n: int) -> float:
        s = self.spec
        return activation_probability(n, s.peak, s.mean, s.sigma, s.clamp)

    def update(self, levels: Mapping[str, float]) -> float:
        """Count the active outputs in `levels` (keyed as in ``spec.counted``) and return p.

        Raises
        ------
        ValueError
            When a counted output is missing from `levels`.
        """
        missing = [name for name in self.spec.counted if name not in levels]
        if missing:
            raise ValueError(f"cluster activity {self.spec.name} counts {', '.join(missing)} but got no level for it")
        self.count_ = sum(1 for name in self.spec.counted if levels[name] > self.spec.active_above)
        self.probability_ = self._p(self.count_)
        return self.probability_

    def get_state(self) -> dict[str, float]:
        """Plain JSON-able state."""
        return {"count": self.count_, "probability": self.probability_}

    def set_state(self, state: Mapping[str, float]) -> None:
        """Restore :meth:`get_state` output."""
        self.count_ = int(state["count"])
        self.probability_ = float(state["probability"])
