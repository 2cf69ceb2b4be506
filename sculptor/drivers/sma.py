"""SMA controller: a PI loop on a modelled wire temperature (thesis appendix C.1).

No temperature sensor fits on an SMA wire, so the controller tracks a desired
temperature inside its own first-order thermal model and drives the wire with
the same control signal (Figure C.1). Temperature is in model units: 0 is the
relaxed (longest) wire, 1 the fully contracted one, and 1 is the limit.

Model: the linear-in-duty form of (C.12), dT/dt = k_heat * u - k_cool * T,
solved exactly over a step of ``dt`` seconds with the output held (zero-order
hold):

    T <- T * d + (k_heat / k_cool) * (1 - d) * u,    d = exp(-k_cool * dt)

The original stepped it by Euler, T += (k_heat u - k_cool T) dt, which is
unstable once k_cool * dt >= 1 (a slow I/O cycle, a fast-cooling wire); the
exact step agrees with it to first order in dt and is stable for every
k_cool and dt the language accepts (issue 18, defect 4; docs/drivers.md).

The thesis writes ``k_heat * x**2`` for a voltage x (C.5); sculptor's output
is a PWM duty fraction whose mean power is linear in the duty, which is also
the form the original implementation used. At steady state T = 1 needs
u_c = k_cool / k_heat (the linear form of C.13b): the *model's* continuous
level (0.22 with the test-bed constants).

Safety, three independent limits inside the controller:

1. the output never exceeds ``max_level``, the declared highest level the
   wire may hold continuously;
2. the output is capped so that the next modelled T never exceeds 1, whatever
   the target sequence (exact for the step above);
3. an on-time limiter that does not trust the model: output above u_c (a
   boost, e.g. full power while heating) fills a budget of ``max_on_time``
   seconds that drains again at ``max_on_time / cooldown`` per second of no
   boost; when a boost would overfill it, the output is 0 for ``cooldown``
   seconds (thesis 4.5.2: full power no longer than about 2 s, cooling about
   10 s). So no boost lasts longer than ``max_on_time`` in a row, and short
   boosts with short gaps cannot add up to more than that 2 s : 10 s duty.

The PI integral only accumulates on steps whose output was not limited
(conditional integration), so limits never wind it up.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy import add, copyto, divide, equal, fmax, fmin, greater, multiply, subtract

from sculptor.devices import sma_wire
from sculptor.devices.drivers import SMA_CONTROLLER
from sculptor.graph import Device, Driver
from sculptor.drivers.params import ONE, ZERO, check_count, check_dt, param_vector
from sculptor.drivers.state import BankState, SingleDriver

T_LIMIT = 1.0
"""Model temperature of the fully contracted wire; never exceeded."""

ArrayLike = float | Sequence[float] | np.ndarray

_P = {p.name: p for p in SMA_CONTROLLER.properties + sma_wire.PROPERTIES if p.name != "max_level"}
_P["max_level"] = sma_wire.MAX_LEVEL
"""Each parameter's bounds and default, from their one home: the controller's row and the wire's kind."""


