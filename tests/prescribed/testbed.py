"""The test bed's prescribed rules (facts file), written as runtime-graph data for the tests."""

from sculptor.graph import Action, Compare, Prescribed, RandomActivation, Rule, Trigger

OFF = Action("set", 0.0)


def above(name: str, value: float = 1000) -> Compare:
    return Compare(name, ">", value)


def below(name: str, value: float = 800) -> Compare:
    return Compare(name, "<", value)


def light(ir_f: str = "c1.f0.ir_f", probability: float | None = None, neighbours: tuple[str, ...] = ()) -> Prescribed:
    """On Fin IR > 1000: full for at least 3 s; off below 800; random every 1 s."""
    rule = Rule(Trigger((above(ir_f),), (below(ir_f),)), Action("set", 1.0, hold=3.0), ())
    random = RandomActivation(1.0, probability, Action("set", 1.0), neighbours, 0.05)
    return Prescribed((rule,), OFF, random)


def reflex(ir_s: str = "c1.f0.ir_s") -> Prescribed:
    """On scout IR > 1000: pulse full 1 s on / 1 s off; off below 800."""
    rule = Rule(Trigger((above(ir_s),), (below(ir_s),)), Action("pulse", 1.0, on_time=1.0, off_time=1.0), ())
    return Prescribed((rule,), OFF, None)


def half_fin(ir_f: str, own_scout: str, other_scout: str) -> Prescribed:
    """On Fin IR > 1000 bend, unless its own scout is quiet and the other side's is active."""
    rule = Rule(
        Trigger((above(ir_f),), (below(ir_f),)),
        Action("set", 1.0),
        (below(own_scout), above(other_scout)),
    )
    return Prescribed((rule,), OFF, None)
