"""Tables in the docs generated from the code, and the check that none is stale.

A generated table sits in a Markdown file of docs/ between two markers::

    <!-- table: dynamics-results -->
    | errors | torque [N m] | ... |
    <!-- /table -->

and a generator of the same name writes it: a function in a ``docs/tables_*.py`` module, registered with
``@table("dynamics-results")`` (``slow=True`` when it takes more than a few seconds), that returns the Markdown
text. Then

    python docs/doctables.py                 # check the fast tables: exit 1 and a diff when one is stale
    python docs/doctables.py --slow          # ... all of them
    python docs/doctables.py --write [NAME]  # regenerate (all, or the tables named) in place

A number in a table is stale when the code's differs from it by more than one unit of its last printed digit (so
that round-off in the last digit does not count, and any real change does); every other character must match.
``tests/structure/test_doc_tables.py`` runs the check: the fast tables in the default suite, the slow ones with
``-m slow``. To add a table: write its generator in a ``docs/tables_<topic>.py`` and put the two markers where it
goes; ``--write NAME`` fills it in.
"""
from __future__ import annotations

import argparse
import difflib
import importlib.util
import json
import re
import sys
from dataclasses import dataclass
from pathlib import Path

DOCS = Path(__file__).resolve().parent
BLOCK = re.compile(r"(<!-- table: (?P<name>[\w.-]+) -->\n)(?P<body>.*?)(<!-- /table -->)", re.S)
#: a number not inside a word (the digits of a commit such as 0a3e745 are text)
NUMBER = re.compile(r"(?<![A-Za-z0-9_])[-+−]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


@dataclass
class Generator:
    """A registered table: its name, the function writing it, whether it is slow, its module file."""

    name: str
    function: object
    slow: bool
    module: str


REGISTRY: dict[str, Generator] = {}
MEASUREMENTS = DOCS.parent / "bench" / "measurements"


def newest_measurements(kind: str = "") -> dict:
    """The newest checked-in measurements file of bench/measurements/`kind` (file names are dates, so they sort in
    time) as a dict, with its path under ``file``: the benchmark tables are rendered from these, since a
    benchmark cannot be re-timed in a test."""
    folder = MEASUREMENTS / kind if kind else MEASUREMENTS
    files = sorted(folder.glob("*.json"))
    if not files:
        raise FileNotFoundError(f"no measurements in {folder}")
    data = json.loads(files[-1].read_text(encoding="utf-8"))
    data["file"] = files[-1].relative_to(DOCS.parent).as_posix()
    return data


def table(name: str, slow: bool = False):
    """Register the decorated function (no arguments, returns the table's Markdown) as the generator of ``name``."""
    def register(function):
        if name in REGISTRY and REGISTRY[name].function is not function:
            raise ValueError(f"two generators for the table {name!r}")
        REGISTRY[name] = Generator(name, function, slow, function.__module__)
        return function
    return register


def load_generators() -> dict[str, Generator]:
    """Import every ``docs/tables_*.py`` (registering its generators) and return the registry."""
    sys.modules.setdefault("doctables", sys.modules[__name__])
    for path in sorted(DOCS.glob("tables_*.py")):
        name = f"doctables_{path.stem}"
        if name not in sys.modules:
            spec = importlib.util.spec_from_file_location(name, path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[name] = module
            spec.loader.exec_module(module)
    return REGISTRY


def blocks() -> dict[str, tuple[Path, str]]:
    """Every generated block in docs/*.md: name -> (file, current body)."""
    out = {}
    for path in sorted(DOCS.glob("*.md")):
        for m in BLOCK.finditer(path.read_text(encoding="utf-8")):
            if m["name"] in out:
                raise ValueError(f"table {m['name']!r} appears twice ({out[m['name']][0].name}, {path.name})")
            out[m["name"]] = (path, m["body"])
    return out


def _unit(token: str) -> float:
    """One unit of the last printed digit of a number token ('2.774' -> 0.001, '1.2e-05' -> 1e-06, '17' -> 1)."""
    mantissa, _, exponent = token.replace("−", "-").lower().partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 10.0 ** (int(exponent or 0) - decimals)


def stale(doc: str, new: str) -> list[str]:
    """Where ``new`` (the code's table) departs from ``doc`` (the file's): differing text, or a number off by more
    than one unit of its last digit in the file. Empty when the table is current."""
    split = lambda s: (NUMBER.split(s), NUMBER.findall(s))  # noqa: E731
    (doc_text, doc_nums), (new_text, new_nums) = split(doc), split(new)
    if doc_text != new_text or len(doc_nums) != len(new_nums):
        return [ln for ln in difflib.unified_diff(doc.splitlines(), new.splitlines(), "docs", "code", lineterm="")]
    out = []
    for a, b in zip(doc_nums, new_nums):
        x, y = (float(t.replace("−", "-")) for t in (a, b))
        if abs(x - y) > 1.000001 * _unit(a):
            out.append(f"{a} -> {b}")
    return out


def render(name: str) -> str:
    """The generator's Markdown, ending with one newline."""
    text = load_generators()[name].function()
    return text.rstrip("\n") + "\n"


def write(name: str) -> Path:
    """Regenerate one table in place; returns its file."""
    path, _ = blocks()[name]
    body = render(name)  # first: the file is read after the (maybe long) render, so edits made meanwhile stay
    text = path.read_text(encoding="utf-8")
    new = BLOCK.sub(lambda m: m.group(1) + body + m.group(4) if m["name"] == name else m.group(0), text)
    path.write_text(new, encoding="utf-8")
    return path


def check(name: str) -> list[str]:
    """Stale numbers or text of one table (empty: current)."""
    return stale(blocks()[name][1], render(name))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="Check or regenerate the docs' generated tables.")
    p.add_argument("names", nargs="*", help="tables to check or write (default: all; the slow ones with --slow)")
    p.add_argument("--slow", action="store_true", help="include the slow tables")
    p.add_argument("--write", action="store_true", help="regenerate in place instead of checking")
    args = p.parse_args(argv)
    gens, found = load_generators(), blocks()
    missing = sorted(set(gens) ^ set(found))
    if missing:
        print("tables without a block or a generator: " + ", ".join(missing))
        return 1
    names = args.names or [n for n, g in gens.items() if args.slow or not g.slow]
    bad = 0
    for name in names:
        if args.write:
            print(f"wrote {name} in {write(name).name}")
            continue
        diff = check(name)
        print(f"{name}: {'current' if not diff else 'STALE'}")
        for line in diff:
            print(f"    {line}")
        bad += bool(diff)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
