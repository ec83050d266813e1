"""Sweep of the mean mesh stiffness of error-free pairs against ISO 6336-1 method B and the FE compliance
(script, not a test; the pairs, load and conventions are those of `helixdyn.contact.sweep`).

    PYTHONPATH=src python bench/compliance_sweep.py [--fe coarse|default] [--quick] [--fit] [--decompose]
                                                     [--fe-sector N ...] [--body-depth D ...]

--fe also runs the FE compliance on the FE reference pairs (tables built on first use, cached in
$HELIXDYN_CACHE); --fit fits the face-coupling length to the default FE tables and prints the fit table;
--decompose prints the parts of the ratio to ISO for the spur pairs of the grid (docs/ltca.md); --fe-sector N ...
runs the coarse FE compliance with N-tooth sectors (5 is the package's) on the spur pairs 20/20 and 30/60, m_n 5
(tables built on first use: minutes for 13 teeth of z = 60); --body-depth D ... runs the coarse 13-tooth FE with the
blanks held D normal modules below the root circle (the package's FE: 4) on the spur pairs 20/20, 20/40, 30/60,
m_n 5, and prints the tooth deflections and FE/ISO (docs/ltca.md, "Where the spread ... comes from").
"""
from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "src"))

from helixdyn.contact.sweep import (  # noqa: E402
    FE_BETAS,
    FE_PAIRS,
    ISO_GRID,
    fe_reference,
    fe_tooth_deflections,
    fit_coupling_length,
    held_pair,
    iso_ratio_decomposition,
    iso_stiffness,
    mean_transverse_stiffness,
    pitch_rolls,
    sweep_pair,
)

LAWS = ("palmgren", "weber", "lundberg")


def fe_sector(teeth_list):
    """FE/ISO and analytic/FE of the spur pairs 20/20 and 30/60 (m_n 5) with coarse FE sectors of N teeth."""
    import dataclasses

    from helixdyn.contact.compliance import slice_compliance
    from helixdyn.contact.fe.mesh import RESOLUTIONS
    print(f"{'teeth':>5} {'z1/z2':>7} {'FE/ISO':>7} {'an/ISO':>7} {'an/FE':>7}")
    for n in teeth_list:
        res = dataclasses.replace(RESOLUTIONS["coarse"], name=f"coarse-{n}-teeth", teeth=n)
        for z1, z2 in ((20, 20), (30, 60)):
            pair = sweep_pair(z1, z2, 5.0, 0.0)
            iso = iso_stiffness(pair)
            fe = mean_transverse_stiffness(pair, "fe", fe_resolution=res)
            an = mean_transverse_stiffness(pair)
            print(f"{n:5d} {z1:>3}/{z2:<3} {fe / iso:7.3f} {an / iso:7.3f} {an / fe:7.3f}", flush=True)
    print("one tooth at the pitch point, uniform line load [mm um/N per unit face width]")
    print(f"{'teeth':>5} {'z':>3} {'FE own':>7} {'FE neighbour':>12} {'analytic':>8} {'(body)':>7}")
    for n in teeth_list:
        res = dataclasses.replace(RESOLUTIONS["coarse"], name=f"coarse-{n}-teeth", teeth=n)
        for z1, z2 in ((20, 20), (30, 60)):
            pair = sweep_pair(z1, z2, 5.0, 0.0)
            rows = zip(pair.gears, pitch_rolls(pair), fe_tooth_deflections(pair, res, offsets=(0, 1)))
            for gear, roll, (_, (own, neighbour)) in list(rows)[: 1 if z1 == z2 else 2]:
                an = slice_compliance(pair, gear, roll)
                print(f"{n:5d} {gear.teeth:3d} {own * 1e9:7.4f} {neighbour * 1e9:12.4f} {an['total'][0] * 1e9:8.4f} "
                      f"{an['foundation'][0] * 1e9:7.4f}", flush=True)


