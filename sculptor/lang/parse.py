"""Text to syntax tree: lark's parse tree through one transformer into ast nodes.

Lark's exceptions stop here: they become a syntax :class:`Diagnostic` that
names the expected tokens in plain words, and for the common mistakes
(unclosed brace, missing value, wrong arrow) says so directly, using lark's
``match_examples``.
"""

from __future__ import annotations

import re

import lark
from lark import Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from sculptor import units
from sculptor.gcpause import paused_gc
from sculptor.graph import Span
from sculptor.lang import ast
from sculptor.lang.diagnostics import Diagnostic, error
from sculptor.lang.grammar import keywords, parser

MAX_NESTING = 100
MAX_SYNTAX_ERRORS = 10
RECOVERY_MAX_CHARS = 200_000


class ParseError(Exception):
    """A file that is not valid .sculpt syntax; carries its diagnostics."""

    def __init__(self, diagnostics: list[Diagnostic]):
        super().__init__("; ".join(d.message for d in diagnostics))
        self.diagnostics = diagnostics


def _span(path: str, meta) -> Span:
    if getattr(meta, "empty", False):
        return Span(path, 1, 1, 1, 1)
    return Span(path, meta.line, meta.column, meta.end_line, meta.end_column)


def _tok_span(path: str, tok: Token) -> Span:
    return Span(path, tok.line, tok.column, tok.end_line, tok.end_column)


def _unquote(raw: str) -> str:
    return re.sub(r"\\(.)", lambda m: {"n": "\n", "t": "\t"}.get(m.group(1), m.group(1)), raw[1:-1])


class _ToAst:
    """One method per grammar rule, called with the rule's meta and converted
    children; each returns a frozen ast node with its span.

    :meth:`convert` walks the parse tree with an explicit stack (post-order),
    so a very long expression cannot exhaust Python's recursion limit, and
    it skips lark's Transformer dispatch, which halves the conversion time.
    """

    def __init__(self, path: str):
        self.path = path
        self.unit_typos: list[Diagnostic] = []

    def convert(self, root: Tree):
        stack: list[tuple[object, bool]] = [(root, False)]
        values: list = []
        while stack:
            node, ready = stack.pop()
            if not isinstance(node, Tree):
                values.append(node)
            elif ready:
                n = len(node.children)
                children = values[len(values) - n:] if n else []
                if n:
                    del values[len(values) - n:]
                values.append(getattr(self, node.data)(node.meta, children))
            else:
                stack.append((node, True))
                stack.extend((c, False) for c in reversed(node.children))
        return values[0]

    def s(self, meta) -> Span:
        return _span(self.path, meta)

    # ------------------------------------------------------------ statements
    def start(self, meta, items):
        return tuple(items)

    def body(self, meta, items):
        return tuple(items)

    def sculpture(self, meta, c):
        body = c[1] if len(c) > 1 else None
        return ast.Sculpture(_unquote(c[0]), body, self.s(meta))

    def include(self, meta, c):
        return ast.Include(_unquote(c[0]), self.s(meta))

    def template(self, meta, c):
        params = tuple(p for p in c[1:-1] if p is not None)
        return ast.Template(str(c[0]), params, c[-1], self.s(meta))

    def param(self, meta, c):
        return ast.Param(str(c[0]), c[1], self.s(meta))

    def use(self, meta, c):
        return ast.Use(str(c[0]), c[1] or (), c[2], self.s(meta))

    def repeat(self, meta, c):
        return ast.Repeat(str(c[0]), c[1], c[2], self.s(meta))

    def profile(self, meta, c):
        return ast.Profile(str(c[0]), c[1], self.s(meta))

    def links(self, meta, c):
        return ast.Links(str(c[0]), c[1], self.s(meta))

    def decl(self, meta, c):
        kind, name, hint, body = c
        return ast.Decl(str(kind), name, str(hint) if hint is not None else None, body,
                        _tok_span(self.path, kind), self.s(meta))

    def section(self, meta, c):
        return ast.Section(str(c[0]), c[1], self.s(meta))

    def prop(self, meta, c):
        return ast.Prop(str(c[0]), c[1], _tok_span(self.path, c[0]), self.s(meta))

    def name(self, meta, c):
        tok = c[0]
        if tok.type == "STRING":
            return ast.Name(_unquote(tok), True, self.s(meta))
        return ast.Name(str(tok), False, self.s(meta))

    def link(self, meta, c):
        return ast.Link(c[0], str(c[1]), c[2], self.s(meta))

    def refs(self, meta, c):
        return tuple(c)

    def rule(self, meta, c):
        when, until, unless, action = c
        return ast.Rule(when, until or (), unless or (), action, self.s(meta))

    def otherwise(self, meta, c):
        return ast.Otherwise(c[0], self.s(meta))

    def random(self, meta, c):
        return ast.RandomStmt(c[0] or (), c[1] if len(c) > 1 else None, self.s(meta))

    def conds(self, meta, c):
        return tuple(c)

    def cond(self, meta, c):
        return ast.Cond(c[0], str(c[1]), c[2], self.s(meta))

    def action(self, meta, c):
        return ast.ActionBlock(tuple(x for x in c if x is not None), self.s(meta))

    def clause(self, meta, c):
        return ast.Clause(str(c[0]), c[1] if len(c) > 1 else None, self.s(meta))

    # ----------------------------------------------------------- expressions
    def number(self, meta, c):
        text, unit = c
        if unit is not None and units.lookup(str(unit)) is None:
            self.unit_typos.append(unit_typo(str(text), str(unit), _tok_span(self.path, unit)))
        return ast.Number(float(text), str(unit) if unit is not None else None, str(text), self.s(meta))

    def hex(self, meta, c):
        return ast.Hex(int(c[0], 16), str(c[0]), self.s(meta))

    def string(self, meta, c):
        return ast.String(_unquote(c[0]), self.s(meta))

    def ref(self, meta, c):
        return ast.Ref(tuple(str(t) for t in c), self.s(meta))

    def call(self, meta, c):
        return ast.Call(str(c[0]), c[1] or (), self.s(meta))

    def args(self, meta, c):
        return tuple(c)

    def arg(self, meta, c):
        return ast.Arg(None, c[0], self.s(meta))

    def kwarg(self, meta, c):
        return ast.Arg(str(c[0]), c[1], self.s(meta))

    def list(self, meta, c):
        return ast.ListExpr(tuple(x for x in c if x is not None), self.s(meta))

    def tuple(self, meta, c):
        return ast.TupleExpr(tuple(x for x in c if x is not None), self.s(meta))

    def range(self, meta, c):
        return ast.Range(c[0], c[1], self.s(meta))

    def _bin(op):  # noqa: N805 - builds one method per operator
        def method(self, meta, c):
            return ast.BinOp(op, c[0], c[1], self.s(meta))

        return method

    add, sub, mul, div, mod = _bin("+"), _bin("-"), _bin("*"), _bin("/"), _bin("mod")

    def neg(self, meta, c):
        return ast.Neg(c[0], self.s(meta))


