"""What an `Action` does to a node's output level at one tick: set, ramp, pulse or hold."""

from __future__ import annotations

from sculptor.graph import Action

KINDS = ("set", "ramp", "pulse", "hold")

PHASE_TOLERANCE = 1e-9
"""Seconds; tick times built by repeated addition land a hair off the pulse edges."""


def check_action(action: Action, where: str) -> None:
    """Refuse an action the engine cannot run, naming where it sits and what to add."""
    if action.kind not in KINDS:
        raise ValueError(f"{where}: action kind {action.kind!r} is not one of {', '.join(KINDS)}")
    if not 0.0 <= action.level <= 1.0:
        raise ValueError(f"{where}: action level {action.level!r} must lie in [0, 1]")
    if action.kind == "ramp" and not (action.rate is not None and action.rate > 0):
        raise ValueError(f"{where}: a ramp needs a positive 'rate' (level change per second)")
    if action.kind == "pulse":
        if not (action.on_time and action.on_time > 0 and action.off_time is not None and action.off_time >= 0):
            raise ValueError(f"{where}: a pulse needs a positive 'on_time' and a non-negative 'off_time' in seconds")
    if action.hold is not None and action.hold < 0:
        raise ValueError(f"{where}: 'hold' must be a non-negative number of seconds")


def level_at(action: Action, current: float, since: float, dt: float) -> float:
    """The output level an action asks for.

    Parameters
    ----------
    action : Action
        The action in force.
    current : float
        The node's output level at the previous tick.
    since : float
        Seconds since this action came into force (pulse phase).
    dt : float
        Seconds since the previous tick (ramp step).
    """
    if action.kind == "set":
        return action.level
    if action.kind == "ramp":
        step = action.rate * dt
        return min(max(action.level, current - step), current + step)
    if action.kind == "pulse":
        phase = (since + PHASE_TOLERANCE) % (action.on_time + action.off_time)
        return action.level if phase < action.on_time else 0.0
    return current  # hold: keep whatever level the output has
