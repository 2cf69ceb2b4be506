"""Reading scenario TOML files into :class:`Scenario` data, collecting every problem.

Each problem names the file, the line (of the key or its enclosing table),
the key path (array tables counted from 1: ``visitor[2].path[1].at``) and a
fix; nothing in a file can raise anything but :class:`ScenarioError`.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any

from sculptor import units
from sculptor.backends.sim.scenario import (
    Ambient,
    AmbientChange,
    EngineSwitch,
    PlacedObject,
    Problem,
    Scenario,
    ScenarioError,
    Touch,
    Visitor,
    Waypoint,
    line_of,
    suggest,
)
from sculptor.contracts.switching import ALL, ENGINES

_TIME_HINT = 'write seconds as a number (450) or a string with a unit ("450s", "500ms", "7.5min", "1h30m")'


class _Reader:
    """Collects problems while reading plain TOML data into dataclasses."""

    def __init__(self, lines: dict[str, int]) -> None:
        self.problems: list[Problem] = []
        self.lines = lines

    def problem(self, where: str, message: str, hint: str = "") -> None:
        self.problems.append(Problem(where, message, hint, line_of(self.lines, where)))

    def table(self, data: Any, where: str, allowed: tuple[str, ...], required: tuple[str, ...] = ()) -> dict | None:
        if not isinstance(data, dict):
            self.problem(where, f"expected a table, got {_kind(data)}", "see docs/simulation.md for the layout")
            return None
        for key in data:
            if key not in allowed:
                hint = suggest(key, allowed)
                self.problem(f"{where}.{key}" if where else key, f"unknown key '{key}'", hint)
        for key in required:
            if key not in data:
                self.problem(where, f"'{key}' is required", f"add {key} = ... to {where or 'the file'}")
        return data

    def time(self, data: dict, key: str, where: str, default: float | None = None) -> float | None:
        if key not in data:
            return default
        value = data[key]
        path = f"{where}.{key}"
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            self.problem(path, f"expected a time, got {_kind(value)}", _TIME_HINT)
            return default
        if isinstance(value, str):
            try:
                return units.parse_duration(value)
            except units.UnitError as exc:
                self.problem(path, f"'{value}' is not a time", exc.advice if exc.word else _TIME_HINT)
                return default
        if value < 0:
            self.problem(path, f"a time cannot be negative ({value})", "times count from the start of the run")
            return default
        return float(value)

    def number(
        self, data: dict, key: str, where: str, default: float | None = None, low: float = 0.0, high: float = float("inf")
    ) -> float | None:
        if key not in data:
            return default
        value = data[key]
        path = f"{where}.{key}"
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.problem(path, f"expected a number, got {_kind(value)}", f"write a plain number such as {max(low, 1.0):g}")
            return default
        if not low <= value <= high:
            span = f"between {low:g} and {high:g}" if high != float("inf") else f"at least {low:g}"
            self.problem(path, f"{value} is out of range", f"use a value {span}")
            return default
        return float(value)

    def text(self, data: dict, key: str, where: str, default: str | None = None, choices: tuple[str, ...] = ()) -> str | None:
        if key not in data:
            return default
        value = data[key]
        path = f"{where}.{key}"
        if not isinstance(value, str) or not value.strip():
            self.problem(path, f"expected a name in quotes, got {_kind(value)}", f'write {key} = "..."')
            return default
        if choices and value not in choices:
            self.problem(path, f"'{value}' is not one of {', '.join(choices)}", suggest(value, choices))
            return default
        return value

    def array(self, data: dict, key: str, where: str) -> list:
        value = data.get(key, [])
        if not isinstance(value, list):
            hint = f"write {key} = [ ... ]" if where else f"write one [[{key}]] table per {key}"
            self.problem(f"{where}.{key}" if where else key, f"expected a list, got {_kind(value)}", hint)
            return []
        return value


def _kind(value: Any) -> str:
    names = {bool: "true/false", int: "a number", float: "a number", str: "a string", list: "a list", dict: "a table"}
    return names.get(type(value), type(value).__name__)


def _key_lines(text: str) -> dict[str, int]:
    """Line of every table header and key, by key path (array tables 1-based: visitor[2].path)."""
    lines: dict[str, int] = {}
    counts: dict[str, int] = {}
    table = ""
    header = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\- ]+?)\s*\]\]?")
    assign = re.compile(r"^\s*([A-Za-z0-9_\-]+)\s*=")
    for number, line in enumerate(text.splitlines(), start=1):
        m = header.match(line)
        if m:
            name = m.group(2)
            if m.group(1) == "[[":
                counts[name] = counts.get(name, 0) + 1
                parent, _, last = name.rpartition(".")
                prefix = f"{_resolve(parent, counts)}." if parent else ""
                table = f"{prefix}{last}[{counts[name]}]"
            else:
                table = name
            lines.setdefault(table, number)
            continue
        m = assign.match(line)
        if m:
            lines.setdefault(f"{table}.{m.group(1)}" if table else m.group(1), number)
    return lines


def _resolve(parent: str, counts: dict[str, int]) -> str:
    """Key path of an array-table's parent: the latest element when it is itself an array table."""
    return f"{parent}[{counts[parent]}]" if parent in counts else parent


