"""The canonical layout of a .sculpt file (`sculptor fmt`).

Printed from the syntax tree: four spaces per level, one statement per
line, a space between a number and its unit (``100 %``, ``5 s``). Two
choices stay the author's, as in most formatters: a block written on one
line stays on one line when it fits in :data:`MAX_WIDTH` columns (a
multi-line block stays multi-line), and single blank lines are kept where
they were, between statements and comments alike (runs of blank lines
become one). Comments are woven back in by line: a comment on the line
where a statement ends stays at its end; any other comment goes on its own
line before the statement that follows it. The result parses to the same
tree (and so compiles to the same graph), and formatting it again changes
nothing.
"""

from __future__ import annotations

from sculptor.lang import ast
from sculptor.lang.parse import parse_source

INDENT = "    "
MAX_WIDTH = 132  # the classic wide-terminal width: the test bed's one-line device declarations fit

# Binding strength of each expression form, loosest first.
_PREC_RANGE, _PREC_SUM, _PREC_PRODUCT, _PREC_UNARY, _PREC_ATOM = range(5)
_OP_PREC = {"+": _PREC_SUM, "-": _PREC_SUM, "*": _PREC_PRODUCT, "/": _PREC_PRODUCT, "mod": _PREC_PRODUCT}


def format_source(text: str, path: str = "<string>") -> str:
    """Return `text` in canonical layout.

    Raises
    ------
    sculptor.lang.ParseError
        When `text` is not valid .sculpt syntax (formatting needs a tree).
    """
    tree = parse_source(text, path)
    return _Printer(tree.comments).file(tree)


# ------------------------------------------------------------ expressions


def _quote(text: str) -> str:
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
    return f'"{escaped}"'


def _prec(e: ast.Expr) -> int:
    if isinstance(e, ast.Range):
        return _PREC_RANGE
    if isinstance(e, ast.BinOp):
        return _OP_PREC[e.op]
    if isinstance(e, ast.Neg):
        return _PREC_UNARY
    return _PREC_ATOM


def expr(e: ast.Expr, at_least: int = _PREC_RANGE) -> str:
    """Print an expression, adding parentheses only where binding needs them."""
    text = _expr(e)
    return f"({text})" if _prec(e) < at_least else text


def _expr(e: ast.Expr) -> str:
    if isinstance(e, ast.Number):
        return e.text if e.unit is None else f"{e.text} {e.unit}"
    if isinstance(e, ast.Hex):
        return e.text
    if isinstance(e, ast.String):
        return _quote(e.value)
    if isinstance(e, ast.Ref):
        return e.dotted
    if isinstance(e, ast.Call):
        return f"{e.name}({_args(e.args)})"
    if isinstance(e, ast.ListExpr):
        return "[" + ", ".join(expr(i) for i in e.items) + "]"
    if isinstance(e, ast.TupleExpr):
        return "(" + ", ".join(expr(i) for i in e.items) + ")"
    if isinstance(e, ast.Range):
        return f"{expr(e.lo, _PREC_SUM)}..{expr(e.hi, _PREC_SUM)}"
    if isinstance(e, ast.BinOp):
        p = _OP_PREC[e.op]
        return f"{expr(e.left, p)} {e.op} {expr(e.right, p + 1)}"
    if isinstance(e, ast.Neg):
        return "-" + expr(e.operand, _PREC_UNARY)
    raise TypeError(f"not an expression: {type(e).__name__}")


def _args(args: tuple[ast.Arg, ...]) -> str:
    return ", ".join(expr(a.value) if a.name is None else f"{a.name} = {expr(a.value)}" for a in args)


def _name(n: ast.Name) -> str:
    return _quote(n.text) if n.quoted else n.text


def _conds(conds: tuple[ast.Cond, ...]) -> str:
    return " and ".join(f"{c.ref.dotted} {c.op} {expr(c.value)}" for c in conds)


def _action(a: ast.ActionBlock) -> str:
    clauses = ", ".join(c.word if c.value is None else f"{c.word} {expr(c.value)}" for c in a.clauses)
    return "{ " + clauses + " }" if clauses else "{ }"


# ------------------------------------------------------------- statements


