"""The paper case yuan2018 without and with the system's deflection: the numbers of docs/deflection.md, section
"The paper case with the coupling" (a script, not a test; tests/validation/test_deflection_paper_case.py keeps
the page's numbers current).

    python bench/deflection_paper_case.py [--no-sweep] [--workers N]

Prints markdown tables, old (the paper's model, ``system_deflection = false``) → new (coupled):
per short-term torque the mean k_m, LSTE p-p, LCME p-p, face load factor and the misalignment from the system;
the same for the long-term set; the mesh modes of the system at 300 and 2500 N m; and the Fig. 8 sweep's
peaks and main resonance per torque (``--no-sweep`` skips the sweep, ~1 min with 2 workers).
"""
from __future__ import annotations

import argparse

import numpy as np

import helixdyn
from helixdyn import pipeline
from helixdyn.pipeline import run_ltca
from helixdyn.system import solve_modes

TORQUES = (100.0, 300.0, 500.0, 1000.0, 1500.0, 2000.0, 2500.0)


def ltca_rows(old, new):
    """Per torque: (torque, k_m mean [N/µm], LSTE p-p [µm], LCME p-p [µm], K_Hβ, misalignment [µm]) old, new."""
    rows = []
    for i, t in enumerate(old.torque.values):
        def row(ds):
            return (ds.mesh_stiffness[i].mean().item() * 1e-6, np.ptp(ds.lste[i].values) * 1e6,
                    np.ptp(ds.lcme[i].values) * 1e6, ds.face_load_factor[i].item())
        rows.append((float(t), row(old), row(new), new.system_misalignment[i].item() * 1e6))
    return rows


def mesh_modes(case, ltca, torque):
    """Frequencies [Hz] of the mesh modes of the system at `torque` built from the LTCA `ltca`."""
    model = pipeline.system_model(case, torque, ltca=ltca)
    modes = solve_modes(model, 20)
    return [float(modes.frequencies[k]) for k in modes.mesh_modes()]


def sweep_peaks(case, ltca, workers):
    from helixdyn.dynamics import resonance as rz
    from helixdyn.dynamics.sweep import run_sweep, speed_grid
    ds = run_sweep(case, speed_grid(1000, 10000, 25), TORQUES, ltca=ltca, workers=workers)
    out = {}
    for t in TORQUES:
        d = ds.sel(torque=t)
        x, y = rz.find_peaks(ds.speed.values, d.rms_dte.values)
        share = d.crossing_mesh_energy.sel(harmonic=1.0).values
        cross = d.crossing_speed.sel(harmonic=1.0).values
        main = float(cross[np.argmax(np.where(np.isfinite(cross), share, -1))])
        out[t] = (x, y, main)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-sweep", action="store_true")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    case = helixdyn.load_case("yuan2018")
    coupled = case.with_settings(system_deflection=True)
    for errors in ("short", "long"):
        old, new = run_ltca(case, errors=errors), run_ltca(coupled, errors=errors)
        print(f"\n{errors}-term errors | k_m mean [N/µm] | LSTE p-p [µm] | LCME p-p [µm] | K_Hβ | misalignment "
              "from the system [µm] | iterations")
        print("|---:|---|---|---|---|---:|---:|")
        for (t, a, b, f), n in zip(ltca_rows(old, new), new.coupling_iterations.values):
            # the coupled values to the digits the coupling's tolerance leaves (0.01 µm, 1e-3 on K_Hβ)
            cells = " | ".join(f"{x:.{p}f} → {y:.{q}f}" for x, y, p, q in zip(a, b, (1, 3, 3, 4), (1, 2, 2, 3)))
            print(f"| {t:g} | {cells} | {f:.2f} | {int(n)} |")
        if errors == "short":
            short_old, short_new = old, new
            seen, system = new.coupling_misalignment.values, new.coupling_system_misalignment.values
            gain = -(system[:, 1] - system[:, 0]) / (seen[:, 1] - seen[:, 0])
            print("\nloop gain -dF/df per torque: " + ", ".join(f"{g:.3f}" for g in gain))
            print("\n| torque [N m] | resultant: face offset [mm], roll offset from the pitch point [mm] | K_Hβ ISO | "
                  "ISO method C | f_sh [µm] |")
            print("|---:|---|---|---|---|")
            frame_roll = case.pair.base_radius(case.pair.pinion) * np.tan(case.pair.working_pressure_angle)
            for i, t in enumerate(new.torque.values):
                d = new.isel(torque=i)
                print(f"| {t:g} | {(float(d.load_face) - case.pair.face_width / 2) * 1e3:.2f}, "
                      f"{(float(d.load_roll) - frame_roll) * 1e3:.2f} | {float(d.face_load_factor_iso):.3f} | "
                      f"{float(d.face_load_factor_iso_c):.4f} | {float(d.iso_shaft_misalignment) * 1e6:.3f} |")
    for t in (300.0, 2500.0):
        a, b = mesh_modes(case, short_old, t), mesh_modes(case, short_new, t)
        print(f"\nmesh modes at {t:g} N m [Hz]: " + ", ".join(f"{x:.2f} → {y:.1f}" for x, y in zip(a, b)))
    if args.no_sweep:
        return
    a, b = sweep_peaks(case, short_old, args.workers), sweep_peaks(case, short_new, args.workers)
    print("\n| torque [N m] | peaks old [r/min] (RMS DTE [µm]) | peaks new | main resonance old → new [r/min] |")
    print("|---:|---|---|---|")
    for t in TORQUES:
        def peaks(p):
            return ", ".join(f"{s:.0f} ({v * 1e6:.3g})" for s, v in zip(p[0], p[1]))
        print(f"| {t:g} | {peaks(a[t])} | {peaks(b[t])} | {a[t][2]:.0f} → {b[t][2]:.0f} |")


if __name__ == "__main__":
    main()
