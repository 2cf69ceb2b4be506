"""The .sculpt compiler: parse, resolve, check, lower (one driver, `compile_file`)."""

from sculptor.lang.diagnostics import Diagnostic, render_diagnostics
from sculptor.lang.parse import ParseError, parse_source

__all__ = ["Diagnostic", "ParseError", "parse_source", "render_diagnostics"]
