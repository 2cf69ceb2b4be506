"""Tables in docs/ made from the code's own tables, so the docs cannot drift from them.

A generated table sits between two markers in a docs page::

    <!-- generated: cbla-language split -->
    | name | ... |
    <!-- end generated -->

``python -m sculptor.doctables [DOCS]`` rewrites every such block from
:data:`TABLES` (DOCS defaults to the source tree's docs/); ``--check`` only
lists the stale ones. tests/test_doctables.py fails while any is stale. It
is the one mechanism: a new generated table is one entry in :data:`TABLES`.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from sculptor import devices, units
from sculptor.cbla.params import ALIASES, FORMS, KINDS, PARAMETERS, Form, Param
from sculptor.contracts.ticks import FIELDS, FLAG, NAME, VECTOR
from sculptor.devices.base import Property
from sculptor.devices.drivers import DRIVERS
from sculptor.lang import codes
from sculptor.lang.cbla_params import SYNTAX

DOCS = Path(__file__).resolve().parents[1] / "docs"
_BLOCK = re.compile(r"(<!-- generated: (?P<name>[^>]+?) -->\n)(?P<body>.*?)(<!-- end generated -->)", re.S)


def _value(v: Any) -> str:
    if v is None:
        return "none"
    if isinstance(v, str):
        return f"`{v}`"
    if isinstance(v, tuple):
        return "..".join(f"{x:g}" for x in v)
    return f"{v:g}"


def _default(p: Param) -> str:
    values = [p.default_for(kind) for kind in KINDS]
    shown = " / ".join(map(_value, values)) if len(set(map(repr, values))) > 1 else _value(values[0])
    return f"{shown} ({p.optional_means})" if p.optional and p.default_for("generic") is None else shown


def _meaning(p: Param) -> str:
    where = p.equation if not p.equation or not p.equation[0].isdigit() else f"eq. {p.equation}"
    text = p.meaning + (f" ({where})" if where else "")
    return text + (f". Bounds: {p.why}." if p.why else "")


def _call(form: Form) -> str:
    shorts = [short for short, _ in form.options]
    ordered = shorts[:form.positional]
    named = [f"{s} = .." for s in shorts[len(ordered):]]
    return f"`{form.name}({', '.join(ordered + named)})`" if form.options else f"`{form.name}`"


def _written(p: Param) -> str:
    """How the language also writes ``p``: its aliases, its forms, or the option of a form that sets it."""
    ways = [f"`{alias}`" for alias, name in ALIASES.items() if name == p.name]
    own = [f for f in FORMS if f.parameter == p.name]
    ways += [w for f in own for w in ([f"`{f.name}`", _call(f)] if f.options else [f"`{f.name}`"])]
    ways += [f"`{short}` in `{f.name}(..)`" if short != p.name else f"in `{f.name}(..)`"
             for f in FORMS for short, name in f.options if name == p.name]
    ways += [SYNTAX[p.name]] if p.name in SYNTAX else []
    return ", ".join(ways)


_LANGUAGE_VALUES = {"int": "whole number", "number": "number", "fraction": "level"}


def _language_values(p: Param) -> str:
    if p.type in _LANGUAGE_VALUES:
        text = f"{_LANGUAGE_VALUES[p.type]} {p.interval()}" if p.interval() else "any number"
        return text + (", or %" if p.type == "fraction" else "")
    return {"choice": " / ".join(f"`{c}`" for c in p.choices), "model": "`linear` / `lasso`",
            "range": "lo..hi, lo < hi", "actions": "levels (numbers, or %)",
            "action": "a number or % within the actions"}[p.type]


def cbla_language(section: str) -> str:
    """docs/language.md: the parameters of one section, as the language writes them."""
    rows = ["| name | also written | values | default light / half_fin / reflex / generic | meaning |",
            "|---|---|---|---|---|"]
    rows += [f"| `{p.name}` | {_written(p)} | {_language_values(p)} | {_default(p)} | {_meaning(p)} |"
             for p in PARAMETERS if p.section == section]
    return "\n".join(rows) + "\n"


def cbla_engine() -> str:
    """docs/cbla.md: every parameter with its thesis symbol, what the engine accepts and its meaning."""
    rows = ["| thesis | parameter | accepted | unit | meaning |", "|---|---|---|---|---|"]
    for p in PARAMETERS:
        thesis = " ".join(filter(None, (p.symbol, f"({p.equation})" if p.equation else "")))
        thesis = thesis or ("(sculptor)" if p.section == "long runs" else "")
        rows.append(f"| {thesis} | `{p.name}` | {p.expected()} | {p.unit} | {_meaning(p)} |")
    return "\n".join(rows) + "\n"


def cbla_defaults() -> str:
    """docs/cbla.md: the default of every parameter for each node kind (`DEFAULTS_BY_KIND`)."""
    rows = ["| parameter | " + " | ".join(KINDS) + " |", "|---|" + "---|" * len(KINDS)]
    rows += [f"| `{p.name}` | " + " | ".join(_value(p.default_for(k)) for k in KINDS) + " |" for p in PARAMETERS]
    return "\n".join(rows) + "\n"


_STORED = {VECTOR: "; a blob of little-endian float64, 8 bytes per value (see Querying)", FLAG: "; 1 or 0",
           NAME: "; `nodes.id`"}


def tick_columns() -> str:
    """docs/data.md: the ``ticks`` table's columns, from the tick record's field list."""
    rows = ["| column | meaning |", "|---|---|", "| `session` | the session's id |"]
    rows += [f"| `{f.name}` | {f.meaning}{_STORED.get(f.kind, '')} |" for f in FIELDS]
    return "\n".join(rows) + "\n"


def device_kinds() -> str:
    """docs/language.md: every device kind of the registry (sculptor.devices)."""
    rows = ["| kind | direction | channels | default range (units) | port | driver |", "|---|---|---|---|---|---|"]
    for k in devices.KINDS.values():
        channels = ", ".join(f"`{c}`" for c in k.channels("name"))
        lo, hi = k.default_range
        driver = f"`{k.driver}`" + ("" if k.direct else " (required)") if k.driver else "none"
        rows.append(f"| `{k.name}` | {k.direction} | {channels} | {lo:g}..{hi:g} ({k.units}) | {k.port_class} | {driver} |")
    return "\n".join(rows) + "\n"


def _property_default(p: Property) -> str:
    if p.shown_default:
        return p.shown_default
    if p.default is None:
        return "none"
    if p.type == "time":
        return f"`{p.default:g} s`"
    if p.type == "level":
        return f"`{p.default * 100:g} %`"
    return f"`{p.default:g}`"


def _property_values(p: Property) -> str:
    unit = {"time": " s", "level": " (or %)"}.get(p.type, "")
    return f"{p.interval()}{unit}" if p.lo is not None or p.hi is not None else ""


def _property_rows(properties: tuple[Property, ...]) -> list[str]:
    return [f"| `{p.name}` | {_property_default(p)} | {_property_values(p)} | {p.meaning} |" for p in properties]


def device_options(kind: str | None = None) -> str:
    """docs/language.md: the options of every device, or a kind's own."""
    properties = devices.kind(kind).properties if kind else devices.DEVICE_PROPERTIES
    return "\n".join(["| option | default | values | meaning |", "|---|---|---|---|", *_property_rows(properties)]) + "\n"


