"""Cross-check of the textbook spur rotor's natural frequencies against ROSS (a script, not a test).

ROSS (``ross-rotordynamics``, import ``ross``) is an independent open-source rotordynamics code. It is used
here only as a library, from its own virtual environment so that it does not touch the project's:

    python3 -m venv /tmp/rossenv
    /tmp/rossenv/bin/pip install ross-rotordynamics "plotly<6" numpy scipy xarray h5netcdf h5py matplotlib
    PYTHONPATH=src /tmp/rossenv/bin/python bench/crosscheck_ross.py            # from the repo root

(ROSS 2.3.0 imports a plotly template key that plotly 6 removed, hence ``plotly<6``.)

The same model as ``src/helixdyn/cases/textbook_spur_rotor.toml`` (docs/system.md, "Textbook spur rotor pair")
is built in ROSS:

- shafts: ``ShaftElement`` Ø50 solid, 20 elements of 20 mm per shaft, ``shear_effects=True`` with
  ``shear_method_calc="cowper"`` (κ = 6(1+ν)/(7+6ν) for a solid section, the same as helixdyn),
  ``rotary_inertia=True``; material E 206 GPa, ν 0.3 (G = E/2(1+ν)), ρ 7850 kg/m³;
- bearings: ``BearingElement(kxx=kyy=1e8, cxx=0)`` at nodes 2 and 18 (z = 40, 360 mm), nothing else;
- gears: ``GearElement`` at node 10 (z = 200 mm) with the case's m, I_d, I_p, pitch diameter 100 / 200 mm and
  pressure angle 20° (base radius r_p cos 20°, as helixdyn's r_b);
- mesh: ``MultiRotor(pinion_rotor, wheel_rotor, coupled_nodes=(10, 10), gear_mesh_stiffness=4e8,
  orientation_angle=0)``: its coupling matrix is k v vᵀ with v = (sin α, cos α, 0, 0, 0, r_b1) on the pinion
  node and (−sin α, −cos α, 0, 0, 0, −r_b2) on the wheel node — the helixdyn mesh vector V with the wheel's θz
  counted in the opposite sense (checked below at matrix level; the sign does not change any eigenvalue).

Compared, undamped at zero speed, rigid-body modes (|f| < 1 Hz) removed:
1. the coupled case (ROSS matrices solved with scipy ``eigh``, and ROSS's own ``run_modal``);
2. the uncoupled shafts: helixdyn with mesh stiffness 0 against each ROSS rotor alone (no MultiRotor);
3. option mapping: Euler–Bernoulli (shear off) and no rotary inertia, coupled;
4. element count: 10 elements of 40 mm per shaft, coupled;
5. the assembled M and K of the coupled case, entry by entry, after the wheel-θz sign flip;
6. a time response (``--time``): the same constant mesh stiffness (4e8 N/m, no damping) and a harmonic force
   F0 sin ωt in y at the pinion node, from rest, integrated by helixdyn's ``integrate_newmark`` (average
   acceleration, one factorisation + Sherman–Morrison; here the mesh stiffness is constant) and by ROSS's
   ``run_time_response(speed, F, t, method="newmark")`` (γ = 1/2, β = 1/4, K_eff re-solved each step) with the
   same Δt, at the same speed (gyroscopic terms of both shafts, the wheel at −z1/z2 of the pinion speed):
   the displacement histories and the time per step of each.
"""
from __future__ import annotations

import argparse
import copy
import io
import warnings
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import replace

import numpy as np
import scipy.linalg as sla

from helixdyn.case import load_case
from helixdyn.pipeline import system_model
from helixdyn.system import solve_modes
from helixdyn.system.case_section import system_table

with warnings.catch_warnings(), redirect_stdout(io.StringIO()), redirect_stderr(io.StringIO()):
    warnings.simplefilter("ignore")
    import ross as rs  # noqa: E402  (CoolProp prints a REFPROP notice on import)

CASE = "textbook_spur_rotor"
N_COMPARE = 12
RIGID_HZ = 1.0

# the case's values, SI (src/helixdyn/cases/textbook_spur_rotor.toml)
E, NU, RHO = 206e9, 0.3, 7850.0
SHAFT_L, SHAFT_D = 0.400, 0.050
BEARING_Z = (0.040, 0.360)
GEAR_Z = 0.200
PINION = dict(m=1.85, Id=1.69e-3, Ip=2.89e-3, n_teeth=25, pitch_diameter=0.100)
WHEEL = dict(m=9.25, Id=2.58e-2, Ip=4.91e-2, n_teeth=50, pitch_diameter=0.200)
ALPHA = np.deg2rad(20.0)
K_BEARING, K_MESH = 1e8, 4e8


