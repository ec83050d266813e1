"""The layout rules a reader relies on, checked on the sources (read with `ast`, nothing imported):

* no import cycles, counting the imports inside functions too (a lazy import still ties two modules together);
* no import from a lower layer up (`LAYERS`), except a result's ``.plot()`` handing off to the figures;
* no module over 420 lines and no function over 80 lines (docstring not counted) without a one-line reason
  (``long because`` in the module's first 15 lines; a ``# long because: ...`` comment on or just above the
  ``def``);
* no re-export modules: no module made only of imports, no ``__all__`` naming what the module imports, no import
  kept only to be re-exported (package ``__init__`` files, which gather their package's names, excepted).

`ALLOWED` lists what is still in the tree on the day of writing, each with its one-line reason and the issue that
removes it; an entry that no longer matches anything fails too, so the list only shrinks.
"""
import ast

import pytest
from source_graph import SRC, find_cycle, functions, imports, sources

#: layer of each top-level module or package of helixdyn: an import may go to the same or a lower layer only
LAYERS = {
    # 0 foundations: errors, checks, threads, atomic files, cache files
    "errors": 0, "lazy": 0, "threads": 0, "schema": 0, "folder_lock": 0, "lifeline": 0, "output": 0,
    "cache_entry": 0, "dask_guard": 0, "lookup_memo": 0, "kernel_choice": 0,
    # 1-4 domain objects and their solvers
    "gear": 1, "measurement": 2, "contact": 2, "system": 3, "result_cache": 3, "deflection": 4,
    # 5-9 the case and what runs on it
    "case": 5, "case_deviations": 5, "run_defaults": 5, "cases": 5,
    "pipeline": 6, "dynamics": 7, "tolerance": 8, "design": 9,
    # 10-13 estimates, figures, the report and the command line
    "budget": 10, "ltca_file": 10, "case_doc": 10, "figures": 10, "report": 11, "commands": 12, "cli": 13,
}
#: where a result's ``.plot()`` may hand off to (lazily, inside a method named ``plot``)
FIGURE_MODULES = ("helixdyn.figures",)

#: import edges (importer, imported) still allowed to close a cycle or to go up a layer: reason and issue
ALLOWED_IMPORTS = {
}
#: functions over 80 lines that stay long: reason (prefer "# long because ..." above the function)
ALLOWED_LONG: dict[str, str] = {}
#: modules whose ``__all__`` still names imported objects: reason and issue
ALLOWED_REEXPORTS: dict[str, str] = {}
MODULE_LINES, FUNCTION_LINES = 420, 80


def _layer(module: str):
    parts = module.split(".")
    return LAYERS.get(parts[1]) if len(parts) > 1 else None


def test_every_top_level_module_has_a_layer():
    tops = {m.split(".")[1] for m in sources() if m.count(".") >= 1}
    assert tops - {"cases"} <= set(LAYERS), f"give these a layer in LAYERS: {sorted(tops - set(LAYERS))}"


def test_no_import_cycles():
    edges = {(i.source, i.target) for i in imports()}
    cycle = find_cycle(edges - set(ALLOWED_IMPORTS))
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_no_upward_imports():
    up = []
    for i in imports():
        low, high = _layer(i.source), _layer(i.target)
        if low is None or high is None or high <= low or (i.source, i.target) in ALLOWED_IMPORTS:
            continue
        if i.lazy and i.function == "plot" and i.target.startswith(FIGURE_MODULES):
            continue
        up.append(f"{i.source}:{i.line} imports {i.target} (layer {low} -> {high})")
    assert not up, "imports from a lower layer up:\n" + "\n".join(up)


def test_allowed_imports_still_exist():
    edges = {(i.source, i.target) for i in imports()}
    gone = [edge for edge in ALLOWED_IMPORTS if edge not in edges]
    assert not gone, f"remove from ALLOWED_IMPORTS (fixed): {gone}"


def test_modules_stay_short_or_say_why():
    long = []
    for name, path in sources().items():
        lines = path.read_text(encoding="utf-8").splitlines()
        if len(lines) > MODULE_LINES and "long because" not in "\n".join(lines[:15]):
            long.append(f"{name}: {len(lines)} lines")
    assert not long, "modules over 420 lines without a reason:\n" + "\n".join(long)


def test_functions_stay_short_or_say_why():
    found = {f"{m}:{q}": (line, n, above) for m, q, line, n, above in functions()}
    long = [f"{k} (line {line}): {n} lines" for k, (line, n, above) in found.items()
            if n > FUNCTION_LINES and "# long because" not in above and k not in ALLOWED_LONG]
    assert not long, "functions over 80 lines without a reason:\n" + "\n".join(long)
    fixed = [k for k in ALLOWED_LONG if k not in found or found[k][1] <= FUNCTION_LINES]
    assert not fixed, f"remove from ALLOWED_LONG (now short or gone): {fixed}"


def _reexports(path):
    """Names a module's ``__all__`` takes from its imports, and whether it holds nothing but imports."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    imported, names = set(), []
    for node in tree.body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            imported |= {(a.asname or a.name).split(".")[0] for a in node.names}
        elif isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in node.targets):
            names = ast.literal_eval(node.value)
    only_imports = all(isinstance(n, (ast.Import, ast.ImportFrom)) or
                       (isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant)) for n in tree.body)
    return sorted(set(names) & imported), only_imports and bool(tree.body)


def test_no_reexport_modules():
    bad = []
    for name, path in sources().items():
        if path.name == "__init__.py":
            continue
        names, only_imports = _reexports(path)
        text = path.read_text(encoding="utf-8")
        if only_imports:
            bad.append(f"{name}: nothing but imports")
        elif (names or "re-exported" in text) and name not in ALLOWED_REEXPORTS:
            bad.append(f"{name}: re-exports {names or 'imports marked re-exported'}")
    assert not bad, "re-export modules (one name per thing):\n" + "\n".join(bad)
    stale = [m for m in ALLOWED_REEXPORTS if not _reexports(sources()[m])[0]]
    assert not stale, f"remove from ALLOWED_REEXPORTS (fixed): {stale}"


@pytest.mark.parametrize("rule", ["cycle", "upward", "function", "reexport"])
def test_the_rules_catch_what_they_forbid(tmp_path, rule):
    """Each rule, applied to a small made-up tree, finds the fault it is there for."""
    if rule == "cycle":
        assert find_cycle({("a", "b"), ("b", "c"), ("c", "a")}) == ["a", "b", "c", "a"]
        assert find_cycle({("a", "b"), ("b", "c")}) is None
    elif rule == "upward":
        assert _layer("helixdyn.gear.geometry") < _layer("helixdyn.system.model") < _layer("helixdyn.commands.ltca")
    elif rule == "function":
        (tmp_path / "m.py").write_text("def f():\n    '''doc\n    more'''\n" + "    x = 1\n" * 81)
        import source_graph
        old = source_graph.SRC
        try:
            source_graph.SRC = tmp_path
            (row,) = source_graph.functions()
        finally:
            source_graph.SRC = old
        assert row[1] == "f" and row[3] == 82  # def line + 81 body lines, the docstring not counted
    else:
        (tmp_path / "shim.py").write_text('"""old name"""\nfrom .real import thing\n')
        (tmp_path / "mixed.py").write_text('from .real import thing\n\ndef own():\n    pass\n\n'
                                           '__all__ = ["own", "thing"]\n')
        assert _reexports(tmp_path / "shim.py") == ([], True)
        assert _reexports(tmp_path / "mixed.py") == (["thing"], False)
    assert SRC.is_dir()
