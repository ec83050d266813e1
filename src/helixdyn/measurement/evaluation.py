"""ISO 1328-1 evaluation of a measurement: the table a gear measuring machine prints, with the grade of each value.

Per flank and measured tooth: F_α, f_fα, f_Hα over the profile evaluation range L_α and F_β, f_fβ, f_Hβ over the
helix evaluation range L_β (`helixdyn.gear.inspection`, which the tolerance study's inspection uses too); per
flank: the single pitch deviation f_p (largest |f_p,k|) and the total cumulative pitch deviation F_p; the radial
runout F_r. Profile and helix deviations are evaluated in the transverse plane and pitch along the reference
circle (the directions of ISO 1328); a file in another direction is converted. A tooth with a topography but no
traces is evaluated on the profile line at the pitch face position and the helix line at the pitch diameter cut
from it. The gear's value of a quantity is its worst tooth (largest F and f_f, largest |f_H|); f_Hαm, f_Hβm (the
mean slope over the teeth) are listed too. Grades: ISO 1328-1:1995, tabulated tolerances (`gear.inspection.grade`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..gear import inspection as iso
from .data import Measurement

#: quantity -> (ISO 1328-1:1995 tolerance key, symbol)
QUANTITIES = {
    "total_profile": ("total_profile_um", "F_alpha"), "profile_form": ("profile_form_um", "f_f_alpha"),
    "profile_slope": ("profile_slope_um", "f_H_alpha"), "total_helix": ("total_helix_um", "F_beta"),
    "helix_form": ("helix_form_um", "f_f_beta"), "helix_slope": ("helix_slope_um", "f_H_beta"),
    "single_pitch": ("single_pitch_um", "f_p"), "total_cumulative_pitch": ("total_cumulative_pitch_um", "F_p"),
    "radial_runout": ("radial_runout_um", "F_r"),
}


@dataclass
class Inspection:
    """The ISO 1328-1 evaluation of a `Measurement` (see the module notes); deviations in m.

    ``teeth``: one row per flank, tooth and kind (profile or helix) with F, f_f, f_H; ``pitch``: {flank: the
    `inspection.pitch_deviations` dict}; ``runout``: F_r or None; ``ranges``: the evaluation ranges [m]
    (``profile``: roll lengths, ``helix``: face positions); ``notes``: what could not be evaluated as asked."""

    measurement: Measurement
    teeth: list = field(default_factory=list)
    pitch: dict = field(default_factory=dict)
    runout: float | None = None
    ranges: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    def summary(self) -> list[dict]:
        """One row per flank and quantity: the gear's value [µm] (worst tooth) and its ISO 1328-1:1995 grade."""
        g = self.measurement.gear
        size = (g.normal_module * 1e3, g.reference_diameter * 1e3, g.face_width * 1e3)
        rows = []

        def add(flank, quantity, value, teeth=""):
            key, symbol = QUANTITIES[quantity]
            q = iso.grade(value * 1e6, key, *size)
            rows.append({"flank": flank, "quantity": symbol, "value [um]": value * 1e6,
                         "grade": "" if q is None and value != value else (">12" if q is None else str(q)),
                         "teeth": teeth})
        for flank in self.measurement.flanks:
            for kind in ("profile", "helix"):
                mine = [r for r in self.teeth if r["flank"] == flank and r["kind"] == kind]
                if not mine:
                    continue
                n = f"{len(mine)} measured"
                add(flank, f"total_{kind}", max(r["total"] for r in mine), n)
                add(flank, f"{kind}_form", max(r["form"] for r in mine), n)
                worst = max(mine, key=lambda r: abs(r["slope"]))["slope"]
                add(flank, f"{kind}_slope", worst, n)
                rows.append({"flank": flank, "quantity": f"f_H_{'alpha' if kind == 'profile' else 'beta'}_m (mean)",
                             "value [um]": float(np.mean([r["slope"] for r in mine])) * 1e6, "grade": "", "teeth": n})
            if flank in self.pitch:
                p = self.pitch[flank]
                add(flank, "single_pitch", p["single_max"], f"all {g.teeth}")
                add(flank, "total_cumulative_pitch", p["total"], f"all {g.teeth}")
        if self.runout is not None:
            add("both", "radial_runout", self.runout, f"all {g.teeth}")
        return rows

    def grade(self) -> tuple[int | None, str]:
        """The gear's grade: the worst (largest) grade of its evaluated quantities, and which quantity sets it
        (None when one exceeds grade 12)."""
        worst, what = -1, ""
        for r in self.summary():
            if not r["grade"]:
                continue
            q = 13 if r["grade"] == ">12" else int(r["grade"])
            if q > worst:
                worst, what = q, f"{r['quantity']} ({r['flank']})"
        return (None if worst > 12 else worst), what

    def to_pandas(self):
        """The per-tooth rows as a `pandas.DataFrame` (deviations in µm, evaluation ranges in mm)."""
        import pandas as pd
        rows = [{"flank": r["flank"], "tooth": r["tooth"], "kind": r["kind"], "source": r["source"],
                 "total [um]": r["total"] * 1e6, "form [um]": r["form"] * 1e6, "slope [um]": r["slope"] * 1e6,
                 "evaluated from [mm]": r["covered"][0] * 1e3, "evaluated to [mm]": r["covered"][1] * 1e3}
                for r in self.teeth]
        return pd.DataFrame(rows)

    def plot(self, flank: str | None = None):
        """The traces with their evaluation ranges and the pitch, as a measuring machine's chart
        (`helixdyn.figures.measurement.plot_inspection`)."""
        from ..figures.measurement import plot_inspection
        return plot_inspection(self, flank)