# ---- helixdyn ---------------------------------------------------------------------------------------------
def helixdyn_model(element_mm=20.0, shear=True, rotary_inertia=True, mesh_stiffness=None):
    case = load_case(CASE)
    raw = copy.deepcopy(system_table(case))
    raw["max_element_length_mm"] = element_mm
    for s in raw["shafts"].values():
        s["shear"], s["rotary_inertia"] = shear, rotary_inertia
    model = system_model(replace(case, raw=dict(case.raw, system=raw)))
    if mesh_stiffness is not None:  # the case parser wants k > 0; 0 uncouples the shafts
        model.mesh.element.stiffness = float(mesh_stiffness)
    return model


def helixdyn_freqs(n=N_COMPARE, **kw):
    res = solve_modes(helixdyn_model(**kw), n)
    return np.asarray(res.frequencies), res.rigid_modes_removed


# ---- ROSS -------------------------------------------------------------------------------------------------
def ross_material():
    return rs.Material(name="crosscheck_steel", rho=RHO, E=E, Poisson=NU)


def ross_rotor(gear, n_el=20, shear=True, rotary_inertia=True):
    mat = ross_material()
    L = SHAFT_L / n_el
    shaft = [rs.ShaftElement(L=L, idl=0.0, odl=SHAFT_D, material=mat, shear_effects=shear,
                             rotary_inertia=rotary_inertia, gyroscopic=True, shear_method_calc="cowper")
             for _ in range(n_el)]
    node = lambda z: int(round(z / L))  # noqa: E731
    g = rs.GearElement(n=node(GEAR_Z), pr_angle=ALPHA, **gear)
    bearings = [rs.BearingElement(n=node(z), kxx=K_BEARING, kyy=K_BEARING, cxx=0.0) for z in BEARING_Z]
    return rs.Rotor(shaft, [g], bearings), node(GEAR_Z)


def ross_multirotor(n_el=20, shear=True, rotary_inertia=True, mesh_stiffness=K_MESH):
    r1, g1 = ross_rotor(PINION, n_el, shear, rotary_inertia)
    r2, g2 = ross_rotor(WHEEL, n_el, shear, rotary_inertia)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return rs.MultiRotor(r1, r2, coupled_nodes=(g1, g2), gear_mesh_stiffness=mesh_stiffness,
                             orientation_angle=0.0)


def eig_freqs(K, M):
    """Undamped natural frequencies [Hz] of (K, M), rigid-body modes (|f| < RIGID_HZ) dropped."""
    w = sla.eigh(K, M, eigvals_only=True)
    f = np.sign(w) * np.sqrt(np.abs(w)) / (2.0 * np.pi)
    rigid = np.abs(f) < RIGID_HZ
    return f[~rigid], int(rigid.sum())


def ross_freqs(rotor):
    return eig_freqs(rotor.K(0), rotor.M(0))


def ross_run_modal(rotor, n=N_COMPARE):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        modal = rotor.run_modal(speed=0, num_modes=2 * (n + 4))
    f = np.sort(np.asarray(modal.wn)) / (2.0 * np.pi)
    return f[f > RIGID_HZ][:n]