def _head(item: ast.Item) -> str:
    """The statement's text up to (not including) its body."""
    if isinstance(item, ast.Sculpture):
        return f"sculpture {_quote(item.name)}"
    if isinstance(item, ast.Include):
        return f"include {_quote(item.path)}"
    if isinstance(item, ast.Template):
        params = ", ".join(p.name if p.default is None else f"{p.name} = {expr(p.default)}" for p in item.params)
        return f"template {item.name}({params})"
    if isinstance(item, ast.Use):
        alias = f" as {_name(item.alias)}" if item.alias is not None else ""
        return f"use {item.template}({_args(item.args)}){alias}"
    if isinstance(item, ast.Repeat):
        return f"repeat {item.var} in {expr(item.over)}"
    if isinstance(item, ast.Profile):
        return f"profile {item.name}"
    if isinstance(item, ast.Links):
        return f"links {item.name}"
    if isinstance(item, ast.Decl):
        hint = f" : {item.hint}" if item.hint is not None else ""
        return f"{item.kind} {_name(item.name)}{hint}"
    if isinstance(item, ast.Section):
        return item.name
    if isinstance(item, ast.Prop):
        return f"{item.key} = {expr(item.value)}"
    if isinstance(item, ast.Link):
        left = ", ".join(r.dotted for r in item.left)
        right = ", ".join(r.dotted for r in item.right)
        return f"{left} {item.arrow} {right}"
    if isinstance(item, ast.Rule):
        text = "when " + _conds(item.when)
        if item.until:
            text += " until " + _conds(item.until)
        if item.unless:
            text += " unless " + _conds(item.unless)
        return f"{text} {_action(item.action)}"
    if isinstance(item, ast.Otherwise):
        return f"otherwise {_action(item.action)}"
    if isinstance(item, ast.RandomStmt):
        action = f" {_action(item.action)}" if item.action is not None else ""
        return f"random({_args(item.args)}){action}"
    raise TypeError(f"not a statement: {type(item).__name__}")


def _body(item: ast.Item) -> tuple[ast.Item, ...] | None:
    body = getattr(item, "body", None)
    return body if isinstance(body, tuple) else None


class _Printer:
    """Prints statements and hands out each comment exactly once, in order."""

    def __init__(self, comments: tuple[ast.Comment, ...]):
        self.pending = sorted(comments, key=lambda c: (c.span.line, c.span.col))
        self.lines: list[str] = []

    def file(self, tree: ast.File) -> str:
        self.block(tree.items, 0, close_line=None)
        while self.lines and not self.lines[-1]:
            self.lines.pop()
        return "\n".join(self.lines) + "\n" if self.lines else ""

    # ---------------------------------------------------------- comments
    def take(self, before_line: float, after: tuple[int, int] = (0, 0)) -> list[ast.Comment]:
        """Comments that start after position `after` and before line `before_line`."""
        taken = [c for c in self.pending if after < (c.span.line, c.span.col) and c.span.line < before_line]
        for c in taken:
            self.pending.remove(c)
        return taken

    def has_comments(self, span) -> bool:
        """Whether a comment starts inside `span` (a trailing one does not count)."""
        return any((span.line, span.col) <= (c.span.line, c.span.col) < (span.end_line, span.end_col)
                   for c in self.pending)

    # -------------------------------------------------------- statements
    def block(self, items: tuple[ast.Item, ...], depth: int, close_line: int | None) -> None:
        pad = INDENT * depth
        last: int | None = None  # the source line printed last in this block
        for item in items:
            for c in self.take(item.span.line):
                last = self.put(pad + c.text, c.span.line, last)
            self.blank_before(item.span.line, last)
            self.statement(item, depth)
            trailing = self.take(item.span.end_line + 1, after=(item.span.end_line, item.span.end_col - 1))
            if trailing:
                self.lines[-1] += "  " + trailing[0].text
            last = item.span.end_line
        for c in self.take(close_line if close_line is not None else float("inf")):
            last = self.put(pad + c.text, c.span.line, last)

    def blank_before(self, line: int, last: int | None) -> None:
        """One blank line where the source had one or more (never at the top of a block)."""
        if last is not None and line > last + 1:
            self.lines.append("")

    def put(self, text: str, line: int, last: int | None) -> int:
        """Print a comment that stood on source line `line`; returns that line."""
        self.blank_before(line, last)
        self.lines.append(text)
        return line

    def statement(self, item: ast.Item, depth: int) -> None:
        pad = INDENT * depth
        body = _body(item)
        if body is None:
            # Comments inside a one-line statement (e.g. a list spread over
            # lines) cannot stay inside it: they go before it.
            inside = self.take(item.span.end_line, after=(item.span.line, item.span.col - 1))
            self.lines.extend(pad + c.text for c in inside)
            self.lines.append(pad + _head(item))
            return
        head = pad + _head(item)
        one_line = self.one_line(item)
        if one_line is not None and len(head) + 1 + len(one_line) <= MAX_WIDTH:
            self.lines.append(f"{head} {one_line}")
            return
        self.lines.append(head + " {")
        self.block(body, depth + 1, close_line=item.span.end_line)
        self.lines.append(pad + "}")

    def one_line(self, item: ast.Item) -> str | None:
        """`{ a = 1  b = 2 }` for a block its author wrote on one line, without comments inside."""
        body = _body(item)
        if item.span.line != item.span.end_line or self.has_comments(item.span):
            return None
        parts = []
        for i in body:
            inner = _body(i)
            parts.append(_head(i) if inner is None else f"{_head(i)} {self.one_line(i)}")
        return "{ " + "  ".join(parts) + " }" if parts else "{ }"