def load_scenario(path: str | Path) -> Scenario:
    """Read and check a scenario file.

    Raises
    ------
    ScenarioError
        When the file is missing, is not TOML, or any value is wrong; the
        message lists every problem with file:line, key path and a fix.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # an editor's byte-order mark is not TOML
    except FileNotFoundError:
        raise ScenarioError([Problem("", "no such scenario file", "check the path or pick one of examples/scenarios/")], str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError([Problem("", f"cannot read the file ({exc.__class__.__name__})", "it must be a UTF-8 text file")], str(path)) from None
    return parse_scenario(text, str(path))


def parse_scenario(text: str, source: str | None = None) -> Scenario:
    """Parse scenario TOML text (see :func:`load_scenario`)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"\(at line (\d+), column (\d+)\)", str(exc))
        message = re.sub(r"\s*\(at line \d+, column \d+\)", "", str(exc))
        line = int(m.group(1)) if m else None
        where = f"column {m.group(2)}" if m else ""
        raise ScenarioError([Problem(where, f"not valid TOML: {message}", 'check quotes, "=" signs and [brackets] on this line', line)], source) from None
    lines = _key_lines(text)
    r = _Reader(lines)
    r.table(data, "", ("scenario", "ambient", "visitor", "object", "touch", "switch"))
    head = r.table(data.get("scenario", {}), "scenario", ("name", "description", "duration", "steps")) or {}
    steps = head.get("steps")
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, int) or steps < 1):
        r.problem("scenario.steps", f"expected a whole number of steps >= 1, got {steps!r}", "write steps = 2500")
        steps = None
    duration = r.time(head, "duration", "scenario")
    if duration is not None and steps is not None:
        r.problem("scenario", "give either 'duration' or 'steps', not both", "remove one of them")
    scenario = Scenario(
        name=r.text(head, "name", "scenario", default=Path(source).stem if source else "scenario") or "scenario",
        description=r.text(head, "description", "scenario", default="") or "",
        duration=duration,
        steps=steps,
        visitors=tuple(v for i, item in enumerate(r.array(data, "visitor", ""), 1) if (v := _visitor(r, item, i))),
        objects=tuple(o for i, item in enumerate(r.array(data, "object", ""), 1) if (o := _object(r, item, i))),
        touches=tuple(t for i, item in enumerate(r.array(data, "touch", ""), 1) if (t := _touch(r, item, i))),
        ambient=_ambient(r, data.get("ambient", {})),
        switches=tuple(s for i, item in enumerate(r.array(data, "switch", ""), 1) if (s := _switch(r, item, i))),
        source=source,
        lines=lines,
    )
    if r.problems:
        raise ScenarioError(sorted(r.problems, key=lambda p: p.line or 0), source)
    return scenario


def _window(r: _Reader, d: dict, where: str) -> tuple[float, float] | None:
    start, end = r.time(d, "from", where), r.time(d, "until", where)
    if start is None or end is None:
        return None
    if end <= start:
        r.problem(f"{where}.until", f"ends ({end:g} s) before it starts ({start:g} s)", "make 'until' later than 'from'")
        return None
    return start, end


