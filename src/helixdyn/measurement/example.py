"""The shipped example: a measured pair of yuan2018 gears, synthesised from the paper's §4 deviations plus noise.

The driving gear (pinion) carries the deviations of the paper's §4 (the built-in case's ``short`` and ``long``
sets together, the ``shapes`` set of the built-in case ``yuan2018_measured``): a parabolic profile of
8.903 µm, a linear helix of 8.903 µm, an alternating pitch of ± 4.452 µm (all along the contact normal) and a
sinusoidal accumulated pitch of 20.20 µm amplitude along the reference circle (an eccentricity: its runout is
measured too). It is "measured" as a measuring room would: profile traces on teeth 0, 5, 10, 15 from the root
form circle to 0.3 mm below the tip (one point every 0.2 mm), helix traces on the same teeth from 0.5 mm
inside each face end (every 0.4 mm), both flanks, and the pitch and runout of every tooth; the wheel
(error-free in the paper) as topographies of teeth 0 and 10 (12 profile × 9 face positions) plus its pitch.
Every value gets white measurement noise (σ = 0.25 µm on flanks, 0.3 µm on pitch, 0.5 µm on runout) and is
written to 0.001 µm and 0.001 mm, as a machine's file would be. The coast flanks carry the same profile
form, the opposite helix slope (a helix angle error tilts both flanks the same way: material added on one is
missing on the other) and the same tooth positions.

`write_example(folder, pair)` writes the files; the shipped ones in ``helixdyn/cases/measurements/`` are what it
writes (a test keeps them so; ``helixdyn init --measurement`` writes the pinion's as a file to start from).
"""
from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import numpy as np

from ..gear.deviations import Component, GearErrors, flank_separation, profile_roll_range
from .data import Measurement, Pitch, Topography, Trace
from .export import gear_data

SEED = 2018
NOISE = {"flank": 0.25e-6, "pitch": 0.3e-6, "runout": 0.5e-6}  # m, standard deviations
PINION_TEETH_MEASURED = (0, 5, 10, 15)
WHEEL_TEETH_MEASURED = (0, 10)
#: the paper's §4 deviations of the driving gear (the case yuan2018's short and long sets)
PAPER_PINION = GearErrors(profile=Component("parabolic", 8.903e-6), helix=Component("linear", 8.903e-6),
                          pitch=Component("alternating", 4.452e-6),
                          accumulated_pitch=Component("sinusoid", 20.20e-6, direction="reference"))

COMMENTS = {
    "": ["# A gear measurement in helixdyn's format (docs/measurement.md): this header and the CSV files it names.",
         "# Deviations: positive where material is added (as measuring machines report them), in micrometres;",
         "# positions: roll length from the base circle (or roll angle, or diameter) and face position from face I,",
         "# in millimetres; teeth numbered 0 ... z-1. Units are in the column names (deviation_um, roll_length_mm)."],
    "measurement": ["# What was measured and how to read it. The case file says how the gear is mounted",
                    "# (which flank carries the load, which tooth meets first): [errors.NAME.pinion].measurement."],
    "gear": ["# The gear measured; a case that uses this file checks it is its gear."],
    "files": ["# The data files, relative to this header; any of profile, helix, topography, pitch, runout."],
}


def example_measurement(gear: str = "pinion") -> Path:
    """Path of the shipped example measurement header of the pinion or the wheel."""
    return Path(str(resources.files("helixdyn.cases").joinpath("measurements", f"yuan2018-{gear}.toml")))


def _round(a, step):
    return np.round(np.asarray(a) / step) * step


def synthesise(pair, seed: int = SEED) -> dict:
    """{"pinion": Measurement, "wheel": Measurement} of the example (see the module notes)."""
    rng = np.random.default_rng(seed)
    return {gear: _measured(pair, gear, errors, rng) for gear, errors in (("pinion", PAPER_PINION),
                                                                         ("wheel", GearErrors()))}


