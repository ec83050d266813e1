"""Microgeometry design timing as users run it (a script, not a test): ``python bench/bench_design.py``.

Rows, each with the machine load before and after:
  (a) evaluations per second: the design's evaluations (one shared grid and λ, only ε changes) against a plain
      loop of `run_ltca` over the same candidates' error sets, yuan2018 error-free flanks + the candidates'
      modifications, 5 torques, one mesh period; the ratio is the figure to compare between machines;
  (b) ``helixdyn design`` of a 3-variable problem (tip relief amount and length, crowning, both gears) over 5
      torques with 200 candidates, as a whole process, with 2 workers and with 1;
  (c) the same in robust mode, 20 draws per candidate (grade 6 profile and helix deviations), 2 workers.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from importlib import resources
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from helixdyn.case import load_case  # noqa: E402
from helixdyn.design.case_table import design_problem  # noqa: E402
from helixdyn.design.evaluation import Evaluator  # noqa: E402
from helixdyn.pipeline import run_ltca  # noqa: E402

DESIGN = """
[design]
errors = "none"
torques_Nm = [300, 800, 1500, 2000, 2500]
weights = [1, 2, 4, 2, 1]
max_face_load_factor = 1.25
candidates = 200

[design.both.tip_relief]
amount_um = [0, 40]
length_mm = [3, 15]

[design.both.crowning]
amount_um = [0, 20]
"""
ROBUST = "\n[design.robust]\ngrade = 6\ndraws = 20\n"


def load() -> str:
    return f"load {os.getloadavg()[0]:.2f}"


def case_file(folder: Path, robust: bool) -> Path:
    text = resources.files("helixdyn.cases").joinpath("yuan2018.toml").read_text(encoding="utf-8")
    head, _, tail = text.partition("\n[design]")  # the built-in case's own [design] table is replaced
    rest = tail[tail.index("\n# ---- Gear"):] if tail else ""
    path = folder / ("robust.toml" if robust else "nominal.toml")
    # robust: no limit on the face load factor (grade-6 helix slopes put its 90 % quantile near 1.9 whatever the
    # tip relief and crowning do; the limit would make the problem infeasible, which is not what is timed)
    design = DESIGN.replace("max_face_load_factor = 1.25\n", "") + ROBUST if robust else DESIGN
    path.write_text(head + rest + design, encoding="utf-8")
    return path


def per_evaluation(path: Path, count: int = 40) -> None:
    case = load_case(path)
    problem = design_problem(case)
    evaluator = Evaluator(problem)
    rng = np.random.default_rng(0)
    xs = problem.space.from_unit(rng.random((count, len(problem.space.variables))))
    before = load()
    evaluator.grid.built()
    t = time.perf_counter()
    for x in xs:
        evaluator.score(evaluator.evaluate(x))
    design = (time.perf_counter() - t) / count
    model = problem.ltca_model
    t = time.perf_counter()
    for x in xs:
        ds = run_ltca(case.pair, problem.errors(x), problem.torques, model)
        np.ptp(ds.lste.values, axis=1) @ np.asarray(problem.weights)
    plain = (time.perf_counter() - t) / count
    print(f"(a) per candidate, {problem.ltca_model.positions_per_mesh} positions x {len(problem.torques)} torques: "
          f"design {1 / design:.1f} candidates/s ({design * 1e3:.0f} ms), run_ltca loop {1 / plain:.1f} "
          f"candidates/s ({plain * 1e3:.0f} ms), ratio {plain / design:.2f} ({before}, after {load()})")


def command(path: Path, label: str, *extra) -> None:
    """The whole command: its wall time and the CPU time of it and its worker processes (which, unlike the wall
    time, does not grow with the other jobs on the machine)."""
    import resource
    before = load()
    out = Path(tempfile.mkdtemp(prefix="helixdyn-bench-design-"))
    script = shutil.which("helixdyn", path=str(Path(sys.executable).parent)) or "helixdyn"
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    p = subprocess.run([script, "design", str(path), "--out", str(out), *extra], capture_output=True, text=True,
                       cwd=ROOT)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - usage.ru_utime - usage.ru_stime
    line = next((x for x in p.stdout.splitlines() if "candidates in" in x), p.stderr.strip()[-300:])
    print(f"({label}) helixdyn design {path.name} {' '.join(extra)}: {wall:.1f} s wall, {cpu:.1f} s CPU, exit "
          f"{p.returncode} "
          f"({before}, after {load()})\n    {line}")
    shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    rows = sys.argv[1:] or ["a", "b", "c"]  # e.g. ``python bench/bench_design.py c``: the robust row only
    folder = Path(tempfile.mkdtemp(prefix="helixdyn-bench-cases-"))
    nominal, robust = case_file(folder, False), case_file(folder, True)
    if "a" in rows:
        per_evaluation(nominal)
    if "b" in rows:
        command(nominal, "b", "--workers", "2")
        command(nominal, "b", "--workers", "1")
    if "c" in rows:
        command(robust, "c", "--workers", "2")
    shutil.rmtree(folder, ignore_errors=True)
