"""The tick record: one field list, and everything derived from it (docs/contracts.md "Tick records").

A node tick is recorded as the fields of :data:`FIELDS`, in this order.
From that one list come

- :class:`TickRecord`, the dataclass a sink sees (``TickBlock.records()``,
  ``Recorder.tick``);
- :data:`ROW_FIELDS` and :data:`ROW`, the packed row of float64 that a
  :class:`~sculptor.contracts.blocks.TickBlock` carries from the run to the
  recorder's writer process;
- :func:`table_columns`, the columns of the log's ``ticks`` table, in the
  order every existing log has them (docs/data.md, which a test holds to
  the same list).

Standard library only: the recorder's writer process reads this without numpy.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field, make_dataclass

from sculptor.contracts.switching import ACTORS


@dataclass(frozen=True)
class Kind:
    """How the values of one kind of field are typed, packed and stored.

    ``packed`` is where a packed tick carries the value: ``"row"`` (one
    float64 of the row, NaN for None), ``"vector"`` (float64 values after the
    rows, their count in the row), ``"name"`` (an int32 id beside the rows) or
    ``"engine"`` (the engine's code in the row). ``sql`` is the column type;
    ``VECTOR`` stands for TEXT (JSON) before schema 3 and BLOB from it on.
    """

    python: type
    sql: str
    packed: str


REAL = Kind(float, "REAL", "row")
INT = Kind(int, "INTEGER", "row")
FLAG = Kind(bool, "INTEGER", "row")
VECTOR = Kind(list, "VECTOR", "vector")
NAME = Kind(str, "INTEGER", "name")
ENGINE = Kind(str, "TEXT", "engine")


@dataclass(frozen=True)
class TickField:
    """One field of a tick record.

    Attributes
    ----------
    learner : bool
        Only a CBLA tick has it: None on a prescribed tick (and the record's default).
    from_result : bool
        Packed as it is from the CBLA engine's ``TickResult`` attribute of the same name.
    since : int
        The log schema version whose ``ticks`` table gained the column.
    constraint : str
        SQL after the column's type (``NOT NULL``, a reference).
    """

    name: str
    kind: Kind
    meaning: str
    learner: bool = False
    from_result: bool = False
    since: int = 1
    constraint: str = ""

    def column(self, vector_type: str, width: int = 0) -> str:
        """The column's definition in a ``CREATE TABLE`` (vectors as ``vector_type``; the name padded to ``width``)."""
        sql = vector_type if self.kind is VECTOR else self.kind.sql
        return " ".join(filter(None, (self.name.ljust(width), sql, self.constraint)))


#: Every field of a tick record, in record and table-column order (thesis appendix B "Packet Type").
FIELDS: tuple[TickField, ...] = (
    TickField("time", REAL, "run time in seconds", constraint="NOT NULL"),
    TickField("node", NAME, "the node that ticked", constraint="NOT NULL REFERENCES nodes(id)"),
    TickField("engine", ENGINE, "the engine that set the output: `cbla`, `prescribed` or, on a hybrid node, "
                                 "`reflex` (a reflex row between the node's ticks has no learner fields)"),
    TickField("sensors", VECTOR, "the normalised (0..1) sensor vector the engine saw, the averages of the node's "
                                 "period"),
    TickField("output", REAL, "the node's output level 0..1 (a vector output is stored as its mean)"),
    TickField("prediction", VECTOR, "S'(t+1) predicted for this tick's action", learner=True),
    TickField("error", REAL, "RMS error, over sensors, of the prediction the node's previous tick made for this "
                             "tick's sensors; none on a tick that learnt nothing, the first or the first after a "
                             "resume (exported as `prediction_error`)", learner=True),
    TickField("region", INT, "id of the region the action chosen at this tick falls in (the region of this tick's "
                             "prediction, and of the next exemplar); `error` scores the previous tick's prediction, "
                             "so it belongs to the previous row's `region` (`sculptor plot --kind error` groups it "
                             "so)", learner=True, from_result=True),
    TickField("regions", INT, "number of leaf regions", learner=True, from_result=True),
    TickField("action_value", REAL, "action value q of the region of the chosen action, made from the KGA's "
                                    "rewards by the `action_value` rule (thesis Figure 3.3, IAC steps 6-10; "
                                    "docs/cbla.md)",
              learner=True, from_result=True),
    TickField("best_action", REAL, "the action with the highest value in this state, as an output level 0..1 like "
                                   "`output`", learner=True),
    TickField("epsilon", REAL, "the exploration rate used (eq. 3.1)", learner=True, from_result=True),
    TickField("explored", FLAG, "whether this action was exploratory", learner=True, from_result=True),
    TickField("relative_action_value", REAL, "the relative action value (eq. 3.9)", learner=True, from_result=True),
    TickField("m_max", REAL, "the output cap of the sigmoid activation (eq. 3.6); 1 without it", learner=True,
              from_result=True),
    TickField("idle", FLAG, "whether the node was in threshold Idle Mode", learner=True, from_result=True),
)

#: The names of :data:`FIELDS`, in order.
TICK_FIELDS: tuple[str, ...] = tuple(f.name for f in FIELDS)
#: The fields packed as they are from the CBLA engine's ``TickResult``, in order.
RESULT_FIELDS: tuple[str, ...] = tuple(f.name for f in FIELDS if f.from_result)
#: The float64 values of a packed row: the fields packed in the row, in order (NaN for None),
#: then the engine's code and the prediction's length (-1: none).
ROW_FIELDS: tuple[str, ...] = (*(f.name for f in FIELDS if f.kind.packed == "row"), "engine", "prediction_length")
#: One packed row, in the machine's byte order (a row goes from the run to its recorder's writer on this machine).
ROW = struct.Struct(f"={len(ROW_FIELDS)}d")
#: The engine codes of packed rows: who set the output (:data:`~sculptor.contracts.switching.ACTORS`).
ENGINE_CODES: dict[str, int] = {name: code for code, name in enumerate(ACTORS, 1)}


def table_columns(version: int, vector_type: str) -> list[str]:
    """The column definitions of the log's ``ticks`` table at schema ``version`` (session first), aligned."""
    fields = [f for f in FIELDS if f.since <= version]
    width = max(len(f.name) for f in fields)
    return [f"{'session'.ljust(width)} INTEGER NOT NULL", *(f.column(vector_type, width) for f in fields)]


def _annotation(f: TickField) -> str:
    name = "list[float]" if f.kind is VECTOR else f.kind.python.__name__
    return f"{name} | None" if f.learner else name


TickRecord = make_dataclass(
    "TickRecord",
    [(f.name, _annotation(f), field(default=None)) if f.learner else (f.name, _annotation(f)) for f in FIELDS],
    namespace={"__doc__": "One node tick, with the fields of :data:`FIELDS` (docs/contracts.md \"Tick records\").\n\n"
                          "``sensors`` are the normalised inputs the engine saw (0..1), ``output`` the node's\n"
                          "commanded output level. Prescribed ticks leave the learner fields None.",
               "__module__": __name__},
)