def _measured(pair, gear: str, errors: GearErrors, rng) -> Measurement:
    """One gear "measured": its flanks from `errors` at the measuring positions, plus noise from `rng`."""
    noise = lambda n, kind: rng.normal(0.0, NOISE[kind], n)  # noqa: E731
    data, g = gear_data(pair, gear), getattr(pair, gear)
    start, _ = profile_roll_range(pair, gear)
    form = max(pair.form_roll_distance(g), 0.0)
    below_tip = math.sqrt((pair.tip_radius(g) - 0.3e-3) ** 2 - pair.base_radius(g) ** 2)
    rolls = _round(np.arange(math.ceil(form / 2e-4) * 2e-4, below_tip, 2e-4), 1e-6)
    faces = _round(np.arange(0.5e-3, pair.face_width - 0.5e-3 + 1e-9, 0.4e-3), 1e-6)
    roll_p, face_p = float(data.roll_length(data.reference_diameter)), 0.5 * pair.face_width
    transverse, reference = data.direction_factor("transverse"), data.direction_factor("reference")
    teeth = np.arange(data.teeth)
    eps = lambda k, roll, face: flank_separation(pair, gear, errors, k, roll, face)  # noqa: E731
    tooth = GearErrors(pitch=errors.pitch, accumulated_pitch=errors.accumulated_pitch)
    facing = -1.0 if gear == "pinion" else 1.0  # material added on the drive flank per unit cumulative pitch
    m = Measurement(gear=data, name=f"yuan2018 {gear} (synthesised)", deviations_from="involute",
                    description=f"the {gear} of yuan2018 as measured: "
                                + ("the paper's section 4 deviations" if gear == "pinion" else "error-free")
                                + " plus white measurement noise (helixdyn.measurement.example)",
                    info={"machine": "synthesised by helixdyn", "date": "2018-01-01"})
    # cumulative pitch: the drive flank where it is at the pitch point; the coast flank where the tooth is
    positions = {"drive": -eps(teeth, roll_p, face_p) / (facing * reference),
                 "coast": -flank_separation(pair, gear, tooth, teeth, 0.0, 0.0) / (facing * reference)}
    for flank, values in positions.items():
        cumulative = _round(values + noise(data.teeth, "pitch"), 1e-9)
        m.pitch[flank] = Pitch(flank, _round(cumulative - np.roll(cumulative, 1), 1e-9), cumulative)
    if gear == "pinion":
        for flank, helix_sign in (("drive", 1.0), ("coast", -1.0)):
            for k in PINION_TEETH_MEASURED:
                profile = -eps(k, rolls, face_p) / transverse
                helix = -helix_sign * eps(k, roll_p, faces) / transverse
                m.profile.append(Trace(k, flank, rolls, _round(profile + noise(rolls.size, "flank"), 1e-9)))
                m.helix.append(Trace(k, flank, faces, _round(helix + noise(faces.size, "flank"), 1e-9)))
    else:
        grid_r = _round(np.linspace(start, below_tip, 12), 1e-6)
        grid_f = _round(np.linspace(0.5e-3, pair.face_width - 0.5e-3, 9), 1e-6)
        for flank in ("drive", "coast"):
            for k in WHEEL_TEETH_MEASURED:
                values = -eps(k, grid_r[:, None], grid_f[None, :]) / transverse
                values = values + noise(values.size, "flank").reshape(values.shape)
                m.topography.append(Topography(k, flank, grid_r, grid_f, _round(values, 1e-9)))
    # the accumulated pitch sinusoid is an eccentricity e = A cos(alpha_t): runout F_r = 2 e
    a = errors.accumulated_pitch.amplitude if errors.accumulated_pitch is not None else 0.0
    e = a * math.cos(pair.transverse_pressure_angle)
    m.runout = _round(e * np.cos(2 * np.pi * (teeth + 0.5) / data.teeth) + noise(data.teeth, "runout"), 1e-9)
    return m


def write_example(folder, pair) -> dict:
    """Write the example measurements (``yuan2018-pinion.toml``, ``yuan2018-wheel.toml`` and their CSV files) of
    `pair` (the built-in case's: ``load_case("yuan2018").pair``)."""
    from .writer import write_measurement
    folder = Path(folder)
    return {gear: write_measurement(m, folder / f"yuan2018-{gear}.toml", COMMENTS)
            for gear, m in synthesise(pair).items()}

