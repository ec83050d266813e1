"""What makes the LTCA fast must not change its answers: parallel workers, per-phase reuse of λ, warm starts,
thread control, the cycle choice and the cost estimate (issues #13 and #11).

Timing goals live in bench/bench_ltca.py; these tests check properties that could fail.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from helixdyn.case import load_case, parse_case
from helixdyn.contact import positions as position_problems
from helixdyn.contact.compliance import make_compliance, pair_flexibility
from helixdyn.contact.grid import contact_grid, positions
from helixdyn.contact.ltca import estimate_ltca
from helixdyn.contact.model import LtcaModel, cycle_mesh_periods, parse_cycle
from helixdyn.contact.positions import PositionBuilder
from helixdyn.errors import InputError
from helixdyn.gear.deviations import separation
from helixdyn.pipeline import run_ltca
from helixdyn.threads import single_blas_thread

HUNTING = Path(__file__).resolve().parents[1] / "data" / "hunting_23_57.toml"
OUTPUTS = ("lste", "mesh_stiffness", "lcme", "point_load", "complementarity_residual")


@pytest.fixture(scope="module")
def hunting():
    """z 23/57 with random pitch errors on both gears (tests/data/hunting_23_57.toml), coarse: 16 positions per
    mesh and 16 points per line."""
    return load_case(HUNTING).with_settings(positions_per_mesh=16, points_per_line=16)


def test_parallel_run_equals_serial_run(hunting, monkeypatch):
    """Forked workers solve contiguous warm-start chains of fixed length: bit-identical to one process."""
    monkeypatch.setattr(position_problems, "WARM_CHAIN", 16)  # 5 chains over 80 positions
    monkeypatch.setenv("HELIXDYN_WORKERS", "1")
    serial = run_ltca(hunting, cycle=5)
    monkeypatch.setenv("HELIXDYN_WORKERS", "2")
    progress = []
    parallel = run_ltca(hunting, cycle=5, progress=lambda done, total: progress.append((done, total)))
    for var in OUTPUTS:
        np.testing.assert_array_equal(parallel[var].values, serial[var].values, err_msg=var)
    assert progress[-1] == (80, 80) and all(b[0] >= a[0] for a, b in zip(progress, progress[1:]))


def test_workers_setting_is_validated(monkeypatch):
    monkeypatch.setenv("HELIXDYN_WORKERS", "two")
    with pytest.raises(InputError, match="HELIXDYN_WORKERS"):
        position_problems.ltca_workers(10**6)
    monkeypatch.delenv("HELIXDYN_WORKERS")
    assert position_problems.ltca_workers(position_problems.PARALLEL_MIN_SOLVES - 1) == 1


def test_phase_reuse_gives_the_fresh_flexibility(hunting):
    """With identical teeth (analytic compliance) λ and the local law repeat every mesh period: the reused ones
    equal those built at the position itself to round-off."""
    pair, s = hunting.pair, hunting.ltca.model
    grid = contact_grid(pair, positions(pair, s.positions_per_mesh, 4), s.points_per_line)
    eps = separation(pair, grid, hunting.errors("iso6"))
    comp = make_compliance(pair, "analytic")
    reuse = PositionBuilder(pair, grid, eps, comp, "palmgren", s.positions_per_mesh)
    fresh = PositionBuilder(pair, grid, eps, comp, "palmgren")
    reused = 0
    for p in range(s.positions_per_mesh, grid.pinion_angle.size):
        a, b = reuse.model(p), fresh.model(p)
        reused += a.flexibility is reuse.model(p % s.positions_per_mesh).flexibility
        np.testing.assert_array_equal(a.line, b.line)
        np.testing.assert_array_equal(a.separation, b.separation)  # ε is always the position's own
        np.testing.assert_allclose(a.flexibility, b.flexibility, rtol=1e-12, atol=0)
        np.testing.assert_allclose(a.local.approach(np.full(a.ids.size, 50.0)),
                                   b.local.approach(np.full(b.ids.size, 50.0)), rtol=1e-12)
    assert reused > 0.9 * (grid.pinion_angle.size - s.positions_per_mesh)


def test_analytic_flexibility_is_symmetric_and_block_diagonal(case):
    """Same-tooth blocks built without masking equal the masked full evaluation; λ is exactly symmetric (the teeth
    on a rigid body: block diagonal; with the gear body the teeth interact, test_compliance.py)."""
    pair = case.pair
    grid = contact_grid(pair, np.array([0.37 * pair.mesh_angle]), 30)
    j, k = np.nonzero(grid.active[0])
    pin, whl = make_compliance(pair, "analytic", body=False)
    t1, t2 = grid.pinion_tooth[0, j], grid.wheel_tooth[0, j]
    r1, r2, y = grid.pinion_roll[0, j, k], grid.wheel_roll[0, j, k], grid.face[k]
    lam = pair_flexibility(pin, whl, t1, t2, r1, r2, y)
    full = (pin.influence(t1[:, None] - t1[None, :], r1[:, None], y[:, None], r1[None, :], y[None, :])
            + whl.influence(t2[:, None] - t2[None, :], r2[:, None], y[:, None], r2[None, :], y[None, :]))
    np.testing.assert_array_equal(lam, lam.T)
    np.testing.assert_allclose(lam, full, rtol=1e-14, atol=0)
    assert np.all(lam[j[:, None] != j[None, :]] == 0) and len(set(j)) > 1


def test_warm_start_saves_iterations_without_changing_results(case, monkeypatch):
    """The warm start along the contact lines gives the same answer as a cold start at every position
    (WARM_CHAIN = 1) to the solver tolerance, with and without the gear body, and needs fewer Newton iterations on
    the rigid-body model (3.08 against 3.39 here; with the gear body both need 3.2: the cold water-filling guess,
    springs 1/row sum of λ, is as good there)."""
    settings = {"errors": "long", "torques": (100, 400, 2500), "cycle": 2}
    elastic = run_ltca(case, **settings)
    monkeypatch.setattr(position_problems, "WARM_CHAIN", 1)
    elastic_cold = run_ltca(case, **settings)
    monkeypatch.setattr(position_problems, "WARM_CHAIN", 64)
    for var in ("lste", "mesh_stiffness", "lcme"):  # e_m = ξ − P/k_m: to the tolerance of ξ where it is 0
        np.testing.assert_allclose(elastic[var].values, elastic_cold[var].values, rtol=1e-9, err_msg=var,
                                   atol=1e-9 * float(np.abs(elastic.lste).max()) if var == "lcme" else 0)
    settings["gear_body"] = "rigid"
    warm = run_ltca(case, **settings)
    monkeypatch.setattr(position_problems, "WARM_CHAIN", 1)
    cold = run_ltca(case, **settings)
    assert warm.solver_iterations.mean() < 0.95 * cold.solver_iterations.mean()
    for var in ("lste", "mesh_stiffness", "lcme"):
        np.testing.assert_allclose(warm[var].values, cold[var].values, rtol=1e-9, err_msg=var,
                                   atol=1e-9 * float(np.abs(cold.lste).max()) if var == "lcme" else 0)
    scale = float(np.abs(cold.point_load).max())
    np.testing.assert_allclose(warm.point_load.values, cold.point_load.values, rtol=0, atol=1e-9 * scale)


def test_blas_threads_limited_inside_and_restored_after(case):
    threadpoolctl = pytest.importorskip("threadpoolctl")

    def counts():
        return [lib["num_threads"] for lib in threadpoolctl.threadpool_info() if lib["user_api"] == "blas"]

    before = counts()
    with single_blas_thread():
        assert counts() and all(n == 1 for n in counts())
    run_ltca(case, torques=(500,), positions_per_mesh=8, points_per_line=12, cycle="mesh")
    assert counts() == before


@pytest.mark.parametrize("value, expected", [("auto", "auto"), ("Mesh", "mesh"), ("hunting", "hunting"),
                                             ("3", 3), (7, 7)])
def test_cycle_choices(value, expected):
    assert parse_cycle(value) == expected


@pytest.mark.parametrize("value", ["0", "-2", "1.5", "huntin", 0, True, None])
def test_bad_cycle_is_rejected_naming_the_field(value):
    """The model names its attribute; a case file names its key."""
    with pytest.raises(InputError, match=r"^cycle: must be auto, mesh, hunting or a number of mesh periods"):
        LtcaModel(cycle=value)
    raw = {"pinion": {"teeth": 20, "hand": "right"}, "wheel": {"teeth": 20, "hand": "left"},
           "pair": {"normal_module_mm": 10, "normal_pressure_angle_deg": 20, "helix_angle_deg": 25,
                    "face_width_mm": 60},
           "ltca": {"cycle": str(value)}}
    if isinstance(value, str):
        with pytest.raises(InputError, match=r"^ltca\.cycle: must be auto, mesh, hunting or a number"):
            parse_case(raw)


def test_cycle_number_sets_the_span(hunting):
    assert cycle_mesh_periods(hunting.pair, hunting.errors("iso6"), "auto") == 23 * 57
    ds = run_ltca(hunting, torques=(500,), cycle=3)
    assert ds.sizes["pinion_angle"] == 3 * 16 and ds.attrs["mesh_periods"] == 3


def test_estimate_counts_the_hunting_cycle(hunting):
    est = estimate_ltca(hunting)
    assert est["mesh_periods"] == 1311 and est["positions"] == 1311 * 16 and est["torques"] == 3
    assert est["solves"] == 3 * 1311 * 16 and est["seconds"] > 0


def test_cli_prints_the_estimate_first_when_not_a_terminal(tmp_path):
    """`helixdyn ltca` says what it will solve and how long it should take before it starts, also when its
    output goes to a pipe (here: the real console entry point)."""
    proc = subprocess.run([sys.executable, "-m", "helixdyn.cli", "ltca", str(HUNTING), "--cycle", "2",
                           "--positions", "8", "--points", "12", "--no-figures", "--out", str(tmp_path / "o")],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    size, first, second = proc.stdout.splitlines()[:3]  # the file's size, the run's budget (helixdyn.budget),
    assert size.startswith("ltca.nc: ~")  # then the sampled estimate
    assert first.startswith("estimate: ~") and "LTCA: 16 positions (2 mesh periods) x 3 torques" in first
    assert second.startswith("LTCA: 16 positions (2 mesh periods) x 3 torques = 48 contact solves, expected ~")
    proc = subprocess.run([sys.executable, "-m", "helixdyn.cli", "ltca", "--cycle", "hunted"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "--cycle" in proc.stderr and "Traceback" not in proc.stderr


def test_case_file_cycle_number_and_bad_value(tmp_path):
    text = HUNTING.read_text()
    good, bad = tmp_path / "four.toml", tmp_path / "bad.toml"
    good.write_text(text.replace('cycle = "auto"', 'cycle = "4"'))
    bad.write_text(text.replace('cycle = "auto"', 'cycle = "hunt"'))
    assert load_case(good).ltca.model.cycle == 4
    with pytest.raises(InputError, match=r"ltca\.cycle.*got 'hunt'"):
        load_case(bad)


def test_point_with_negative_trial_load_does_not_creep(case):
    """Regression: short-term errors, 64 positions x 80 points, position 28 at 100 N m. A point left active with a
    negative trial load used the steep slope of u near F = 0+ (instead of u's zero slope for F < 0) and crept to
    zero by ~1 % a step: no convergence in 100 iterations, cold or warm. It must take a handful."""
    from helixdyn.contact.ltca import mesh_force
    from helixdyn.contact.solver import check_complementarity, solve_contact

    pair = case.pair
    theta = positions(pair, 64, 2)[28:29]
    grid = contact_grid(pair, theta, 80)
    eps = separation(pair, grid, case.errors("short"))
    pm = PositionBuilder(pair, grid, eps, make_compliance(pair, "analytic"), "palmgren").model(0)
    force = mesh_force(pair, 100.0)
    sol = solve_contact(pm.flexibility, pm.separation, pm.local, force, blocks=pm.line)
    assert sol.iterations <= 12
    assert check_complementarity(sol, force)["ok"]


def test_failure_in_a_worker_process_is_raised_with_its_position(hunting, monkeypatch):
    """A contact problem that fails in a forked worker must fail the run loudly (position named), not hang or
    return partial results."""
    from helixdyn.errors import ConvergenceError

    monkeypatch.setattr(position_problems, "WARM_CHAIN", 16)
    monkeypatch.setenv("HELIXDYN_WORKERS", "2")
    real = position_problems.solve_contact
    calls = {"n": 0}

    def failing(flexibility, separation, *args, **kwargs):
        calls["n"] += 1
        # 5 chains of 16 positions: this process solves 2 (96 calls), the forked worker 3 (144 calls, its own
        # counter starts at the fork's 0): only the worker gets this far
        if calls["n"] > 100:
            raise ConvergenceError("injected failure")
        return real(flexibility, separation, *args, **kwargs)

    monkeypatch.setattr(position_problems, "solve_contact", failing)
    with pytest.raises(ConvergenceError, match=r"position \d+ .*injected failure"):
        run_ltca(hunting, cycle=5)