# --------------------------------------------------------------- comments

_STRING = r'"(?:[^"\\\n]|\\.)*"'
_COMMENT = re.compile(_STRING + r"|(#[^\n]*)")  # a comment (group 1), or a string that may hold '#'
_STRING_OR_COMMENT = re.compile(_STRING + r"|#[^\n]*")
_BRACKET = re.compile(_STRING + r"|#[^\n]*|[\[\]{}()]")  # brackets outside strings and comments


def _comments(text: str, path: str) -> tuple[ast.Comment, ...]:
    """Comments with their positions (strings may hold '#', so skip them)."""
    found = []
    for lineno, line in enumerate(text.split("\n"), start=1):
        for m in _COMMENT.finditer(line):
            if m.group(1):
                col = m.start(1) + 1
                found.append(ast.Comment(m.group(1), Span(path, lineno, col, lineno, col + len(m.group(1)))))
                break
    return tuple(found)


# ------------------------------------------------------------ syntax errors

_COMMON_MISTAKES = {
    "unclosed": [
        "node a {",
        "cluster c { node a { x = 1 }",
        "cluster c { node a { cbla { x = 1 } }",
        "template t() { led a { pin = 1 }",
        "x = [1, 2",
        "x = f(1, 2",
        "prescribed { when a > 1 { set 1 }",
        "prescribed { when a > 1 { set 1, hold 2",
    ],
    "missing_value": [
        "x =",
        "x = }",
        "node a { period = }",
        "node a { period = \n samples = 2 }",
        "x = \n y = 2",
        "node a { x = , }",
        "x = [1, ]]",
        "when a > { set 1 }",
    ],
    "wrong_arrow": [
        "links s { a => b }",
        "links s { a - > b }",
        "links s { a --> b }",
        "links s { a > b }",
        "links s { a < b }",
        "links s { a <= b }",
        "links s { a >= b }",
        "links s { a = b }",
    ],
}

