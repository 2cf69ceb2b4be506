"""The .sculpt compiler: parse, resolve, check, lower (one driver, `compile_file`)."""

from sculptor.lang.compiler import CompileResult, check_file, compile_file, compile_source
from sculptor.lang.diagnostics import Diagnostic, diagnostics_json, render_diagnostics
from sculptor.lang.parse import ParseError, parse_source

__all__ = [
    "CompileResult",
    "check_file",
    "Diagnostic",
    "ParseError",
    "compile_file",
    "compile_source",
    "diagnostics_json",
    "parse_source",
    "render_diagnostics",
]