def driver_options() -> str:
    """docs/language.md: every driver kind's options (sculptor.devices.drivers)."""
    rows = ["| driver | option | default | values | meaning |", "|---|---|---|---|---|"]
    for d in DRIVERS.values():
        rows += [("| `" + d.name + "` " if i == 0 else "| ") + row for i, row in enumerate(_property_rows(d.options))]
    return "\n".join(rows) + "\n"


#: Every generated table by the name its markers give.
TABLES: dict[str, Callable[[], str]] = {
    "device-kinds": device_kinds,
    "device-options": device_options,
    **{f"device-options {k}": (lambda k=k: device_options(k)) for k, v in devices.KINDS.items() if v.properties},
    "driver-options": driver_options,
    **{f"cbla-language {s}": (lambda s=s: cbla_language(s)) for s in dict.fromkeys(p.section for p in PARAMETERS)},
    "cbla-engine": cbla_engine,
    "cbla-defaults": cbla_defaults,
    "tick-columns": tick_columns,
    "error-codes": codes.markdown_table,
    "units": units.markdown_table,
}


def regenerate(text: str) -> str:
    """``text`` with every generated block rewritten (KeyError naming a block no table makes)."""
    return _BLOCK.sub(lambda m: m.group(1) + TABLES[m.group("name")]() + m.group(4), text)


def stale(docs: Path = DOCS) -> list[Path]:
    """The pages of ``docs`` whose generated blocks differ from the tables now."""
    return [page for page in sorted(docs.glob("*.md")) if regenerate(page.read_text()) != page.read_text()]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("docs", nargs="?", type=Path, default=DOCS)
    parser.add_argument("--check", action="store_true", help="only list the pages that are stale")
    args = parser.parse_args(argv)
    pages = stale(args.docs)
    for page in pages:
        print(page)
        if not args.check:
            page.write_text(regenerate(page.read_text()))
    return 1 if pages and args.check else 0


if __name__ == "__main__":
    sys.exit(main())