def _transverse(m: Measurement, kind: str) -> float:
    """Factor from the file's direction of `kind` to ISO's (transverse; reference circle for pitch)."""
    g = m.gear
    own = getattr(m, f"{kind}_direction")
    return g.direction_factor(own) / g.direction_factor("reference" if kind == "pitch" else "transverse")


def active_profile(m: Measurement, pair=None, gear: str | None = None) -> tuple[float, float]:
    """Roll lengths [m] of the start and the end of the active profile: the header's diameters, else the pair's."""
    g = m.gear
    if g.profile_start_diameter is not None:
        start = float(g.roll_length(g.profile_start_diameter))
    elif pair is not None:
        from ..gear.deviations import profile_roll_range
        start = profile_roll_range(pair, gear)[0]
    else:
        raise InputError(f"{m.source}: gear.active_profile_start_diameter_mm",
                         "the profile evaluation range starts at the start of the active profile: give it in the "
                         "header, or a case with the mating gear (helixdyn inspect MEASUREMENT --case CASE --gear "
                         "pinion)")
    end_d = g.profile_end_diameter if g.profile_end_diameter is not None else g.tip_diameter
    if g.profile_end_diameter is None and pair is not None:
        from ..gear.deviations import profile_roll_range
        end = profile_roll_range(pair, gear)[1]
    else:
        end = float(g.roll_length(end_d))
    return start, end


def inspect_measurement(m: Measurement, pair=None, gear: str | None = None) -> Inspection:
    """The ISO 1328-1 evaluation of a measurement (see the module notes).

    Parameters
    ----------
    m : Measurement
        The measurement (`read_measurement`).
    pair : GearPair, optional
        A pair with the measured gear, for the active profile when the header does not give it.
    gear : {"pinion", "wheel"}, optional
        Which gear of `pair` was measured.

    Returns
    -------
    Inspection
    """
    g = m.gear
    out = Inspection(m)
    out.ranges["profile"] = iso.profile_evaluation_range(*active_profile(m, pair, gear))
    out.ranges["helix"] = iso.helix_evaluation_range(g.face_width, g.normal_module)
    factor = {k: _transverse(m, k) for k in ("profile", "helix", "pitch")}
    diameter, face = m.pitch_point
    lines = {("profile", t.flank, t.tooth): (t.position, t.deviation, "trace") for t in m.profile}
    lines |= {("helix", t.flank, t.tooth): (t.position, t.deviation, "trace") for t in m.helix}
    for t in m.topography:  # profile and helix lines cut from a topography, for teeth without traces
        from .alignment import _bilinear
        roll_p = float(g.roll_length(diameter))
        lines.setdefault(("profile", t.flank, t.tooth), (t.roll, _bilinear(t.roll, t.face, t.deviation, t.roll, face),
                                                         "topography"))
        lines.setdefault(("helix", t.flank, t.tooth), (t.face, _bilinear(t.roll, t.face, t.deviation, roll_p, t.face),
                                                       "topography"))
    for (kind, flank, tooth), (x, y, source) in sorted(lines.items(), key=lambda kv: (kv[0][1], kv[0][0], kv[0][2])):
        a, b = out.ranges[kind]
        try:
            d = iso.trace_deviations(x, y * (factor["profile"] if kind == "profile" else factor["helix"]), a, b)
        except ValueError as exc:
            out.notes.append(f"{kind} of tooth {tooth} ({flank}) not evaluated: {exc}")
            continue
        if d["covered"][0] > a + 1e-9 or d["covered"][1] < b - 1e-9:
            out.notes.append(f"{kind} of tooth {tooth} ({flank}) covers {d['covered'][0] * 1e3:.3f} … "
                             f"{d['covered'][1] * 1e3:.3f} mm of the evaluation range {a * 1e3:.3f} … {b * 1e3:.3f} mm")
        out.teeth.append({"flank": flank, "tooth": tooth, "kind": kind, "source": source, **d})
    for flank, p in m.pitch.items():
        scale = factor["pitch"]
        out.pitch[flank] = iso.pitch_deviations(None if p.cumulative is None else p.cumulative * scale,
                                                None if p.single is None else p.single * scale)
    if m.runout is not None:
        out.runout = iso.radial_runout(m.runout)
    return out
