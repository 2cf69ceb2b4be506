"""Resolve: includes (with cycle detection), templates (with parameters and
recursion detection), counted repetition, profiles and link sets, expanded
into one flat :class:`~sculptor.lang.model.Resolved` table.

The pass collects every error it finds and keeps going with the rest of the
file; names are bound afterwards by :mod:`sculptor.lang.names`.
"""

from __future__ import annotations

import dataclasses
import functools
import os
from dataclasses import dataclass

from sculptor.graph import Span
from sculptor.lang import ast
from sculptor.lang.diagnostics import Diagnostic, did_you_mean, error, warning
from sculptor.lang.model import (
    Entity,
    RAction,
    RClause,
    RCond,
    RGenerator,
    RLink,
    RProp,
    RRandom,
    RRule,
    Resolved,
    RSection,
)
from sculptor.lang.grammar import keywords
from sculptor.lang.parse import ParseError, parse_source, unit_typo_before
from sculptor.lang.sources import read_source
from sculptor.lang.values import Binding, EvalError, Evaluator, ListVal, Quantity, RangeVal, RefVal
from sculptor.lang.schemas import declaration_kinds

NODE_SECTIONS = ("cbla", "prescribed")
MAX_TEMPLATE_DEPTH = 32
MAX_REPEAT = 100_000


@functools.lru_cache(maxsize=4096)
def _expr_of(text: str) -> ast.Expr | None:
    """The expression `text` (parsed once per distinct text), or None."""
    try:
        f = parse_source(f"_ = {text}", "<interpolation>")
    except ParseError:
        return None
    if len(f.items) != 1 or not isinstance(f.items[0], ast.Prop):
        return None
    return f.items[0].value


def _parse_expr(text: str, span: Span) -> ast.Expr:
    """Parse the expression inside a `{...}` interpolation."""
    expr = _interpolation(text, span)
    if expr is None:
        raise EvalError(f"'{{{text}}}' is not an expression.", "Write a name or arithmetic inside '{ }'.", span)
    return expr


@functools.lru_cache(maxsize=65536)
def _interpolation(text: str, span: Span) -> ast.Expr | None:
    """The expression `text` with its spans on the string at `span`, built once per
    place: a template's strings are interpolated once per instance."""
    expr = _expr_of(text)
    return None if expr is None else _respan(expr, span)


def _respan(e, span: Span):
    """Point an interpolated expression's spans at the string it came from."""
    if dataclasses.is_dataclass(e):
        changes = {}
        for f in dataclasses.fields(e):
            v = getattr(e, f.name)
            if isinstance(v, Span):
                changes[f.name] = span
            elif dataclasses.is_dataclass(v):
                changes[f.name] = _respan(v, span)
            elif isinstance(v, tuple):
                changes[f.name] = tuple(_respan(x, span) for x in v)
        return dataclasses.replace(e, **changes)
    return e


@dataclass(frozen=True)
class _Ctx:
    """Where the items being expanded sit."""

    scope: str
    cluster: str | None
    top: bool  # at the top level of a file (not in a cluster or template)
    templates: tuple[str, ...]  # templates being expanded (recursion check)


def _join(scope: str, name: str) -> str:
    return f"{scope}.{name}" if scope else name


