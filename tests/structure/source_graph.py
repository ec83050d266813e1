"""The import graph and the function lengths of the helixdyn sources, read with `ast` (nothing is imported), for
the structure rules of `test_rules.py`."""
from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src" / "helixdyn"


@dataclass(frozen=True)
class Import:
    """One import of a helixdyn module by another: where it stands and whether it runs at import time."""

    source: str  # importing module
    target: str  # imported module
    line: int
    lazy: bool  # inside a function (runs when called, not when the module is imported)
    function: str  # the enclosing function's name ("" at module level)


def module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    return ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)


def sources() -> dict[str, Path]:
    """{module name: file} of every helixdyn module."""
    return {module_name(p): p for p in sorted(SRC.rglob("*.py"))}


def _targets(node, package: str, modules) -> list[str]:
    """The helixdyn modules an import statement loads (a package only where a name is taken from its
    ``__init__``, not where every name is a submodule)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name in modules]
    if node.level:
        base = package.split(".")[:len(package.split(".")) - node.level + 1]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    if target not in modules:
        return []
    subs = [f"{target}.{a.name}" for a in node.names if f"{target}.{a.name}" in modules]
    own = [a for a in node.names if f"{target}.{a.name}" not in modules]
    return subs + ([target] if own else [])


def imports() -> list[Import]:
    """Every import between helixdyn modules, at module level and inside functions."""
    modules = sources()
    found = []
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        tree = ast.parse(path.read_text(encoding="utf-8"))

        def visit(node, function=""):
            for child in ast.iter_child_nodes(node):
                if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    visit(child, child.name)
                    continue
                if isinstance(child, (ast.Import, ast.ImportFrom)):
                    for target in _targets(child, package, modules):
                        if target != name:
                            found.append(Import(name, target, child.lineno, bool(function), function))
                visit(child, function)

        visit(tree)
    return found


def find_cycle(edges) -> list[str] | None:
    """One cycle of the directed graph {(a, b)}, as a list of its modules, or None."""
    graph = {}
    for a, b in edges:
        graph.setdefault(a, set()).add(b)
    state, stack = {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == "open":
                return stack[stack.index(d):] + [d]
            if d not in state:
                cycle = visit(d)
                if cycle:
                    return cycle
        stack.pop()
        state[m] = "done"
        return None

    for m in sorted(graph):
        if m not in state:
            cycle = visit(m)
            if cycle:
                return cycle
    return None


def functions():
    """(module, qualified name, first line, lines without the docstring, the lines just above the def) of every
    function and method."""
    out = []
    for name, path in sources().items():
        text = path.read_text(encoding="utf-8").splitlines()
        tree = ast.parse("\n".join(text))

        def visit(node, prefix=""):
            for child in ast.iter_child_nodes(node):
                if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                    qual = f"{prefix}{child.name}"
                    if not isinstance(child, ast.ClassDef):
                        length = child.end_lineno - child.lineno + 1
                        first = child.body[0]
                        if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) \
                                and isinstance(first.value.value, str):
                            length -= first.end_lineno - first.lineno + 1
                        top = min([child.lineno] + [d.lineno for d in child.decorator_list])
                        above = "\n".join(text[max(top - 3, 0):child.lineno])
                        out.append((name, qual, child.lineno, length, above))
                    visit(child, qual + ".")

        visit(tree)
    return out
