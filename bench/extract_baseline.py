"""The benchmark figures of 2026-12-20 (when issue #25 was filed), read from the git history of docs/benchmarks.md
into bench/measurements/baseline/2026-12-20.json: the baseline of the regression view (``benchmarks-regression``).

    python bench/extract_baseline.py          # write the file
    python bench/extract_baseline.py --check  # exit 1 when the file differs from what git history gives

The source is docs/benchmarks.md at `COMMIT`, its last version dated 2026-12-20 (the rows of the table on main
when the issue was filed, 96d23d6, and the two rows measured later that evening: the main job against the bare
imports and the sweep point). Each figure is found by the row it sits in (the start of its first cell) and a
pattern on its measured cell; nothing is typed by hand. A range ``5.8–7.9`` gives its low and high end (the
spread that run saw); ``a / b / c`` (min / median / max) its median and ends. The row's load is the one its cell
names nearest the figure, else the page's (an idle machine then).
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "bench" / "measurements" / "baseline" / "2026-12-20.json"
COMMIT = "0a88fdd1aae7e21bb564ba8a8ecfc6705477d8ae"  # docs/benchmarks.md: its last version dated 2026-12-20 (23:31 UTC)
SOURCE = "docs/benchmarks.md"
N = r"(\d+(?:\.\d+)?)"
THREE = rf"(?P<lo>{N[1:-1]}) / (?P<value>{N[1:-1]}) / (?P<hi>{N[1:-1]})"
RANGE = rf"(?P<lo>{N[1:-1]})–(?P<hi>{N[1:-1]})"

#: (key of the figure, start of its row's first cell, pattern on the measured cell, unit, clock)
SPECS = [
    ("ltca-figures", "main job, figures included", THREE + " s wall", "s", "wall"),
    ("ltca-no-figures", "the same without figures", THREE + " s", "s", "wall"),
    ("cold-figures-ratio", "main job against the floor", rf"figures / none (?P<value>{N[1:-1]})×", "×", "wall"),
    ("cold-over-bare", "main job against the floor", rf"ltca − bare imports (?P<value>{N[1:-1]}) s wall", "s", "wall"),
    ("cmd-long", "long-term set, 640", THREE + " s", "s", "wall"),
    ("ltca-long", "long-term set, 640", rf"bench row \(c\): (?P<value>{N[1:-1]}) s", "s", "wall"),
    ("cmd-hunting", "hunting cycle", rf"^(?P<value>{N[1:-1]}) s", "s", "wall"),
    ("ltca-short", "default short-term set, solve only", rf"^(?P<value>{N[1:-1]}) ms", "ms", "wall"),
    ("cmd-coupled-ratio", "LTCA coupled to the system", rf"whole process {N} × wall, (?P<value>{N[1:-1]}) × CPU",
     "×", "cpu"),
    ("contact-default-warm", "one contact solve, default grid", rf"^{RANGE} × one `cho_factor`", "×", "wall"),
    ("contact-default-cold", "one contact solve, default grid", rf"cold: {RANGE} ×", "×", "wall"),
    ("contact-fine-warm", "one contact solve, n = 321", rf"^{RANGE} × `cho_factor` warm", "×", "wall"),
    ("contact-fine-cold", "one contact solve, n = 321", rf"warm, {RANGE} × cold", "×", "wall"),
    ("ltca-stalls", "10 × `run_ltca`", rf"max / median (?P<value>{N[1:-1]})", "×", "wall"),
    ("hb-short-2500", "harmonic balance, short-term set", rf"^(?P<value>{N[1:-1]}) ms", "ms", "wall"),
    ("floquet-short-2500", "harmonic balance, short-term set", rf"\+ (?P<value>{N[1:-1]}) ms for the Floquet", "ms",
     "wall"),
    ("hb-long-2500", "harmonic balance, long-term set", rf"(?P<value>{N[1:-1]}) ms at H = 300", "ms", "wall"),
    ("hb-long-300", "harmonic balance, long-term set", rf"(?P<value>{N[1:-1]}) ms at H = 638", "ms", "wall"),
    ("floquet-long-300", "harmonic balance, long-term set", rf"\+ (?P<value>{N[1:-1]}) ms Floquet", "ms", "wall"),
    ("newmark-step", "Newmark step, Sherman", rf"^(?P<value>{N[1:-1]}) µs per step with set-up", "µs", "wall"),
    ("newmark-loop", "Newmark step, Sherman", rf"\((?P<value>{N[1:-1]}) µs the loop alone", "µs", "wall"),
    ("fig8", "Fig. 8 map, 7 torques", rf"^(?P<value>{N[1:-1]}) s with 1 worker", "s", "wall"),
    ("sweep-point", "one sweep point, CPU", rf"H = 31\): (?P<value>{N[1:-1]}) ms by LU", "ms", "cpu"),
    ("sweep-point-pair-ratio", "one sweep point, CPU", rf"(?P<value>{N[1:-1]})× the paper case per point", "×",
     "cpu"),
    ("cmd-nonlinear", "nonlinear sweep, 300 N m", rf"^(?P<value>{N[1:-1]}) s", "s", "wall"),
    ("tolerance-2", "tolerance study, 100 samples", rf"^(?P<value>{N[1:-1]}) s wall with 2 workers", "s", "wall"),
    ("tolerance-1", "tolerance study, 100 samples", rf"(?P<value>{N[1:-1]}) s with `--workers 1`", "s", "wall"),
    ("cmd-design", "microgeometry design", rf"^{N} s wall, (?P<value>{N[1:-1]}) s CPU with 2 workers", "s", "cpu"),
    ("cmd-study", "the whole paper in one report", rf"capped at 50 candidates, (?P<value>{N[1:-1]}) s CPU", "s",
     "cpu"),
]


def git_text(commit: str = COMMIT, path: str = SOURCE) -> str:
    """The file `path` at `commit` (raises CalledProcessError when the history does not hold it)."""
    return subprocess.run(["git", "show", f"{commit}:{path}"], cwd=ROOT, capture_output=True, text=True,
                          check=True).stdout


def table_rows(text: str) -> list[list[str]]:
    """The cells of every Markdown table row of `text` but header and rule rows."""
    rows = []
    for line in text.splitlines():
        if line.startswith("| ") and not line.startswith("|---"):
            rows.append([c.strip() for c in line.strip().strip("|").split(" | ")])
    return [r for r in rows if r[0] != "what"]


def extract(text: str) -> dict:
    """The baseline figures of `text` (docs/benchmarks.md of that day) by `SPECS`: each found exactly once."""
    rows = table_rows(text)
    page_load = re.search(r"1-minute load average ([\d.]+–[\d.]+)", text)
    figures = []
    for key, start, pattern, unit, clock in SPECS:
        hits = [r for r in rows if r[0].startswith(start)]
        if len(hits) != 1:
            raise ValueError(f"{key}: {len(hits)} rows start with {start!r}")
        what, measured = hits[0][0], hits[0][2]
        match = re.search(pattern, measured)
        if match is None:
            raise ValueError(f"{key}: {pattern!r} not in {measured!r}")
        found = {k: float(v) for k, v in match.groupdict().items() if v is not None}
        lo, hi = found.get("lo"), found.get("hi")
        value = found.get("value", (lo + hi) / 2 if lo is not None else None)
        loads = list(re.finditer(r"load ([\d.]+(?:–[\d.]+)?)", measured))
        load = min(loads, key=lambda m: abs(m.start() - match.start()), default=None)
        figures.append(dict(key=key, what=what, text=match.group(0), value=value, low=lo if lo is not None else value,
                            high=hi if hi is not None else value, unit=unit, clock=clock,
                            load=load.group(1) if load else page_load.group(1)))
    return dict(source=f"{SOURCE} at {COMMIT}", date="2026-12-20", figures=figures)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare the file with git history instead of writing")
    args = ap.parse_args(argv)
    data = extract(git_text())
    text = json.dumps(data, indent=1, ensure_ascii=False) + "\n"
    if args.check:
        same = OUT.read_text(encoding="utf-8") == text
        print(f"{OUT.relative_to(ROOT)}: {'current' if same else 'DIFFERS from git history'}")
        return 0 if same else 1
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text, encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)} ({len(data['figures'])} figures from {data['source']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
