"""The one cached LALR parser of the .sculpt grammar.

The grammar ships inside the package (sculptor/grammar/sculpt.lark, a link to
grammar/sculpt.lark in a checkout); lark's compiled parse tables are cached in
the user's cache directory, keyed by the grammar text and lark version, so a
whole `sculptor validate` process stays fast.

Units come from :mod:`sculptor.units`: the post-lexer :class:`UnitWords`
turns the word after a number into the UNIT token when it is glued to the
number or is one of the table's spellings.
"""

from __future__ import annotations

import functools
import hashlib
from importlib import resources
from pathlib import Path

from typing import Iterator

import lark
import platformdirs
from lark import Token
from lark.lark import PostLex

from sculptor import units


def grammar_text() -> str:
    """The grammar, from the installed package or, failing that, the checkout."""
    packaged = resources.files("sculptor") / "grammar" / "sculpt.lark"
    try:
        return packaged.read_text(encoding="utf-8")
    except (FileNotFoundError, NotADirectoryError):
        checkout = Path(__file__).resolve().parents[2] / "grammar" / "sculpt.lark"
        return checkout.read_text(encoding="utf-8")


def _cache_file(text: str) -> str | bool:
    key = hashlib.sha256((lark.__version__ + "\0" + text).encode()).hexdigest()[:16]
    try:
        folder = Path(platformdirs.user_cache_dir("sculptor"))
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False  # unwritable cache directory: build the tables every time
    return str(folder / f"sculpt-grammar-{key}.lark.cache")


class UnitWords(PostLex):
    """Retypes the word after a number as its UNIT: always when glued (``5s``,
    ``5sec``: a misspelt unit stays a unit, for E107), otherwise only when it is
    a spelling in the unit table (``5 s``), since ``pin = 3  range = 0..1``
    must keep ``range`` a name."""

    always_accept = ("NAME",)

    def process(self, stream: Iterator[Token]) -> Iterator[Token]:
        after_number_at = None
        for tok in stream:
            if tok.type == "NAME" and after_number_at is not None and (
                    tok.start_pos == after_number_at or units.lookup(tok.value) is not None):
                tok = Token.new_borrow_pos("UNIT", tok.value, tok)
            after_number_at = tok.end_pos if tok.type == "NUMBER" else None
            yield tok


@functools.cache
def parser() -> lark.Lark:
    """The LALR parser with positions propagated (built once per process)."""
    text = grammar_text()
    return lark.Lark(
        text,
        parser="lalr",
        lexer="contextual",
        propagate_positions=True,
        maybe_placeholders=True,
        postlex=UnitWords(),
        cache=_cache_file(text),
    )


@functools.cache
def keywords() -> frozenset[str]:
    """The grammar's keywords (`links`, `when`, `mod`, ...): the words it spells out."""
    return frozenset(t.pattern.value for t in parser().terminals
                     if isinstance(t.pattern, lark.lexer.PatternStr) and t.pattern.value.isidentifier())