class Resolver:
    """Expands one main file (and what it includes) into a Resolved table."""

    def __init__(self, sources: dict[str, str]):
        self.sources = sources
        self.diags: list[Diagnostic] = []
        self.templates: dict[str, ast.Template] = {}
        self.actions: dict[int, tuple[ast.ActionBlock, RAction]] = {}  # constant action blocks, by identity
        self.out = Resolved(sculpture="")
        self.kinds = frozenset(declaration_kinds())  # asked per declaration: a set, read once per file

    def err(self, code: str, message: str, hint: str, span: Span | None) -> None:
        self.diags.append(error(code, message, hint, span))

    # ----------------------------------------------------------------- files
    def load(self, path: str, span: Span | None, stack: tuple[str, ...]) -> ast.File | None:
        key = os.path.normpath(os.path.abspath(path))
        if key in stack:
            chain = " -> ".join(os.path.basename(p) for p in stack[stack.index(key):] + (key,))
            self.err("E202", f"Include cycle: {chain}.", "Remove one of these includes; a file may not include itself.", span)
            return None
        if path in self.sources:
            text = self.sources[path]
        else:
            text, diag = read_source(path)
            if diag is not None:
                self.diags.append(diag if diag.span else error(diag.code, diag.message, diag.hint, span))
                return None
            self.sources[path] = text
        try:
            return parse_source(text, path)
        except ParseError as exc:
            self.diags.extend(exc.diagnostics)
            return None

    def gather(self, file: ast.File, stack: tuple[str, ...]) -> list[ast.Item]:
        """The file's items with includes spliced in and templates collected."""
        key = os.path.normpath(os.path.abspath(file.path))
        items: list[ast.Item] = []
        for item in file.items:
            if isinstance(item, ast.Include):
                target = os.path.normpath(os.path.join(os.path.dirname(file.path), item.path))
                if not os.path.exists(target) and target not in self.sources:
                    self.err("E201", f"The included file '{item.path}' does not exist (looked for {target}).",
                             "Check the path; it is relative to the file that includes it.", item.span)
                    continue
                inner = self.load(target, item.span, stack + (key,))
                if inner is not None:
                    for sub in self.gather(inner, stack + (key,)):
                        if isinstance(sub, ast.Sculpture):
                            self.err("E210", "An included file may not declare the sculpture header.",
                                     "Keep the 'sculpture' line in the main file only.", sub.span)
                        else:
                            items.append(sub)
            elif isinstance(item, ast.Template):
                if item.name in self.templates:
                    first = self.templates[item.name].span
                    self.err("E206", f"Template '{item.name}' is declared twice (first at {first.file}:{first.line}).",
                             "Rename one of them.", item.span)
                else:
                    self.templates[item.name] = item
            else:
                items.append(item)
        return items

    # ------------------------------------------------------------ expansion
    def run(self, path: str) -> Resolved:
        self.out.path = path
        main = self.load(path, None, ())
        if main is None:
            return self.out
        self.out.sculpture = os.path.splitext(os.path.basename(path))[0]
        items = self.gather(main, ())
        headers = [i for i in items if isinstance(i, ast.Sculpture)]
        for extra in headers[1:]:
            self.err("E206", "The sculpture header appears twice.", "Keep one 'sculpture' line.", extra.span)
        ev = Evaluator({}, "", _parse_expr)
        if headers:
            self.out.sculpture = headers[0].name
            self.out.header = self.props(headers[0].body or (), ev, "the sculpture header")
        self.expand([i for i in items if not isinstance(i, ast.Sculpture)], ev, _Ctx("", None, True, ()))
        return self.out

    def expand(self, items, ev: Evaluator, ctx: _Ctx) -> None:
        prev = None
        for item in items:
            try:
                if not self.unit_typo(prev, item):
                    self.item(item, ev, ctx)
            except EvalError as exc:
                self.err("E212", exc.message, exc.hint, exc.span)
            prev = item

    def unit_typo(self, prev: ast.Item | None, item: ast.Item) -> bool:
        """Report `period = 5 seconds` followed by `cbla { }` (which parses as a
        declaration of kind 'seconds') as the misspelt unit it is (E107)."""
        if not isinstance(item, ast.Decl) or item.kind in self.kinds:
            return False
        typo = unit_typo_before(prev, item)
        if typo is not None:
            self.diags.append(typo)
        return typo is not None

    def item(self, item: ast.Item, ev: Evaluator, ctx: _Ctx) -> None:
        if isinstance(item, ast.Decl):
            self.decl(item, ev, ctx)
        elif isinstance(item, ast.Use):
            self.use(item, ev, ctx)
        elif isinstance(item, ast.Repeat):
            self.repeat(item, ev, ctx)
        elif isinstance(item, ast.Links):
            self.links(item, ev, ctx)
        elif isinstance(item, ast.Profile) and ctx.top:
            self.profile(item, ev)
        elif isinstance(item, (ast.Template, ast.Include)):
            what = "template" if isinstance(item, ast.Template) else "include"
            self.err("E210", f"'{what}' may only appear at the top level of a file.", f"Move the {what} out of this block.", item.span)
        else:
            self.misplaced(item, "here")

    def misplaced(self, item, where: str) -> None:
        names = {ast.Prop: "An option", ast.Section: "A block", ast.Rule: "A 'when' rule", ast.Otherwise: "'otherwise'",
                 ast.RandomStmt: "'random'", ast.Link: "A link", ast.Profile: "A profile", ast.Sculpture: "The sculpture header"}
        what = names.get(type(item), "This statement")
        hints = {ast.Prop: "Options belong inside a declaration's braces.",
                 ast.Rule: "Rules belong in a node's 'prescribed { }' block.",
                 ast.Otherwise: "Put it in a node's 'prescribed { }' block.",
                 ast.RandomStmt: "Put it in a node's 'prescribed { }' block or a 'links' block.",
                 ast.Link: "Links belong in a 'links NAME { }' block.",
                 ast.Profile: "Declare profiles at the top level."}
        self.err("E210", f"{what} cannot appear {where}.", hints.get(type(item), "Move it to where it belongs."), item.span)

    def name_of(self, name: ast.Name, ev: Evaluator) -> str:
        text = ev.interpolate(name.text, name.span) if name.quoted else name.text
        if not text.isidentifier():  # empty, dotted, or not letters, digits and underscores
            raise EvalError(f"'{text}' is not a valid name.", "Names are letters, digits and '_', starting with a letter.", name.span)
        if text in keywords():
            raise EvalError(f"'{text}' is a keyword of the language, so it cannot name a declaration.",
                            f"Choose another name, e.g. '{text}_1'.", name.span)
        return text

    def decl(self, d: ast.Decl, ev: Evaluator, ctx: _Ctx) -> None:
        if d.kind not in self.kinds:
            kinds = declaration_kinds()
            self.err("E208", f"'{d.kind}' is not a kind of declaration.",
                     ("Use one of: " + ", ".join(kinds) + "." + did_you_mean(d.kind, kinds)).strip(), d.kind_span)
            return
        name = self.name_of(d.name, ev)
        qname = _join(ctx.scope, name)
        if d.kind == "cluster":
            if ctx.cluster is not None:
                self.err("E210", "A cluster cannot sit inside another cluster.", "Declare clusters at the top level or in a template.", d.span)
                return
            if not self.register(Entity("cluster", qname, ctx.scope, qname, d.hint, d.span, d.name.span)):
                return
            self.expand(d.body, ev.child(scope=qname), _Ctx(qname, qname, False, ctx.templates))
            return
        ent = Entity(d.kind, qname, ctx.scope, ctx.cluster, d.hint, d.span, d.name.span)
        if d.hint is not None and d.kind != "node":
            self.err("E210", f"Only nodes take a kind after ':'; '{d.kind} {name}' does not.", "Remove ': " + d.hint + "'.", d.span)
        sections = NODE_SECTIONS if d.kind == "node" else ()
        owner = f"{d.kind} {qname}"
        for prev, item in zip((None,) + d.body, d.body):
            try:
                if isinstance(item, ast.Prop):
                    self.add_prop(ent.props, item, ev, owner)
                elif self.unit_typo(prev, item):
                    continue
                elif isinstance(item, ast.Section) and item.name in sections:
                    if item.name in ent.sections:
                        self.err("E206", f"Node {qname} has two '{item.name}' blocks.", "Merge them into one.", item.span)
                    else:
                        ent.sections[item.name] = self.section(item, ev if ev.scope == ctx.scope else ev.child(scope=ctx.scope))
                elif isinstance(item, ast.Section):
                    hint = (f"A node takes 'cbla {{ }}' and 'prescribed {{ }}' blocks." + did_you_mean(item.name, NODE_SECTIONS)
                            if d.kind == "node" else f"A {d.kind} takes only options (name = value).")
                    self.err("E210", f"'{item.name} {{ }}' is not a block a {d.kind} can have.", hint, item.span)
                else:
                    self.misplaced(item, f"inside a {d.kind}")
            except EvalError as exc:
                self.err("E212", exc.message, exc.hint, exc.span)
        self.register(ent)

    def register(self, ent: Entity) -> bool:
        first = self.out.entities.get(ent.name)
        if first is not None:
            self.err("E206", f"The name '{ent.name}' is declared twice (first at {first.span.file}:{first.span.line}).",
                     "Give each declaration its own name.", ent.name_span)
            return False
        self.out.entities[ent.name] = ent
        return True

    def add_prop(self, props: dict[str, RProp], p: ast.Prop, ev: Evaluator, owner: str) -> None:
        if p.key in props:
            self.err("E206", f"'{p.key}' is set twice in {owner}.", "Keep one of the two settings.", p.key_span)
            return
        props[p.key] = RProp(p.key, ev.eval(p.value), p.key_span, p.value.span)

    def props(self, body, ev: Evaluator, owner: str) -> dict[str, RProp]:
        out: dict[str, RProp] = {}
        for item in body:
            if isinstance(item, ast.Prop):
                try:
                    self.add_prop(out, item, ev, owner)
                except EvalError as exc:
                    self.err("E212", exc.message, exc.hint, exc.span)
            else:
                self.misplaced(item, f"in {owner}")
        return out

    def section(self, s: ast.Section, ev: Evaluator) -> RSection:
        sec = RSection(s.name, s.span)
        for item in s.body:
            try:
                if isinstance(item, ast.Prop):
                    self.add_prop(sec.props, item, ev, f"the {s.name} block")
                elif s.name == "prescribed" and isinstance(item, ast.Rule):
                    sec.rules.append(RRule(self.conds(item.when, ev), self.conds(item.until, ev), self.conds(item.unless, ev),
                                           self.action(item.action, ev), item.span))
                elif s.name == "prescribed" and isinstance(item, ast.Otherwise):
                    if sec.otherwise is not None:
                        self.err("E206", "'otherwise' appears twice.", "Keep one 'otherwise'.", item.span)
                    sec.otherwise = self.action(item.action, ev)
                elif s.name == "prescribed" and isinstance(item, ast.RandomStmt):
                    call = ev.call("random", item.args, item.span)
                    action = self.action(item.action, ev) if item.action is not None else None
                    sec.randoms.append(RRandom(call, action, item.span))
                else:
                    self.misplaced(item, f"in a {s.name} block")
            except EvalError as exc:
                self.err("E212", exc.message, exc.hint, exc.span)
        return sec

    def conds(self, conds, ev: Evaluator) -> tuple[RCond, ...]:
        out = []
        for c in conds:
            ref = ev.eval(c.ref)
            if not isinstance(ref, RefVal):
                raise EvalError(f"'{c.ref.dotted}' must name a sensor or node.", "Compare a sensor or a node's output.", c.ref.span)
            out.append(RCond(ref, c.op, ev.eval(c.value), c.span))
        return tuple(out)

    def action(self, a: ast.ActionBlock, ev: Evaluator) -> RAction:
        """The action block's clauses evaluated; a block of constants (`{ set 100 %, hold 3 s }`)
        is built once and shared by every instance of its template, so the checker converts it once."""
        hit = self.actions.get(id(a))
        if hit is not None and hit[0] is a:
            return hit[1]
        out = RAction(tuple(RClause(c.word, ev.eval(c.value) if c.value is not None else None, c.span) for c in a.clauses), a.span)
        if all(c.value is None or ev.constant(c.value) for c in a.clauses):
            self.actions[id(a)] = (a, out)
        return out

    def use(self, u: ast.Use, ev: Evaluator, ctx: _Ctx) -> None:
        t = self.templates.get(u.template)
        if t is None:
            self.err("E203", f"There is no template called '{u.template}'.",
                     ("Declare it with 'template " + u.template + "(...) { }'." + did_you_mean(u.template, self.templates)), u.span)
            return
        if u.template in ctx.templates or len(ctx.templates) >= MAX_TEMPLATE_DEPTH:
            chain = " -> ".join(ctx.templates + (u.template,))
            self.err("E204", f"Template recursion: {chain}.", "A template may not use itself, directly or through others.", u.span)
            return
        env = self.bind_args(t, u, ev)
        if env is None:
            return
        scope = _join(ctx.scope, self.name_of(u.alias, ev)) if u.alias is not None else ctx.scope
        inner = Evaluator({}, scope, _parse_expr, ev.memo).child(env)
        self.expand(t.body, inner, _Ctx(scope, ctx.cluster, False, ctx.templates + (u.template,)))

    def bind_args(self, t: ast.Template, u: ast.Use, ev: Evaluator) -> dict[str, Binding] | None:
        names = [p.name for p in t.params]
        env: dict[str, Binding] = {}
        ok = True
        positional = [a for a in u.args if a.name is None]
        if len(positional) > len(names):
            self.err("E205", f"Template '{t.name}' takes {len(names)} parameters, {len(positional)} given.",
                     f"Its parameters are: {', '.join(names) or 'none'}.", u.span)
            return None
        for p, a in zip(t.params, positional):
            env[p.name] = Binding(ev.eval(a.value), ev.scope)
        for a in u.args:
            if a.name is None:
                continue
            if a.name not in names:
                self.err("E205", f"Template '{t.name}' has no parameter '{a.name}'.",
                         f"Its parameters are: {', '.join(names) or 'none'}." + did_you_mean(a.name, names), a.span)
                ok = False
            elif a.name in env:
                self.err("E205", f"Parameter '{a.name}' is given twice.", "Give each parameter once.", a.span)
                ok = False
            else:
                env[a.name] = Binding(ev.eval(a.value), ev.scope)
        defaults = Evaluator({}, ev.scope, _parse_expr, ev.memo).child(env)
        for p in t.params:
            if p.name not in env:
                if p.default is None:
                    self.err("E205", f"Template '{t.name}' needs a value for '{p.name}'.",
                             f"Add '{p.name} = ...' to the use of {t.name}.", u.span)
                    ok = False
                else:
                    env[p.name] = Binding(defaults.eval(p.default), ev.scope)
        return env if ok else None

    def repeat(self, r: ast.Repeat, ev: Evaluator, ctx: _Ctx) -> None:
        over = ev.eval(r.over)
        if isinstance(over, RangeVal) and isinstance(over.lo, Quantity) and isinstance(over.hi, Quantity):
            lo, hi = over.lo.value, over.hi.value
            if not (float(lo).is_integer() and float(hi).is_integer()):
                raise EvalError("A repeat range needs whole numbers.", "Write it like 0..2.", r.over.span)
            if hi - lo + 1 > MAX_REPEAT:
                raise EvalError(f"The repeat runs {int(hi - lo + 1)} times, more than {MAX_REPEAT}.", "Use a smaller range.", r.over.span)
            values = [Quantity(float(v), None, r.over.span) for v in range(int(lo), int(hi) + 1)]
            if not values:
                self.diags.append(warning("W304", f"The range {lo:g}..{hi:g} is empty, so this repeat makes nothing.",
                                          f"A range runs upwards from low to high: write {hi:g}..{lo:g}.", r.over.span))
        elif isinstance(over, ListVal):
            values = list(over.items)
        else:
            raise EvalError("'repeat ... in' needs a range like 0..2 or a list.", "Write 'repeat j in 0..2 { ... }'.", r.over.span)
        for v in values:
            self.expand(r.body, ev.child({r.var: Binding(v, ev.scope)}), ctx)

    def links(self, lk: ast.Links, ev: Evaluator, ctx: _Ctx) -> None:
        if lk.name not in self.out.link_sets:
            self.out.link_sets.append(lk.name)
        for item in lk.body:
            try:
                if isinstance(item, ast.Link):
                    left = [ev.eval(r) for r in item.left]
                    right = [ev.eval(r) for r in item.right]
                    for v in left + right:
                        if not isinstance(v, RefVal):
                            raise EvalError("A link joins node names.", "Name nodes on both sides of the arrow.", item.span)
                    pairs = []
                    if item.arrow in ("->", "<->"):
                        pairs += [(a, b) for a in left for b in right]
                    if item.arrow in ("<-", "<->"):
                        pairs += [(b, a) for a in left for b in right]
                    for src, dst in pairs:
                        self.out.links.append(RLink(src, dst, lk.name, item.span))
                elif isinstance(item, ast.RandomStmt):
                    if item.action is not None:
                        self.err("E210", "A random link request takes no action block.", "Write 'random(count, seed = N)'.", item.action.span)
                    call = ev.call("random", item.args, item.span)
                    self.out.generators.append(RGenerator(lk.name, call, item.span))
                else:
                    self.misplaced(item, "in a links block")
            except EvalError as exc:
                self.err("E212", exc.message, exc.hint, exc.span)

    def profile(self, p: ast.Profile, ev: Evaluator) -> None:
        if p.name in self.out.profiles:
            self.err("E206", f"Profile '{p.name}' is declared twice.", "Merge the two profiles or rename one.", p.span)
            return
        sec = RSection(p.name, p.span)
        for item in p.body:
            try:
                if isinstance(item, ast.Prop):
                    self.add_prop(sec.props, item, ev, f"profile {p.name}")
                elif isinstance(item, ast.Section):
                    sec.sections[item.name] = RSection(item.name, item.span, props=self.props(item.body, ev, f"profile {p.name} {item.name}"))
                else:
                    self.misplaced(item, "in a profile")
            except EvalError as exc:
                self.err("E212", exc.message, exc.hint, exc.span)
        self.out.profiles[p.name] = sec


def resolve(path: str, sources: dict[str, str]) -> tuple[Resolved, list[Diagnostic]]:
    """Expand the file at `path` (text taken from `sources` when present)."""
    r = Resolver(sources)
    out = r.run(path)
    return out, r.diags


__all__ = ["resolve", "Resolver"]
