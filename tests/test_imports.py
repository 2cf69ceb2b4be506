"""Imports only point down: no cycle between sculptor's packages, nor between its modules.

Read from the source with ``ast``, every import statement counts, also one
inside a function (a lazy import hides a cycle from Python but not from the
design); only imports under ``if TYPE_CHECKING:`` do not, since they never
run. A package here is ``sculptor.<name>`` (``sculptor.backends.<name>`` for
a backend); ``sculptor/graph.py`` is its own.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "sculptor"


def module_files(root: Path) -> dict[str, Path]:
    """Dotted module name -> file, for every module of the package at ``root``."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = [root.name, *path.relative_to(root).with_suffix("").parts]
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def _runs(tree: ast.AST) -> Iterator[ast.AST]:
    """Every node of ``tree`` outside ``if TYPE_CHECKING:`` blocks."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            yield from (n for child in node.orelse for n in (child, *_runs(child)))
            continue
        yield node
        yield from _runs(node)


def imported(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """The modules of ``modules`` that module ``name`` (at ``path``) imports, anywhere in its code.

    ``from a import b`` counts as an import of ``a.b`` when that is a module,
    else of ``a``; ``importlib.import_module("a.b")`` with a literal name
    counts too. A module's own parent packages are left out (importing
    anything of a package runs its ``__init__`` first).
    """
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in _runs(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*up, base] if base else up)
            found.update(f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names)
        elif (isinstance(node, ast.Call) and isinstance(node.func, (ast.Attribute, ast.Name))
              and getattr(node.func, "attr", getattr(node.func, "id", None)) == "import_module"
              and node.args and isinstance(node.args[0], ast.Constant)):
            found.add(node.args[0].value)
    return {m for m in found if m in modules and m != name and not name.startswith(m + ".")}


def package_of(module: str) -> str:
    parts = module.split(".")
    return ".".join(parts[:3] if len(parts) > 2 and parts[1] == "backends" else parts[:2])


def find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the directed graph ``edges`` as [a, b, ..., a], or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(v: str) -> list[str] | None:
        state[v] = 1
        path.append(v)
        for w in sorted(edges.get(v, ())):
            if state.get(w) == 1:
                return path[path.index(w):] + [w]
            if w not in state and (cycle := visit(w)):
                return cycle
        state[v] = 2
        path.pop()
        return None

    for v in sorted(edges):
        if v not in state and (cycle := visit(v)):
            return cycle
    return None


def import_graph(root: Path) -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(module -> modules it imports, package -> other packages it imports) of the package at ``root``."""
    modules = module_files(root)
    edges = {name: imported(name, path, modules) for name, path in modules.items()}
    packages: dict[str, set[str]] = {}
    for a, targets in edges.items():
        for b in targets:
            if package_of(a) != package_of(b) and package_of(b) != root.name:
                packages.setdefault(package_of(a), set()).add(package_of(b))
    return edges, packages


def test_no_import_cycle_between_packages():
    _, packages = import_graph(PACKAGE)
    cycle = find_cycle(packages)
    assert cycle is None, "packages import each other: " + " -> ".join(cycle)


def test_no_import_cycle_between_modules():
    edges, _ = import_graph(PACKAGE)
    cycle = find_cycle(edges)
    assert cycle is None, "modules import each other: " + " -> ".join(cycle)


def test_the_contracts_import_nothing_above_them():
    edges, _ = import_graph(PACKAGE)
    above = {(m, t) for m, targets in edges.items() if m.startswith("sculptor.contracts")
             for t in targets if not t.startswith("sculptor.contracts")}
    assert not above, sorted(above)


@pytest.mark.parametrize("source, cycle", [
    ("x = 1\n", None),
    ("def f():\n    from pkg import b\n", "pkg.a -> pkg.b -> pkg.a"),
    ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg.b import X\n", None),
    ("import importlib\ndef f():\n    return importlib.import_module('pkg.b')\n", "pkg.a -> pkg.b -> pkg.a"),
])
def test_the_checker_sees_lazy_imports_but_not_type_only_ones(tmp_path, source, cycle):
    """pkg.b imports pkg.a at its top; pkg.a imports pkg.b as ``source`` says."""
    root = tmp_path / "pkg"
    root.mkdir()
    (root / "__init__.py").write_text("")
    (root / "a.py").write_text(source)
    (root / "b.py").write_text("from pkg import a\n")
    edges, _ = import_graph(root)
    found = find_cycle(edges)
    assert (" -> ".join(found) if found else None) == cycle


# ------------------------------------------------- what checking a file needs

#: What a machine without a board or a plotting need may lack: `validate` and its kin import none of them.
HEAVY = ("numpy", "scipy", "sklearn", "matplotlib", "serial", "cobs")
EXAMPLE = str(PACKAGE.parent / "examples" / "testbed.sculpt")


def _without_heavy(*argv: str) -> subprocess.CompletedProcess:
    """``sculptor ARGV`` in a process where every module of :data:`HEAVY` fails to import."""
    code = (f"import sys\nfor name in {HEAVY!r}:\n    sys.modules[name] = None\n"
            "from sculptor.cli import main\nmain(sys.argv[1:], prog_name='sculptor')\n")
    return subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("argv", [
    ("validate", EXAMPLE), ("compile", EXAMPLE), ("fmt", "--check", EXAMPLE), ("graph", EXAMPLE), ("--version",),
], ids=lambda argv: argv[0])
def test_checking_a_file_needs_no_numpy_scikit_learn_matplotlib_or_pyserial(argv):
    done = _without_heavy(*argv)
    assert done.returncode == 0, done.stderr


def test_the_modules_really_are_blocked_there():
    done = _without_heavy("simulate", EXAMPLE, "--steps", "1", "--no-log")
    assert done.returncode != 0 and "ModuleNotFoundError: import of numpy halted" in done.stderr
