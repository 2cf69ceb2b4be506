"""The one cached LALR parser of the .sculpt grammar.

The grammar ships inside the package (sculptor/grammar/sculpt.lark, a link to
grammar/sculpt.lark in a checkout); lark's compiled parse tables are cached in
the user's cache directory, keyed by the grammar text and lark version, so a
whole `sculptor validate` process stays fast.
"""

from __future__ import annotations

import functools
import hashlib
from importlib import resources
from pathlib import Path

import lark
import platformdirs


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
        cache=_cache_file(text),
    )