_PLAIN = {
    "NAME": "a name",
    "STRING": 'a quoted string ("...")',
    "NUMBER": "a number",
    "HEX": "a hex number",
    "UNIT": f"a unit ({units.symbols()})",
    "ARROW": "an arrow (->, <- or <->)",
    "COMPARE": "a comparison (>, <, >=, <=)",
    "ACTION_WORD": "an action (set, ramp, rate, pulse, on, off, hold)",
    "$END": "the end of the file",
}


_MISTAKES_SEEN: dict[tuple, str | None] = {}


def _common_mistake(exc: UnexpectedInput) -> str | None:
    """Which of :data:`_COMMON_MISTAKES` this error is (lark's match_examples),
    remembered per parser state and token so repeated errors cost nothing."""
    token, state = getattr(exc, "token", None), getattr(exc, "state", None)
    # lark compares parser states by stack depth and position (ParserState.__eq__)
    key = None
    if state is not None and hasattr(state, "position"):
        key = (type(exc).__name__, len(state.state_stack), state.position, getattr(token, "type", None))
        if key in _MISTAKES_SEEN:
            return _MISTAKES_SEEN[key]
    try:
        label = exc.match_examples(parser().parse, _COMMON_MISTAKES, use_accepts=True)
    except Exception:  # noqa: BLE001 - a failed guess must not hide the real error
        label = None
    if key is not None:
        _MISTAKES_SEEN[key] = label
    return label


def _plain(term: str) -> str:
    if term in _PLAIN:
        return _PLAIN[term]
    try:
        pattern = parser().get_terminal(term).pattern
    except KeyError:
        return term.lower()
    return f"'{pattern.value}'"


def _expected_words(expected) -> str:
    words = sorted({_plain(t) for t in expected})
    if len(words) > 8:
        words = words[:8] + ["..."]
    return ", ".join(words)


def _unclosed(text: str, upto: int) -> tuple[int, int, str] | None:
    """The innermost bracket still open at offset `upto`: (line, col, char)."""
    stack: list[tuple[int, str]] = []
    pairs = {")": "(", "]": "[", "}": "{"}
    for m in _BRACKET.finditer(text[:upto]):
        ch = m.group(0)
        if ch in "([{":
            stack.append((m.start(), ch))
        elif ch in pairs and stack and stack[-1][1] == pairs[ch]:
            stack.pop()
    if not stack:
        return None
    pos, ch = stack[-1]
    line = text.count("\n", 0, pos) + 1
    return line, pos - (text.rfind("\n", 0, pos) + 1) + 1, ch


def _looks_like_arrow(text: str, pos: int) -> bool:
    """Whether the error sits in a run of '=-<>' that is an arrow gone wrong ('=>', '-->', '>>')."""
    start, end = pos, pos
    while start > 0 and text[start - 1] in "=-<>":
        start -= 1
    while end < len(text) and text[end] in "=-<>":
        end += 1
    run = text[start:end]
    return len(run) >= 2 and run not in ("->", "<-", "<->", "<=", ">=") and (">" in run or "<" in run)


# `50 mss`: a number, spaces, then a word that is no unit and is followed by the
# end of its line, a closing bracket, a comma or another word. The parser only
# fails on what comes next, so the typo is named here.
_SPACED = re.compile(r"(?<![\w.])(\d+(?:\.\d+)?)[ \t]+([A-Za-z_]\w*)(?=[ \t]*(?:#[^\n]*)?(?:\n|[}\]),]|$|[A-Za-z_]))")


def unit_typo(number: str, word: str, span: Span) -> Diagnostic:
    """E107: `word`, written after `number`, is not a unit of :mod:`sculptor.units`."""
    guess = units.closest(word)
    advice = f"did you mean {number} {guess.symbol}?" if guess else "write the number alone or with one of them."
    return error("E107", f"'{word}' is not a unit.", f"Units are {units.symbols()}; {advice}", span)


def _last_number(e: ast.Expr) -> ast.Number | None:
    """The number an expression ends with (`2 * 5` ends with 5), if any."""
    while isinstance(e, (ast.BinOp, ast.Neg, ast.Range)):
        e = e.right if isinstance(e, ast.BinOp) else e.operand if isinstance(e, ast.Neg) else e.hi
    return e if isinstance(e, ast.Number) else None


