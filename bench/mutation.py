"""Mutation check of the physics kernels (a script, not a test): does the default test suite catch a wrong number?

Each mutation below changes one line of a kernel (a wrong exponent, factor, sign, unit or index), runs the test
files that should catch it (``pytest -x``, default selection, no cache), and restores the file. A mutation the
tests pass is a *survivor*: a slip the suite would let through. Run from the repository root:

    python bench/mutation.py                 # all mutations
    python bench/mutation.py --only 3 7      # some of them (numbers as listed by --list)
    python bench/mutation.py --list

It prints one line per mutation (caught / SURVIVED, seconds) and the survival rate, and exits 1 if any survived.
An equivalent mutation (one that cannot change any result) does not belong in the list: "dynamic factor max W /
mean W instead of max W / P" was one (the mean mesh force of a periodic state is the static force P).
The file is restored in a ``finally`` even when the run is interrupted; the tree is checked clean first.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "helixdyn"


@dataclass(frozen=True)
class Mutation:
    """One line changed in a kernel, and the tests that should catch it."""

    what: str
    path: str  # relative to src/helixdyn
    old: str
    new: str
    tests: tuple


MUTATIONS = [
    # rolling bearings (Lim & Singh; Palmgren, Stribeck)
    Mutation("roller exponent 10/9 -> 9/10", "system/bearing.py", '"roller": 10.0 / 9.0', '"roller": 9.0 / 10.0',
             ("tests/system/test_bearing_reference.py", "tests/system/test_bearing.py")),
    Mutation("ball exponent 3/2 -> 4/3", "system/bearing.py", '{"ball": 1.5,', '{"ball": 4.0 / 3.0,',
             ("tests/system/test_bearing_reference.py", "tests/system/test_bearing.py")),
    Mutation("radial clearance opens the other way", "system/bearing.py",
             "y * np.sin(psi) - self.radial_clearance", "y * np.sin(psi) + self.radial_clearance",
             ("tests/system/test_bearing.py", "tests/system/test_bearing_reference.py")),
    # the [system] table
    Mutation("wheel shaft's gyroscopic sign", "system/case_section.py",
             "sw_name: -float(rotation) * ratio}", "sw_name: float(rotation) * ratio}",
             ("tests/system/test_gyroscopic_whirl.py",)),
    Mutation("axial and tilt bearing entries swapped", "system/case_section.py",
             '[b["radial_stiffness_N_per_m"]] * 2 + [b["axial_stiffness_N_per_m"]]\n'
             '                     + [b["tilt_stiffness_Nm_per_rad"]] * 2',
             '[b["radial_stiffness_N_per_m"]] * 2 + [b["tilt_stiffness_Nm_per_rad"]]\n'
             '                     + [b["axial_stiffness_N_per_m"]] * 2',
             ("tests/system/test_bearing_directions.py",)),
    # shaft elements and discs
    Mutation("Cowper shear coefficient 6(1+ν) -> 5(1+ν)", "system/elements.py",
             "return 6.0 * (1.0 + nu) * m2 /", "return 5.0 * (1.0 + nu) * m2 /",
             ("tests/system/test_beam_frequencies.py", "tests/system/test_elements.py")),
    Mutation("disc gyroscopic coupling sign", "system/elements.py",
             "g[3, 4], g[4, 3] = self.polar_inertia, -self.polar_inertia",
             "g[3, 4], g[4, 3] = -self.polar_inertia, self.polar_inertia",
             ("tests/system/test_gyroscopic_whirl.py", "tests/system/test_elements.py")),
    Mutation("mesh damping 2ζ√(k m) -> ζ√(k m)", "system/elements.py",
             "return 2.0 * damping_ratio * np.sqrt(stiffness * me)", "return damping_ratio * np.sqrt(stiffness * me)",
             ("tests/system/test_mesh.py", "tests/system/test_elements.py")),
    Mutation("modal crossing speed 60 f / (h z1) -> 30 f / (h z1)", "system/modal.py",
             "return 60.0 * np.asarray(frequency, float) / (harmonic * pinion_teeth)",
             "return 30.0 * np.asarray(frequency, float) / (harmonic * pinion_teeth)",
             ("tests/system/test_modal.py",)),
    # ISO 6336-1 method B
    Mutation("ISO normal stiffness ÷cos²β_b -> ÷cos β_b", "gear/iso6336.py",
             "normal_N_per_m=transverse / math.cos(pair.base_helix_angle) ** 2)",
             "normal_N_per_m=transverse / math.cos(pair.base_helix_angle))",
             ("tests/unit/test_iso6336.py",)),
    Mutation("ISO C_B 0.5 -> 0.4", "gear/iso6336.py", "return (1.0 + 0.5 * (1.2 - dedendum_coefficient))",
             "return (1.0 + 0.4 * (1.2 - dedendum_coefficient))", ("tests/unit/test_iso6336.py",)),
    Mutation("ISO c_γα 0.75 ε_α -> 0.7 ε_α", "gear/iso6336.py", "c_single * (0.75 * eps_alpha + 0.25)",
             "c_single * (0.7 * eps_alpha + 0.25)", ("tests/unit/test_iso6336.py",)),
    Mutation("ISO c' without cos β", "gear/iso6336.py",
             "c_single = c_th * c_m * c_r * c_b * math.cos(math.radians(beta))", "c_single = c_th * c_m * c_r * c_b",
             ("tests/unit/test_iso6336.py",)),
    # gear geometry
    Mutation("base radius with the normal pressure angle", "gear/geometry.py",
             "return self.reference_radius(gear) * math.cos(self.transverse_pressure_angle)",
             "return self.reference_radius(gear) * math.cos(self.normal_pressure_angle)",
             ("tests/unit/test_geometry.py",)),
    # slice compliance (Timoshenko energy) and the foundation
    Mutation("slice shear coefficient 1.2 -> 1.0", "contact/compliance.py",
             "shear = np.sum(1.2 * ca**2 / (g_mod * area) * jac, axis=1)",
             "shear = np.sum(1.0 * ca**2 / (g_mod * area) * jac, axis=1)", ("tests/unit/test_slice_energy.py",)),
    Mutation("slice bending ×1.1", "contact/compliance.py",
             "bending = np.sum(arm**2 / (e_mod * inertia) * jac, axis=1)",
             "bending = 1.1 * np.sum(arm**2 / (e_mod * inertia) * jac, axis=1)", ("tests/unit/test_slice_energy.py",)),
    Mutation("slice axial with cos² instead of sin²", "contact/compliance.py",
             "axial = np.sum(sa**2 / (e_mod * area) * jac, axis=1)",
             "axial = np.sum(ca**2 / (e_mod * area) * jac, axis=1)", ("tests/unit/test_slice_energy.py",)),
    Mutation("Weber foundation 16.67 -> 15.0", "contact/compliance.py", "(1 - nu**2) * 16.67 / math.pi * ratio**2",
             "(1 - nu**2) * 15.0 / math.pi * ratio**2", ("tests/unit/test_compliance.py",)),
    # LTCA
    Mutation("mesh force with the pinion's base radius", "contact/ltca.py",
             "return torque / (pair.base_radius(pair.wheel) * math.cos(pair.base_helix_angle))",
             "return torque / (pair.base_radius(pair.pinion) * math.cos(pair.base_helix_angle))",
             ("tests/integration/test_ltca_unequal_pair.py", "tests/integration/test_ltca.py")),
    Mutation("LTCA summary LSTE p-p in mm labelled µm", "contact/ltca.py",
             '"LSTE p-p [um]": float(np.ptp(d.lste.values)) * 1e6',
             '"LSTE p-p [um]": float(np.ptp(d.lste.values)) * 1e3',
             ("tests/structure/test_table_units.py",)),
    Mutation("LTCA summary k_m in N/mm labelled N/µm", "contact/ltca.py",
             '"k_m mean [N/um]": km.mean() * 1e-6', '"k_m mean [N/um]": km.mean() * 1e-3',
             ("tests/structure/test_table_units.py",)),
    # dynamics outputs
    Mutation("dynamics summary RMS DTE in mm labelled µm", "dynamics/summary.py",
             '"RMS DTE [um]": float(d.dte_rms) * 1e6', '"RMS DTE [um]": float(d.dte_rms) * 1e3',
             ("tests/structure/test_table_units.py",)),
    Mutation("RMS without removing the mean", "dynamics/outputs.py",
             "return np.sqrt(np.mean((x - x.mean(axis=axis, keepdims=True)) ** 2, axis=axis))",
             "return np.sqrt(np.mean(x ** 2, axis=axis))", ("tests/dynamics/test_output_outputs.py",)),
    Mutation("peak-to-peak DTE halved (an amplitude reported as p-p)", "dynamics/outputs.py",
             '"dte_peak_to_peak": ((), float(np.ptp(delta)),', '"dte_peak_to_peak": ((), float(np.ptp(delta)) / 2,',
             ("tests/dynamics/test_output_outputs.py", "tests/dynamics/test_output_quasi_static.py")),
]


def _run(tests) -> tuple[bool, float]:
    start = time.perf_counter()
    code = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests],
                          cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
    return code != 0, time.perf_counter() - start


def apply(m: Mutation) -> tuple[bool, float]:
    """Apply `m`, run its tests, restore the file: (caught, seconds)."""
    path = SRC / m.path
    text = path.read_text(encoding="utf-8")
    if text.count(m.old) != 1:
        raise SystemExit(f"mutation {m.what!r}: the line to change occurs {text.count(m.old)} times in {m.path}")
    try:
        path.write_text(text.replace(m.old, m.new), encoding="utf-8")
        return _run(m.tests)
    finally:
        path.write_text(text, encoding="utf-8")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", type=int, nargs="*", help="mutation numbers to run (default: all)")
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    args = parser.parse_args(argv)
    chosen = [(i, m) for i, m in enumerate(MUTATIONS, 1) if not args.only or i in args.only]
    if args.list:
        for i, m in chosen:
            print(f"{i:3d}  {m.path:26s} {m.what}")
        return 0
    dirty = subprocess.run(["git", "status", "--porcelain", "--", str(SRC)], cwd=ROOT, capture_output=True,
                           text=True).stdout.strip()
    if dirty:
        raise SystemExit(f"src/helixdyn has uncommitted changes; commit or stash them first:\n{dirty}")
    for _, m in chosen:  # every line to change must be there before anything runs
        if (SRC / m.path).read_text(encoding="utf-8").count(m.old) != 1:
            raise SystemExit(f"mutation {m.what!r}: its line is not (once) in {m.path}")
    survivors = []
    for i, m in chosen:
        caught, seconds = apply(m)
        print(f"{i:3d}  {'caught  ' if caught else 'SURVIVED'} {seconds:6.1f} s  {m.path}: {m.what}", flush=True)
        if not caught:
            survivors.append((i, m))
    rate = len(survivors) / len(chosen)
    print(f"{len(chosen)} mutations, {len(survivors)} survived ({100 * rate:.1f} %)")
    for i, m in survivors:
        print(f"  survivor {i}: {m.path}: {m.what} (tests: {', '.join(m.tests)})")
    return 1 if survivors else 0


if __name__ == "__main__":
    sys.exit(main())