def body_depth(depths, teeth=13):
    """Tooth deflections and FE/ISO of spur pairs (m_n 5) with the blanks held at `depths` m_n below the root."""
    import dataclasses

    from helixdyn.contact.compliance import slice_compliance
    from helixdyn.contact.fe.mesh import RESOLUTIONS
    res = dataclasses.replace(RESOLUTIONS["coarse"], name=f"coarse-{teeth}-teeth", teeth=teeth)
    pairs = ((20, 20), (20, 40), (30, 60))
    print(f"coarse FE, {teeth}-tooth sector; one tooth loaded at the pitch point, uniform line load; deflections per"
          " unit face width [mm um/N]: own tooth, neighbours k = 1, 2, 3, own - mean of the neighbours k = +-1,"
          " analytic slice")
    for d in depths:
        seen = set()
        for z1, z2 in pairs:
            base = sweep_pair(z1, z2, 5.0, 0.0)
            pair = held_pair(base, d)
            deflections = fe_tooth_deflections(pair, res, offsets=range(-1, 4))
            for (z, v), gear, roll in zip(deflections, base.gears, pitch_rolls(base)):
                if z in seen:
                    continue
                seen.add(z)
                an = slice_compliance(base, gear, roll)["total"][0]
                v = v * 1e9
                rel = v[1] - 0.5 * (v[0] + v[2])
                print(f"depth {d:4.1f} m_n  z {z:3d}: own {v[1]:.4f}  neighbours {v[2]:.4f} {v[3]:.4f} {v[4]:.4f}  "
                      f"own-neighbours {rel:.4f}  analytic {an * 1e9:.4f}  "
                      f"analytic/(own-neighbours) {an * 1e9 / rel:.3f}", flush=True)
    print("mean k_m over the mesh (LTCA, 300 N/mm, Palmgren) against ISO c_gamma_alpha b")
    for z1, z2 in pairs:
        base = sweep_pair(z1, z2, 5.0, 0.0)
        iso = iso_stiffness(base)
        fe = [mean_transverse_stiffness(held_pair(base, d), "fe", fe_resolution=res) / iso for d in depths]
        with own_tooth_only():
            alone = mean_transverse_stiffness(held_pair(base, depths[0]), "fe", fe_resolution=res) / iso
        print(f"{z1:>3}/{z2:<3} analytic/ISO {mean_transverse_stiffness(base) / iso:.3f}  "
              + "  ".join(f"FE/ISO (depth {d:g} m_n) {r:.3f}" for d, r in zip(depths, fe))
              + f"  FE/ISO (depth {depths[0]:g} m_n, neighbour coupling removed) {alone:.3f}", flush=True)


@contextlib.contextmanager
def own_tooth_only():
    """Study only: the LTCA's FE compliance with the coupling between different teeth set to zero."""
    import helixdyn.contact.ltca as ltca_module

    class OwnTooth:
        couples_teeth = False

        def __init__(self, compliance):
            self.compliance = compliance

        def influence(self, tooth_offset, *points):
            value = self.compliance.influence(tooth_offset, *points)
            return np.where(np.asarray(tooth_offset) == 0, value, 0.0)

    original = ltca_module.make_compliance

    def patched(pair, model="analytic", coupling_length=None, **options):
        pinion, wheel = original(pair, model, coupling_length, **options)
        return (OwnTooth(pinion), OwnTooth(wheel)) if model == "fe" else (pinion, wheel)

    ltca_module.make_compliance = patched
    try:
        yield
    finally:
        ltca_module.make_compliance = original