def unit_typo_before(prev: ast.Item | None, decl: ast.Decl) -> Diagnostic | None:
    """E107 when `decl` is really a misspelt unit: `period = 5 seconds` and then
    `cbla { }` parse as a declaration of kind 'seconds' named 'cbla'. The caller
    knows that `decl.kind` is no kind of declaration."""
    number = _last_number(prev.value) if isinstance(prev, ast.Prop) else None
    if number is None or number.unit is not None or number.span.end_line != decl.kind_span.line:
        return None
    return unit_typo(number.text, decl.kind, decl.kind_span)


def _spaced_unit(text: str, pos: int, path: str) -> Diagnostic | None:
    """`50 mss` in the statement the syntax error at offset `pos` belongs to (E107)."""
    text = _STRING_OR_COMMENT.sub(lambda m: " " * len(m.group(0)), text)
    start = text.rfind("=", 0, pos) + 1
    found = None
    for m in _SPACED.finditer(text, start, min(len(text), pos + 1)):
        word = m.group(2)
        if units.lookup(word) is None and word not in keywords() and m.start(2) < max(pos, 1) and (
                found is None or m.start() > found.start()):
            found = m
    if found is None:
        return None
    at = found.start(2)
    line = text.count("\n", 0, at) + 1
    col = at - (text.rfind("\n", 0, at) + 1) + 1
    return unit_typo(found.group(1), found.group(2), Span(path, line, col, line, col + len(found.group(2))))


def _at_end(exc: UnexpectedInput) -> bool:
    return isinstance(exc, UnexpectedEOF) or (isinstance(exc, UnexpectedToken) and exc.token.type == "$END")


def _end_of_file(exc: UnexpectedInput, text: str, path: str) -> Diagnostic:
    opened = _unclosed(text, len(text))
    if opened is not None:
        line, col, ch = opened
        closer = {"{": "}", "[": "]", "(": ")"}[ch]
        return error("E103", f"The '{ch}' opened at line {line} is never closed.",
                     f"Add the matching '{closer}' where the block ends.", Span(path, line, col, line, col + 1))
    lines = text.split("\n")
    line, col = len(lines), len(lines[-1]) + 1
    if line > 1 and lines[-1] == "":
        line, col = line - 1, len(lines[-2]) + 1
    span = Span(path, line, col, line, col + 1)
    stripped = text.rstrip()
    if stripped.endswith("=") and not stripped.endswith(("<=", ">=")):
        return error("E104", "A value is missing here.", "Write a value after '=' at the end of the file.", span)
    expected = _expected_words(getattr(exc, "expected", None) or set())
    return error("E106", "The file ends in the middle of a statement.", f"Expected {expected}.", span)


def _syntax_diagnostic(exc: UnexpectedInput, text: str, path: str) -> Diagnostic:
    """One syntax diagnostic: the common mistakes by name, else the expected tokens in plain words."""
    at_end = _at_end(exc)
    pos = exc.pos_in_stream if isinstance(getattr(exc, "pos_in_stream", None), int) else 0
    typo = _spaced_unit(text, len(text) if at_end else pos, path)
    if typo is not None:
        return typo
    if at_end:
        return _end_of_file(exc, text, path)
    line, col = getattr(exc, "line", 1) or 1, getattr(exc, "column", 1) or 1
    span = Span(path, line, col, line, col + 1)
    if isinstance(exc, UnexpectedCharacters) and text[pos:pos + 1] == '"':
        return error("E103", "This string is not closed before the end of its line.",
                     "Add the closing '\"' before the end of the line (write \\n for a line break inside a string).", span)
    plain = _expected_words(getattr(exc, "expected", None) or getattr(exc, "allowed", None) or set())
    label = _common_mistake(exc)
    arrowish = _looks_like_arrow(text, pos) or text[pos:pos + 1] in ("=", ">", "<", "-")
    if label == "wrong_arrow" and not arrowish:
        label = None  # the same parser state, but not an arrow character
    if label is None and arrowish and _looks_like_arrow(text, pos):
        label = "wrong_arrow"
    before = text[:pos].rstrip()
    if label is None and isinstance(exc, UnexpectedToken) and before.endswith("=") and not before.endswith(("<=", ">=")):
        label = "missing_value"
    if label == "unclosed":
        return error("E103", "A '{', '[' or '(' is not closed before the end of the file.",
                     "Add the missing closing bracket; each '{' needs a matching '}'.", span)
    if label == "missing_value":
        return error("E104", "A value is missing here.",
                     "Write a value after '=': a number (with its unit), a name, a \"string\", a [list] or a call.", span)
    if label == "wrong_arrow":
        start = pos
        while start > 0 and text[start - 1] in "=-<>":
            start -= 1
        col -= pos - start
        return error("E105", "This is not a link arrow.",
                     "Links use '->' (one way), '<-' (from right to left) or '<->' (both ways).", Span(path, line, col, line, col + 1))
    if isinstance(exc, UnexpectedCharacters):
        char = text[pos] if 0 <= pos < len(text) else "?"
        return error("E102", f"The character {char!r} cannot appear here.",
                     f"Expected {plain}." if plain else "Remove it or put it inside a quoted string.", span)
    token = str(exc.token)
    hints = {",": "Put lists in brackets, [a, b], and positions or tuples in parentheses, (x, y, z).",
             ":": "Write options as name = value; ':' only gives a node its kind (node n : light)."}
    return error("E101", f"Unexpected '{token}'.", hints.get(token, f"Expected {plain}."), span)