# ---- time response -------------------------------------------------------------------------------------
def time_response_check(speed=100.0, force=100.0, frequency=420.0, step=1e-5, steps=3000):
    """Same Newmark response from rest to F0 sin(2π f t) in y at the pinion node in both codes.

    Returns the comparison figures (max difference relative to the largest response, per probe; time per
    step of each code). ``speed`` [rad/s] pinion; ROSS gets the same speed and its MultiRotor spins the wheel
    rotor at the gear ratio.
    """
    import time

    from helixdyn.dynamics.equations import DynamicSystem
    from helixdyn.dynamics.newmark import integrate_newmark
    from helixdyn.dynamics.series import MeshSeries
    from helixdyn.system.modal import damping_matrix

    model = helixdyn_model()
    z1 = PINION["n_teeth"]
    period_angle = 2 * np.pi / z1
    steps_per_period = int(round(period_angle / speed / step))
    h = period_angle / speed / steps_per_period  # exactly the step both codes use
    series = MeshSeries.from_harmonics(period_angle, [K_MESH], [0.0])
    system = DynamicSystem.build(model, series, speed * 60 / (2 * np.pi),
                                 damping=damping_matrix(model, structural="none"))
    dof = model.dof("pinion", "y")
    w = 2 * np.pi * frequency
    vec = np.zeros(model.n_dof)
    vec[dof] = force
    t0 = time.perf_counter()
    r = integrate_newmark(system, steps_per_period=steps_per_period, start="rest", duration=steps * h,
                          force=(vec, lambda t: np.sin(w * t)))
    t_h = time.perf_counter() - t0
    q_h = r.displacement  # (steps+1, n_dof)
    # ROSS: same t grid, force in its DOF order (same order; the wheel θz sign is flipped, force is on y)
    mr = ross_multirotor()
    t = np.arange(steps + 1) * h
    F = np.zeros((t.size, mr.ndof))
    F[:, dof] = force * np.sin(w * t)
    with warnings.catch_warnings(), redirect_stdout(io.StringIO()):
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        res = mr.run_time_response(speed, F, t, method="newmark")
        t_r = time.perf_counter() - t0
    q_r = np.asarray(res.yout)
    sign = np.ones(model.n_dof)
    sign[6 * model.shafts[1].node_indices + 5] = -1.0
    q_r = q_r * sign
    # helixdyn reports displacements with the mean rigid motion removed: compare motions that strain the
    # structure and do not see the rigid rotation/axial drift: x, y of every node, and the mesh deflection
    lateral = np.concatenate([6 * np.arange(len(model.nodes)) + 0, 6 * np.arange(len(model.nodes)) + 1])
    probes = {"pinion y": dof, "wheel y": model.dof("wheel", "y"), "bearing1 x": model.dof("bearing1", "x"),
              "bearing4 y": model.dof("bearing4", "y")}
    out = {}
    for name, i in probes.items():
        out[name] = float(np.max(np.abs(q_h[:, i] - q_r[:, i])) / np.max(np.abs(q_r[:, i])))
    out["all x, y (max over DOFs)"] = float(np.max(np.abs(q_h[:, lateral] - q_r[:, lateral]))
                                          / np.max(np.abs(q_r[:, lateral])))
    V = model.mesh_vector()
    out["mesh deflection"] = float(np.max(np.abs(q_h @ V - q_r @ V)) / np.max(np.abs(q_r @ V)))
    # how much the gyroscopic terms change the response (so that the agreement above tests them)
    system.C = (system.C - system.speed * system.G).tocsr()
    r0 = integrate_newmark(system, steps_per_period=steps_per_period, start="rest", duration=steps * h,
                           force=(vec, lambda t: np.sin(w * t)))
    out["(gyroscopic effect, helixdyn with/without Ω G)"] = float(
        np.max(np.abs(r0.displacement[:, lateral] - q_h[:, lateral])) / np.max(np.abs(q_h[:, lateral])))
    timing = {"helixdyn us/step": 1e6 * t_h / steps, "ROSS us/step": 1e6 * t_r / steps,
              "ratio": t_r / t_h, "steps": steps, "dt": h, "speed": speed,
              "helixdyn loop us/step": r.convergence["step_time_us"]}
    return out, timing


# ---- output -----------------------------------------------------------------------------------------------
def table(title, f_h, f_r, n=N_COMPARE, extra=None, markdown=False):
    n = min(n, len(f_h), len(f_r))
    d = 100.0 * (f_r[:n] - f_h[:n]) / f_h[:n]
    print(f"\n{title}")
    if markdown:
        head = ("| mode | helixdyn [Hz] | ROSS [Hz] | difference [%] |"
                + (" ROSS run_modal [Hz] |" if extra is not None else ""))
        print(head)
        print("|" + "---|" * (head.count("|") - 1))
        for i in range(n):
            row = f"| {i + 1} | {f_h[i]:.2f} | {f_r[i]:.2f} | {d[i]:+.4f} |"
            if extra is not None:
                row += f" {extra[i]:.2f} |"
            print(row)
    else:
        print(f"{'mode':>4} {'helixdyn [Hz]':>14} {'ROSS [Hz]':>11} {'diff [%]':>10}"
              + ("  ROSS run_modal [Hz]" if extra is not None else ""))
        for i in range(n):
            print(f"{i + 1:>4} {f_h[i]:>14.3f} {f_r[i]:>11.3f} {d[i]:>+10.4f}"
                  + (f"  {extra[i]:>12.3f}" if extra is not None else ""))
    print(f"max |difference| {np.max(np.abs(d)):.2e} %")
    return float(np.max(np.abs(d)))


