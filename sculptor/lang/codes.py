"""Every diagnostic code of the language: its title and what it means.

This is the one home of the list: the error-code table of docs/language.md
is generated from it (:func:`markdown_table`, registered in
sculptor/doctables.py), and a test checks that every code the compiler can
emit is here.
The first digit is the pass that reports it: 0 reading the file, 1 syntax,
2 names and structure (resolve), 3 whole-sculpture rules (check); W marks
a warning, 9 a bug in sculptor.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Code:
    """One diagnostic code."""

    code: str
    title: str
    meaning: str

    @property
    def severity(self) -> str:
        return "warning" if self.code.startswith("W") else "error"


CODES: dict[str, Code] = {c.code: c for c in (
    Code("E001", "not text", "the file is not UTF-8 text or holds NUL bytes (binary data)"),
    Code("E002", "too large", "the file is larger than 8 MB"),
    Code("E003", "unreadable", "the file cannot be read, or is a directory"),
    Code("E004", "nested too deep", "brackets, templates or repeats nested deeper than 100"),
    Code("E101", "unexpected token", "syntax: something unexpected, with the expected tokens in plain words"),
    Code("E102", "bad character", "a character that cannot appear here"),
    Code("E103", "not closed", "a bracket that is never closed (with where it opened), or a string not closed on its line"),
    Code("E104", "missing value", "a value is missing after `=` or after an action word"),
    Code("E105", "wrong arrow", "not a link arrow (`=>`, `-->`, `>`); links use `->`, `<-`, `<->`"),
    Code("E106", "unfinished", "the file ends in the middle of a statement"),
    Code("E107", "not a unit", "a word after a number that is not a unit (`5sec`, `50 mss`); the hint names the closest unit"),
    Code("E201", "missing include", "an included file does not exist"),
    Code("E202", "include cycle", "files include each other (the chain is shown)"),
    Code("E203", "unknown template", "`use` names no declared template"),
    Code("E204", "template recursion", "a template uses itself, directly or through others (the chain is shown)"),
    Code("E205", "template arguments", "too many, unknown, repeated or missing template arguments"),
    Code("E206", "twice", "something declared or set twice (names, options, templates, profiles, activity nodes)"),
    Code("E207", "undefined name", "a name that is not declared (\"did you mean ...?\")"),
    Code("E208", "unknown kind", "an unknown declaration kind or node kind (\"did you mean ...?\")"),
    Code("E209", "unknown option", "an unknown option or CBLA parameter (\"did you mean ...?\")"),
    Code("E210", "misplaced", "a statement in the wrong place (a cluster in a cluster, an activity node outside a cluster, ...)"),
    Code("E212", "cannot evaluate", "an expression that cannot be evaluated (interpolation, repeat bounds, division by zero, a keyword as a name)"),
    Code("E213", "unknown choice", "an unknown `--links` / `--profile` name or header default"),
    Code("E301", "wrong kind of thing", "a sensor used as an output, an actuator read as an input, a whole accelerometer where an axis is needed, a node reading its own output"),
    Code("E302", "used twice", "two writers of one actuator; one pin used twice on a board"),
    Code("E303", "not one output", "a node without exactly one output"),
    Code("E304", "period too short", "a node period shorter than its SMA wire's safe period, or too short for its "
                                     "`samples` at the fastest I/O rate (100 exchanges a second)"),
    Code("E305", "SMA without controller", "an SMA wire driven without an `sma_controller`"),
    Code("E306", "above the wire's limit", "an SMA controller allowed above the wire's continuous limit"),
    Code("E307", "out of range", "a value out of range (0 < b < 1, eps_min <= eps_max, windows >= 1, zoom_candidates > 3, ...)"),
    Code("E308", "wrong unit", "a unit of the wrong dimension (a time where a level is expected, ...)"),
    Code("E309", "impossible links", "a random link request that cannot be met"),
    Code("E310", "missing", "something required is missing (an option, a board, a node's inputs, a pulse's times, a ramp's rate, a cbla block for `start = cbla`, a `when` rule for `start = hybrid`)"),
    Code("E311", "malformed value", "a malformed value (a string where a name is expected, sigmoid with both k and (c, d), ...)"),
    Code("E312", "self-link", "a link from a node to itself"),
    Code("E313", "looser than the board", "an SMA wire's limits looser than its board's ceilings (a longer `max_on_time` than "
                                          "`sma_max_on`, or less cool-down per on-time than `sma_cooldown` per `sma_max_on`)"),
    Code("E314", "no such pin", "a device's `pin` that names no port of its board for the device's kind (`\"pwm99\"`, "
                                "`\"p9999\"`, an output on an analog input); docs/hardware.md lists the ports"),
    Code("W301", "unused device", "a device that nothing reads or drives (reported only when there are no errors)"),
    Code("W302", "link twice", "a link given twice"),
    Code("W303", "no nodes", "a sculpture without behaviour nodes"),
    Code("W304", "empty repeat", "a `repeat` over an empty range (`3..0`), which makes nothing"),
    Code("E999", "internal error", "a bug in sculptor: please report it with the file"),
)}


def markdown_table() -> str:
    """The error-code table of docs/language.md."""
    rows = ["| code | what | meaning |", "|---|---|---|"]
    rows += [f"| {c.code} | {c.title} | {c.meaning} |" for c in CODES.values()]
    return "\n".join(rows) + "\n"