def _visitor(r: _Reader, item: Any, i: int) -> Visitor | None:
    where = f"visitor[{i}]"
    d = r.table(item, where, ("name", "radius", "path"), ("path",))
    if d is None:
        return None
    points, listed = [], r.array(d, "path", where)
    for j, p in enumerate(listed, 1):
        pw = f"{where}.path[{j}]"
        q = r.table(p, pw, ("at", "x", "y", "near", "distance"), ("at",))
        if q is None:
            continue
        at = r.time(q, "at", pw)
        near = r.text(q, "near", pw)
        x = r.number(q, "x", pw, low=-1e4, high=1e4)
        y = r.number(q, "y", pw, low=-1e4, high=1e4)
        if near is None and (x is None or y is None):
            r.problem(pw, "a path point needs x and y, or near", 'write {at = "10s", x = 1.0, y = -2.0} or {at = "10s", near = "c1.f0.ir_f"}')
            continue
        if at is not None:
            points.append(Waypoint(at, x, y, near, r.number(q, "distance", pw, default=0.3, high=10.0)))
    if listed and not points:
        return None
    times = [p.at for p in points]
    if times != sorted(times):
        r.problem(f"{where}.path", "path points are not in time order", "list them from the earliest 'at' to the latest")
        return None
    if not points:
        if "path" in d and isinstance(d["path"], list):
            r.problem(f"{where}.path", "a visitor needs at least one path point", 'add path = [{at = "0s", x = 0.0, y = -2.0}]')
        return None
    return Visitor(r.text(d, "name", where, default=f"visitor{i}") or f"visitor{i}", tuple(points),
                   r.number(d, "radius", where, low=0.01, high=2.0))


def _object(r: _Reader, item: Any, i: int) -> PlacedObject | None:
    where = f"object[{i}]"
    d = r.table(item, where, ("in_front_of", "from", "until", "distance", "radius"), ("in_front_of", "from", "until"))
    if d is None:
        return None
    sensor = r.text(d, "in_front_of", where)
    window = _window(r, d, where)
    distance = r.number(d, "distance", where, default=0.1, high=10.0)
    radius = r.number(d, "radius", where, low=0.005, high=2.0)
    if sensor is None or window is None:
        return None
    return PlacedObject(sensor, window[0], window[1], distance, radius)


def _touch(r: _Reader, item: Any, i: int) -> Touch | None:
    where = f"touch[{i}]"
    d = r.table(item, where, ("fin", "from", "until", "strength"), ("fin", "from", "until"))
    if d is None:
        return None
    unit = r.text(d, "fin", where)
    window = _window(r, d, where)
    strength = r.number(d, "strength", where, high=16.0)
    if unit is None or window is None:
        return None
    return Touch(unit, window[0], window[1], strength)


def _ambient(r: _Reader, item: Any) -> Ambient:
    d = r.table(item, "ambient", ("lux", "change"))
    if d is None:
        return Ambient()
    changes = []
    for j, c in enumerate(r.array(d, "change", "ambient"), 1):
        where = f"ambient.change[{j}]"
        q = r.table(c, where, ("at", "lux", "over"), ("at", "lux"))
        if q is None:
            continue
        at, lux = r.time(q, "at", where), r.number(q, "lux", where, high=1e6)
        over = r.time(q, "over", where, default=0.0)
        if at is not None and lux is not None:
            changes.append(AmbientChange(at, lux, over or 0.0))
    for a, b in zip(changes, changes[1:]):
        if b.at < a.at + a.over:
            r.problem("ambient.change", f"the change at {b.at:g} s starts before the one at {a.at:g} s has finished",
                      "list changes in time order, each after the previous one's 'at' + 'over'")
            break
    return Ambient(r.number(d, "lux", "ambient", high=1e6), tuple(changes))


def _switch(r: _Reader, item: Any, i: int) -> EngineSwitch | None:
    where = f"switch[{i}]"
    d = r.table(item, where, ("at", "target", "engine"), ("at", "engine"))
    if d is None:
        return None
    at = r.time(d, "at", where)
    engine = r.text(d, "engine", where, choices=ENGINES)
    target = r.text(d, "target", where, default=ALL)
    if at is None or engine is None or target is None:
        return None
    return EngineSwitch(at, target, engine)