def _too_deep(text: str) -> int:
    """Deepest bracket nesting (strings and comments ignored)."""
    depth = deepest = 0
    for m in _BRACKET.finditer(text):
        ch = m.group(0)
        if ch in "([{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in ")]}":
            depth -= 1
    return deepest


def _blank_line(text: str, line: int) -> str | None:
    """`text` with line `line` replaced by spaces, or None when that would
    unbalance brackets (the next error would then only echo this one)."""
    lines = text.split("\n")
    if not 1 <= line <= len(lines):
        return None
    target = lines[line - 1]
    if _too_deep_line_balance(target) != 0:
        return None
    lines[line - 1] = " " * len(target)
    return "\n".join(lines)


def _too_deep_line_balance(line: str) -> int:
    depth = 0
    for m in _BRACKET.finditer(line):
        ch = m.group(0)
        depth += 1 if ch in "([{" else -1 if ch in ")]}" else 0
    return depth


def _syntax_errors(first: UnexpectedInput, text: str, path: str) -> list[Diagnostic]:
    """The first syntax error and the independent ones after it.

    Recovery blanks the offending line and parses again, so a later error is
    only reported when it does not depend on the earlier one; it stops at an
    end-of-file error, at a line whose brackets do not balance, and for very
    large files (a re-parse each time would be too slow).
    """
    found = [_syntax_diagnostic(first, text, path)]
    current = text
    while len(found) < MAX_SYNTAX_ERRORS and len(text) <= RECOVERY_MAX_CHARS:
        last = found[-1]
        if last.code in ("E103", "E106") or last.span is None:
            break
        blanked = _blank_line(current, last.span.line)
        if blanked is None:
            break
        current = blanked
        try:
            parser().parse(current)
            break
        except UnexpectedInput as exc:
            d = _syntax_diagnostic(exc, current, path)
            if d.code in ("E103", "E106") or d.span.line <= last.span.line:
                break
            found.append(d)
    return found


def parse_source(text: str, path: str = "<string>") -> ast.File:
    """Parse .sculpt text into a syntax tree.

    Raises
    ------
    ParseError
        With the syntax diagnostics (one per line, up to
        :data:`MAX_SYNTAX_ERRORS`) when the text is not valid .sculpt.
    """
    depth = _too_deep(text)
    if depth > MAX_NESTING:
        raise ParseError([error("E004", f"Brackets are nested {depth} deep, more than the {MAX_NESTING} allowed.",
                                "Flatten the nesting; use templates or include to structure a large sculpture.",
                                Span(path, 1, 1, 1, 2))])
    try:
        with paused_gc():  # a large file is a million acyclic objects: no collector scans
            tree = parser().parse(text)
            to_ast = _ToAst(path)
            items = to_ast.convert(tree)
    except UnexpectedInput as exc:
        raise ParseError(_syntax_errors(exc, text, path)) from None
    except (RecursionError, lark.exceptions.LarkError) as exc:
        raise ParseError([error("E101", f"The file could not be parsed ({type(exc).__name__}).",
                                "Simplify the statement near the end of the file.", Span(path, 1, 1, 1, 2))]) from None
    if to_ast.unit_typos:
        raise ParseError(to_ast.unit_typos)
    return ast.File(path, items, _comments(text, path), Span(path, 1, 1, 1, 1))