class SmaControllerBank(BankState):
    """Many SMA controllers stepped together over numpy arrays.

    Every parameter is a scalar (shared) or one value per controller.

    Parameters
    ----------
    max_level : array_like
        Highest output level the wire may hold continuously (0..1], a hard clamp.
    k_heat, k_cool : array_like
        Heating and cooling constants of the thermal model (C.12), per second.
    kp, ki : array_like
        PI gains on the temperature error.
    max_on_time : array_like
        Seconds of boost (output above k_cool/k_heat) the budget holds.
    cooldown : array_like
        Seconds of zero output after the budget overflows; also the time
        without boost that drains a full budget.
    """

    KIND = "sma_controller_bank"
    PARAMS = ("max_level", "k_heat", "k_cool", "kp", "ki", "max_on_time", "cooldown")
    STATE = ("levels_", "temp_", "integral_", "boost_time_", "cooldown_left_")

    def __init__(
        self,
        max_level: ArrayLike,
        k_heat: ArrayLike = _P["k_heat"].default,
        k_cool: ArrayLike = _P["k_cool"].default,
        kp: ArrayLike = _P["kp"].default,
        ki: ArrayLike = _P["ki"].default,
        max_on_time: ArrayLike = _P["max_on_time"].default,
        cooldown: ArrayLike = _P["cooldown"].default,
    ):
        n = int(np.size(max_level))
        self.max_level = param_vector(_P["max_level"], max_level, n)
        self.k_heat = param_vector(_P["k_heat"], k_heat, n)
        self.k_cool = param_vector(_P["k_cool"], k_cool, n)
        self.kp = param_vector(_P["kp"], kp, n)
        self.ki = param_vector(_P["ki"], ki, n)
        self.max_on_time = param_vector(_P["max_on_time"], max_on_time, n)
        self.cooldown = param_vector(_P["cooldown"], cooldown, n)
        self.continuous_level_ = self.k_cool * T_LIMIT / self.k_heat
        with np.errstate(divide="ignore"):
            self._drain_rate = np.where(self.cooldown > 0, self.max_on_time / self.cooldown, np.inf)
        # At a few dozen wires numpy's per-call cost dominates, so like operations on
        # different quantities share one call over adjacent rows of a block (see step).
        pi = np.zeros((4, n))  # integral, 1 - decayed T, error, level
        temps = np.zeros((2, n))  # decayed T, T
        goal = np.ones((2, n))  # 1, clean target
        scaled = np.zeros((3, n))  # ki * integral, guard, (kp + ki dt) * error
        increments = np.zeros((2, n))  # dt * error, heating gain * level
        self.integral_, self.levels_, self.temp_ = pi[0], pi[3], temps[1]
        self.boost_time_, self.cooldown_left_ = np.zeros(n), np.zeros(n)
        # Everything step touches, in one tuple: unpacking it is cheaper than ~20 attribute lookups.
        self._arrays = (
            pi[:3], pi[1:3], pi[2:], goal, goal[1], temps, temps[0], temps[1], *scaled, scaled,
            *increments, increments, np.zeros(n), self.levels_, self.integral_, self.boost_time_,
            self.cooldown_left_, self.max_level, self.continuous_level_, np.zeros(n, dtype=bool),
            np.zeros(n, dtype=bool),
        )
        self._dt = None
        self._zero_bytes, self._no_bytes = bytes(8 * n), bytes(n)  # all 0.0 / all False, for cheap any()
        self._view = self.levels_.view()
        self._view.flags.writeable = False

    @classmethod
    def from_params(
        cls, params: Sequence[Mapping[str, Any]], limits: Sequence[Any] | None = None
    ) -> SmaControllerBank:
        """A bank from the graph's ``Driver.params`` dicts and, optionally, each wire's ``SmaLimits``."""
        keys = ("max_level", "k_heat", "k_cool", "kp", "ki")
        kwargs: dict[str, Any] = {k: [p[k] for p in params] for k in keys}
        if limits is not None:
            kwargs["max_on_time"] = [lim.max_on_time for lim in limits]
            kwargs["cooldown"] = [lim.cooldown for lim in limits]
            kwargs["max_level"] = np.minimum(kwargs["max_level"], [lim.max_level for lim in limits])
        return cls(**kwargs)

    @classmethod
    def from_graph(cls, drivers: Sequence[Driver], devices: Sequence[Device]) -> SmaControllerBank:
        """A bank for the graph's ``drivers``, each held to the limits of the wire it drives."""
        return cls.from_params([d.params for d in drivers], [w.sma for w in devices])

    @property
    def levels(self) -> np.ndarray:
        """Current output levels (read-only view, updated in place by :meth:`step`)."""
        return self._view

    @property
    def temperatures(self) -> np.ndarray:
        """Modelled wire temperatures, 0 relaxed .. 1 contracted (a copy)."""
        return self.temp_.copy()

    def _prepare(self, dt: float) -> None:
        """Per-dt constants: the exact step's decay and heating gain, and the budget drain (once per dt)."""
        dt = check_dt(dt)
        decay = np.exp(-self.k_cool * dt)
        heat = self.k_heat * -np.expm1(-self.k_cool * dt) / self.k_cool  # k_heat (1 - d) / k_cool, exact for small k dt
        rates = np.stack([np.full(len(self), dt), heat])
        # Divisors, so the guard is (1 - decayed T) / heat to the last bit; a gain of 0 divides by inf.
        with np.errstate(divide="ignore", over="ignore"):
            divisors = np.stack([1.0 / self.ki, heat, 1.0 / (self.kp + self.ki * dt)])
        self._per_dt = (decay, divisors, rates, rates[0], self._drain_rate * dt)
        self._dt = dt

    def step(self, targets: Sequence[float] | np.ndarray, dt: float) -> np.ndarray:
        """Advance every controller by `dt` seconds toward its target temperature.

        Parameters
        ----------
        targets : array_like
            Desired temperatures 0..1 (a node's output); clipped, NaN means 0.
        dt : float
            Seconds since the previous step.

        Returns
        -------
        numpy.ndarray
            Output levels 0..max_level (the read-only :attr:`levels` view).
        """
        if dt != self._dt:
            self._prepare(dt)
        (integral_guard_error, guard_error, error_level, goal, target, temps, decayed, temp, ki_integral, guard,
         kp_error, scaled, de, heating, increments, wanted, u, integral, boost, cooldown_left, max_level,
         continuous_level, boosting, mask) = self._arrays
        decay, divisors, rates, dts, drain = self._per_dt
        check_count(targets, len(u))
        fmax(targets, ZERO, target)  # fmax drops NaN in favour of 0, the safe state
        fmin(target, ONE, target)
        multiply(temp, decay, decayed)
        subtract(goal, temps, guard_error)  # [1, target] - [decayed T, T]: 1 - decayed T, error
        # PI: wanted = kp e + ki (integral + e dt) = ki integral + (kp + ki dt) e.
        divide(integral_guard_error, divisors, scaled)
        add(ki_integral, kp_error, wanted)
        # Limits 1 and 2: the declared level and the model temperature; the guard
        # (1 - decayed T) / (heating gain) keeps the next T at most T_LIMIT.
        fmax(wanted, ZERO, u)
        fmin(u, max_level, u)
        fmin(u, guard, u)
        # Limit 3: the boost budget and cool-down, independent of the model. Each part
        # runs only when it can change something (most steps: no budget in use, no boost).
        zero, none = self._zero_bytes, self._no_bytes
        if cooldown_left.tobytes() != zero:  # a cooling wire gets 0, so it never boosts
            greater(cooldown_left, ZERO, mask)
            copyto(u, ZERO, where=mask)
            subtract(cooldown_left, dts, cooldown_left)
            fmax(cooldown_left, ZERO, cooldown_left)
        greater(u, continuous_level, boosting)
        boosted = boosting.tobytes() != none
        if boosted or boost.tobytes() != zero:
            if boosted:
                add(boost, dts, de)
            subtract(boost, drain, boost)
            fmax(boost, ZERO, boost)
            if boosted:  # only a boosting wire can overflow its budget: then 0 and a cool-down
                copyto(boost, de, where=boosting)
                greater(boost, self.max_on_time, mask)
                if mask.tobytes() != none:
                    copyto(u, ZERO, where=mask)
                    copyto(boost, ZERO, where=mask)
                    copyto(cooldown_left, self.cooldown, where=mask)
        # Conditional integration (only unlimited steps), then the exact step of the model.
        equal(u, wanted, mask)
        multiply(error_level, rates, increments)  # [error, level] * [dt, heating gain]
        add(integral, de, de)
        copyto(integral, de, where=mask)
        add(decayed, heating, temp)
        return self._view


class SmaController(SingleDriver):
    """One SMA controller: a bank of one, so the maths exists once.

    Parameters are those of :class:`SmaControllerBank`, as scalars.
    """

    BANK = SmaControllerBank

    def __init__(
        self,
        max_level: float = _P["max_level"].default,
        k_heat: float = _P["k_heat"].default,
        k_cool: float = _P["k_cool"].default,
        kp: float = _P["kp"].default,
        ki: float = _P["ki"].default,
        max_on_time: float = _P["max_on_time"].default,
        cooldown: float = _P["cooldown"].default,
    ):
        self._bank = SmaControllerBank(max_level, k_heat, k_cool, kp, ki, max_on_time, cooldown)

    @property
    def temperature(self) -> float:
        """The modelled wire temperature, 0 relaxed .. 1 contracted."""
        return float(self._bank.temp_[0])