def matrix_check():
    """Entry-by-entry comparison of M and K, wheel θz flipped (ROSS counts it the other way in the mesh)."""
    model = helixdyn_model()
    mats = model.assemble()
    Mh, Kh = mats.M.toarray(), mats.K.toarray()
    mr = ross_multirotor()
    Mr, Kr = mr.M(0), mr.K(0)
    if Mr.shape != Mh.shape:
        raise SystemExit(f"DOF counts differ: helixdyn {Mh.shape}, ROSS {Mr.shape}")
    sign = np.ones(Mh.shape[0])
    wheel_nodes = model.shafts[1].node_indices
    sign[6 * wheel_nodes + 5] = -1.0
    D = np.diag(sign)
    out = {}
    for name, A, B in (("M", Mh, D @ Mr @ D), ("K", Kh, D @ Kr @ D), ("K unflipped", Kh, Kr)):
        out[name] = np.max(np.abs(A - B)) / np.max(np.abs(A))
    # the mesh part alone
    Km_h = Kh - mats.K_structure.toarray()
    Km_r = Kr - mr._join_matrices(mr.rotors["driving"].K(0), mr.rotors["driven"].K(0))
    out["mesh K"] = np.max(np.abs(Km_h - D @ Km_r @ D)) / np.max(np.abs(Km_h))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--markdown", action="store_true", help="print the tables as markdown")
    ap.add_argument("-n", type=int, default=N_COMPARE, help="modes to compare")
    ap.add_argument("--time", action="store_true", help="also compare a Newmark time response (section 6)")
    ap.add_argument("--time-only", action="store_true", help="only the time-response comparison")
    args = ap.parse_args(argv)
    n, md = args.n, args.markdown
    print(f"ROSS {rs.__version__}; helixdyn case {CASE}")

    worst, time_diff = {}, {}
    if args.time or args.time_only:
        for speed in (100.0, 300.0):
            diff, timing = time_response_check(speed=speed)
            print(f"\n6. Newmark time response from rest, F0 = 100 N sin(2π 420 Hz t) in y at the pinion, "
                  f"dt = {timing['dt']:.4g} s, {timing['steps']} steps, pinion speed {speed:g} rad/s")
            for k, v in diff.items():
                print(f"   max |helixdyn - ROSS| / max |ROSS|, {k:26s} {v:.2e}" if not k.startswith("(")
                      else f"   {k}: {v:.2e}")
            print(f"   time per step (whole call / steps): helixdyn {timing['helixdyn us/step']:.1f} us "
                  f"(loop alone {timing['helixdyn loop us/step']:.1f} us), ROSS {timing['ROSS us/step']:.1f} us "
                  f"(ROSS / helixdyn = {timing['ratio']:.1f})")
            time_diff[f"{speed:g} rad/s"] = max(v for k, v in diff.items() if not k.startswith("("))
        if args.time_only:
            return time_diff
    # 1. coupled
    f_h, r_h = helixdyn_freqs(n)
    mr = ross_multirotor()
    f_r, r_r = ross_freqs(mr)
    f_rm = ross_run_modal(mr, n)
    print(f"rigid-body modes: helixdyn filtered {r_h}, ROSS (eigh of its M, K) {r_r} below {RIGID_HZ} Hz")
    worst["coupled"] = table("1. coupled case, 20 x 20 mm Timoshenko elements per shaft, k_mesh = 4e8 N/m",
                             f_h, f_r, n, extra=f_rm, markdown=md)

    # 2. uncoupled: helixdyn k_mesh = 0 vs the two ROSS rotors alone
    f_h0, r_h0 = helixdyn_freqs(n, mesh_stiffness=0.0)
    p = ross_freqs(ross_rotor(PINION)[0])
    w = ross_freqs(ross_rotor(WHEEL)[0])
    f_r0 = np.sort(np.concatenate([p[0], w[0]]))
    print(f"\nrigid-body modes: helixdyn filtered {r_h0}, ROSS single rotors {p[1]} + {w[1]}")
    worst["uncoupled"] = table("2. uncoupled: helixdyn with k_mesh = 0 vs ROSS pinion rotor and wheel rotor alone",
                               f_h0, f_r0, n, markdown=md)

    # 3. option mapping
    worst["euler-bernoulli"] = table("3a. coupled, Euler-Bernoulli (shear off, rotary inertia on)",
                                     helixdyn_freqs(n, shear=False)[0],
                                     ross_freqs(ross_multirotor(shear=False))[0], n, markdown=md)
    worst["no rotary inertia"] = table("3b. coupled, Timoshenko shear, no rotary inertia",
                                       helixdyn_freqs(n, rotary_inertia=False)[0],
                                       ross_freqs(ross_multirotor(rotary_inertia=False))[0], n, markdown=md)

    # 4. element count
    worst["10 elements"] = table("4. coupled, 10 x 40 mm elements per shaft",
                                 helixdyn_freqs(n, element_mm=40.0)[0],
                                 ross_freqs(ross_multirotor(n_el=10))[0], n, markdown=md)

    # 5. matrices
    mc = matrix_check()
    print("\n5. assembled matrices, max |helixdyn - ROSS| / max |helixdyn| (wheel θz sign flipped in ROSS):")
    for k, v in mc.items():
        print(f"   {k:12s} {v:.2e}")

    print("\nsummary, max |frequency difference| [%]:")
    for k, v in worst.items():
        print(f"   {k:18s} {v:.2e}")
    for k, v in time_diff.items():
        print(f"   time response at {k}: max |Δq| / max |q| {v:.2e} (relative, not %)")
    return worst


if __name__ == "__main__":
    main()