def decompose():
    """Print the decomposition table of analytic/ISO for the spur pairs (docs/ltca.md)."""
    print("spur, 300 N/mm, b = 10 m_n; stiffnesses per unit face width [N/(mm um)]")
    print("A = k1/(c'th CB) (single pair at the pitch point, Palmgren), B = (k_mean/k1)/(0.75 eps_a + 0.25),"
          " analytic/ISO = A B / C_M")
    head = (f"{'z1/z2':>7} {'m_n':>4} {'cth*CB':>7} {'k1 glob':>7} {'k1 P':>6} {'A':>6} {'glob mean/k1':>12} "
            f"{'LTCA/k1':>7} {'.75e+.25':>8} {'B':>6} {'A*B/.8':>6} " + " ".join(f"{'an/ISO ' + law[:3]:>10}"
                                                                             for law in LAWS))
    print(head)
    rows = []
    for z1, z2 in ISO_GRID["teeth"]:
        for mn in ISO_GRID["normal_module"]:
            d = iso_ratio_decomposition(z1, z2, mn, LAWS)
            a = d["single_palmgren"] / d["iso_single"]
            ltca = d["mean_palmgren"] / d["single_palmgren"]
            b = ltca / d["iso_factor"]
            print(f"{z1:>3}/{z2:<3} {mn:4.0f} {d['iso_single']:7.2f} {d['global_single']:7.2f} "
                  f"{d['single_palmgren']:6.2f} {a:6.3f} {d['global_factor']:12.3f} {ltca:7.3f} "
                  f"{d['iso_factor']:8.3f} {b:6.3f} {a * b / 0.8:6.3f} "
                  + " ".join(f"{d['ratio_' + law]:10.3f}" for law in LAWS), flush=True)
            rows.append(dict(d, A=a, B=b, glob=d["global_single"] / d["iso_single"],
                             glob_mean=d["global_mean"] / (d["iso_single"] * d["iso_factor"]),
                             local=d["single_palmgren"] / d["global_single"]))

    def spread(key):
        v = np.array([r[key] for r in rows])
        return f"{v.min():.3f} .. {v.max():.3f} (max/min {v.max() / v.min():.3f})"

    print("max/min over the 12 spur points:")
    print(f"  k1 global/(c'th CB) (compliance alone, single pair): {spread('glob')}")
    print(f"  global mean/(c'th CB (0.75 eps+0.25)) (compliance alone, mesh): {spread('glob_mean')}")
    print(f"  local-law factor k1 Palmgren / k1 global: {spread('local')}")
    print(f"  A (single pair with Palmgren) = k1 global/(c'th CB) x local-law factor: {spread('A')}")
    print(f"  B (contact-ratio factor, Palmgren): {spread('B')}")
    for law in LAWS:
        print(f"  analytic/ISO with {law}: {spread('ratio_' + law)}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fe", choices=("coarse", "default"), default=None, help="also run the FE compliance")
    ap.add_argument("--quick", action="store_true", help="m_n 5 only")
    ap.add_argument("--fit", action="store_true", help="fit the face-coupling length to the default FE tables")
    ap.add_argument("--decompose", action="store_true", help="print the parts of the ratio to ISO (spur pairs)")
    ap.add_argument("--fe-sector", type=int, nargs="+", metavar="N", help="coarse FE with N-tooth sectors (spur)")
    ap.add_argument("--body-depth", type=float, nargs="+", metavar="D",
                    help="coarse 13-tooth FE with the blanks held D m_n below the root circle (spur)")
    args = ap.parse_args(argv)
    if args.body_depth:
        body_depth(args.body_depth)
        return
    if args.fe_sector:
        fe_sector(args.fe_sector)
        return
    if args.decompose:
        decompose()
        return
    if args.fit:
        fe = fe_reference("default")
        best, table = fit_coupling_length(fe)
        print("l/m_n  min(an/FE)  max(an/FE)")
        for ell, (lo, hi) in table.items():
            print(f"{ell:5.2f}  {lo:10.3f}  {hi:10.3f}" + ("   <- best (min of max |ln ratio|)" if ell == best else ""))
        return
    modules = (5.0,) if args.quick else ISO_GRID["normal_module"]
    rows = []
    t0 = time.perf_counter()
    print(f"{'z1/z2':>7} {'m_n':>4} {'beta':>5} {'eps_a':>6} {'ISO [N/um]':>10} {'an/ISO':>7}"
          + (f" {'FE/ISO':>7} {'an/FE':>7}" if args.fe else ""))
    for z1, z2 in ISO_GRID["teeth"]:
        for mn in modules:
            for beta in ISO_GRID["helix_angle"]:
                pair = sweep_pair(z1, z2, mn, beta)
                iso = iso_stiffness(pair)
                an = mean_transverse_stiffness(pair)
                line = (f"{z1:>3}/{z2:<3} {mn:4.0f} {beta:5.0f} {pair.transverse_contact_ratio:6.3f} "
                        f"{iso * 1e-6:10.1f} {an / iso:7.3f}")
                fe = None
                if args.fe and mn == 5.0 and (z1, z2) in FE_PAIRS and beta in FE_BETAS:
                    fe = mean_transverse_stiffness(pair, "fe", fe_resolution=args.fe)
                    line += f" {fe / iso:7.3f} {an / fe:7.3f}"
                print(line, flush=True)
                rows.append((z1, z2, mn, beta, iso, an, fe))
    ratio = np.array([r[5] / r[4] for r in rows])
    print(f"analytic / ISO: min {ratio.min():.3f} max {ratio.max():.3f} max/min {ratio.max() / ratio.min():.3f}")
    fe_rows = [r for r in rows if r[6] is not None]
    if fe_rows:
        d = np.array([r[5] / r[6] for r in fe_rows])
        print(f"analytic / FE: min {d.min():.3f} max {d.max():.3f}")
    print(f"({time.perf_counter() - t0:.0f} s, load {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
