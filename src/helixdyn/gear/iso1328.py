"""ISO 1328 flank tolerance values of cylindrical involute gears, and the Eq. 9 pitch conversion.

Units: every length argument is in millimetres (normal module ``m``, reference diameter ``d``, face width
``b``), every returned tolerance in micrometres. Angles in radians.

Two editions are implemented; their grade numbers and formulas are *not* interchangeable.

ISO 1328-1:1995 (accuracy grades 0..12; F_r from ISO 1328-2:1997)
    Grade-5 base formulas, step factor sqrt(2) per grade, i.e. value(Q) = value_5 * 2**((Q - 5) / 2):

    ====================  =====================================================
    single pitch f_pt     0.3 (m + 0.4 sqrt(d)) + 4
    total cum. pitch F_p  0.3 m + 1.25 sqrt(d) + 7
    total profile F_a     3.2 sqrt(m) + 0.22 sqrt(d) + 0.7
    profile form f_fa     2.5 sqrt(m) + 0.17 sqrt(d) + 0.5
    profile slope f_Ha    2 sqrt(m) + 0.14 sqrt(d) + 0.5
    total helix F_b       0.1 sqrt(d) + 0.63 sqrt(b) + 4.2
    helix form f_fb       0.07 sqrt(d) + 0.45 sqrt(b) + 3     (helix slope f_Hb: same formula)
    radial runout F_r     0.8 F_p                              (ISO 1328-2:1997)
    ====================  =====================================================

    The printed tables evaluate these formulas not at the gear's own m, d, b but at the geometric mean of
    the limits of the size range the gear falls in (d: 5/20/50/125/280/560/1000/1600/2500/4000/6000/8000/
    10000 mm; m: 0.5/2/3.5/6/10/16/25/40/70 mm; b: 4/10/20/40/80/160/250/400/650/1000 mm), and round the
    result: above 10 µm to the nearest integer, 5..10 µm to the nearest 0.5 µm, below 5 µm to the nearest
    0.1 µm. `tolerances_1995(..., tabulated=True)` reproduces that; ``tabulated=False`` returns the
    unrounded formula at the actual m, d, b.

    Range membership: a value equal to a range limit is put in the *lower* range (the tables are headed
    "5 <= d <= 20", "20 < d <= 50", ...). This convention could NOT be verified against the standard's text;
    it matters only
    for values exactly on a limit, e.g. m = 10 mm (6 < m <= 10 here, geometric mean 7.746 mm). One public
    implementation (below) puts limit values in the upper range instead.

ISO 1328-1:2013 (flank tolerance classes 1..11)
    Class-5 formulas at the actual m_n, d, b, step sqrt(2) per class, same rounding rule; the totals are
    formed from the *unrounded* slope and form values:

    =====================  ===================================================
    single pitch f_pT      0.001 d + 0.4 m_n + 5
    total cum. pitch F_pT  0.002 d + 0.55 sqrt(d) + 0.7 m_n + 12
    profile slope f_HaT    0.4 m_n + 0.001 d + 4
    profile form f_faT     0.55 m_n + 5
    total profile F_aT     sqrt(f_HaT**2 + f_faT**2)
    helix slope f_HbT      0.05 sqrt(d) + 0.35 sqrt(b) + 4
    helix form f_fbT       0.07 sqrt(d) + 0.45 sqrt(b) + 4
    total helix F_bT       sqrt(f_HbT**2 + f_fbT**2)
    =====================  ===================================================

    Range of application (the standard forbids extrapolation): 5 <= d <= 15000 mm, 0.5 <= m_n <= 70 mm,
    4 <= b <= 1200 mm; outside it `tolerances_2013` raises.

Sources (public implementations compared; none is the standard's own text, which is not public)
    * gfsReboucas/Drivetrain, ``Gear.m`` (NTNU, refs. ISO 1328-1:1995): f_pt and f_fa formulas, geometric
      mean of the range limits (the d and m limit lists above), step ``2**((Q-5)/2)`` and the rounding rule
      "rounding according to ISO 1328-1, Sec. 5.2.3" (<5 -> 0.1, 5..10 -> 0.5, >10 -> 1).
    * A public C++ gear dialog: f_fa = 2.5 sqrt(m) + 0.17 sqrt(d) + 0.5,
      f_Ha = 2 sqrt(m) + 0.14 sqrt(d) + 0.5, F_r = 0.24 m + 1.0 sqrt(d) + 5.6 (= 0.8 F_p, which confirms the
      F_p formula indirectly).
    * A public ISO 6336 K_v MATLAB script: F_b = 0.1 sqrt(d) + 0.63 sqrt(b) + 4.2,
      f_pt and f_fa as above.
    * 2013 edition: three independent public implementations agree on the formulas, the class range 1..11,
      the range of application and the rounding rule (a C# calculator citing "ISO 1328-1:2013, 5.2.3",
      a JavaScript calculator, a Turkish rule engine).
    * NOT verified against a second source: the 1995 F_a formula and the 1995 f_fb/f_Hb formula (the forms
      listed in the table above), the boundary convention of the size ranges, and any printed table value.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..schema import check_number

STEP_FACTOR = math.sqrt(2.0)

DIAMETER_LIMITS_1995_MM = (5.0, 20.0, 50.0, 125.0, 280.0, 560.0, 1000.0, 1600.0, 2500.0, 4000.0,
                           6000.0, 8000.0, 10000.0)
MODULE_LIMITS_1995_MM = (0.5, 2.0, 3.5, 6.0, 10.0, 16.0, 25.0, 40.0, 70.0)
FACE_WIDTH_LIMITS_1995_MM = (4.0, 10.0, 20.0, 40.0, 80.0, 160.0, 250.0, 400.0, 650.0, 1000.0)

GRADES_1995 = (0, 12)
CLASSES_2013 = (1, 11)
APPLICATION_RANGE_2013_MM = {
    "reference_diameter_mm": (5.0, 15000.0),
    "normal_module_mm": (0.5, 70.0),
    "face_width_mm": (4.0, 1200.0),
}


def _check_grade(field: str, value, allowed: tuple[int, int]) -> int:
    return check_number(field, value, integer=True, ge=allowed[0], le=allowed[1])


def _check_positive(field: str, value) -> float:
    return check_number(field, value, gt=0)


def round_tolerance(value_um: float) -> float:
    """Round a tolerance [µm] as ISO 1328-1 (1995 and 2013, clause 5.2.3) does.

    Above 10 µm to the nearest integer, from 5 to 10 µm to the nearest 0.5 µm, below 5 µm to the nearest
    0.1 µm; halves round up. Returns µm.
    """
    value = float(value_um)
    if value > 10.0:
        step = 1.0
    elif value >= 5.0:
        step = 0.5
    else:
        step = 0.1
    # the small offset keeps exact halves (e.g. 7.25, 4.45) from falling below .5 through float error
    return round(math.floor(value / step + 0.5 + 1e-9) * step, 1)


def range_mean_1995(field: str, value_mm: float, limits_mm) -> float:
    """Geometric mean [mm] of the limits of the ISO 1328-1:1995 size range holding ``value_mm``.

    Ranges are lower-limit-exclusive and upper-limit-inclusive, except the first one, which includes its
    lower limit. Raises `InputError` outside the tabulated span.
    """
    limits = np.asarray(limits_mm, dtype=float)
    if not limits[0] <= value_mm <= limits[-1]:
        raise InputError(field, f"must be within {limits[0]:g}..{limits[-1]:g} mm for the ISO 1328-1:1995 "
                               f"tables, got {value_mm:g}")
    upper = max(int(np.searchsorted(limits, value_mm, side="left")), 1)
    return float(math.sqrt(limits[upper - 1] * limits[upper]))


def _base_values_1995(m: float, d: float, b: float) -> dict[str, float]:
    """Grade-5 formulas of ISO 1328-1:1995 (and F_r of ISO 1328-2:1997) [µm]; m, d, b in mm."""
    total_pitch = 0.3 * m + 1.25 * math.sqrt(d) + 7.0
    helix_form = 0.07 * math.sqrt(d) + 0.45 * math.sqrt(b) + 3.0
    return {
        "single_pitch_um": 0.3 * (m + 0.4 * math.sqrt(d)) + 4.0,
        "total_cumulative_pitch_um": total_pitch,
        "total_profile_um": 3.2 * math.sqrt(m) + 0.22 * math.sqrt(d) + 0.7,
        "profile_form_um": 2.5 * math.sqrt(m) + 0.17 * math.sqrt(d) + 0.5,
        "profile_slope_um": 2.0 * math.sqrt(m) + 0.14 * math.sqrt(d) + 0.5,
        "total_helix_um": 0.1 * math.sqrt(d) + 0.63 * math.sqrt(b) + 4.2,
        "helix_form_um": helix_form,
        "helix_slope_um": helix_form,
        "radial_runout_um": 0.8 * total_pitch,
    }


def tolerances_1995(normal_module_mm, reference_diameter_mm, face_width_mm, grade,
                    tabulated: bool = True) -> dict[str, float]:
    """ISO 1328-1:1995 tolerances [µm] for accuracy grade 0..12 (F_r per ISO 1328-2:1997).

    Arguments: normal module, reference diameter and face width in mm; ``grade`` an integer 0..12.
    ``tabulated=True`` (default) gives the values the standard's tables print: formulas evaluated at the
    geometric means of the size ranges of m, d and b, times sqrt(2)**(grade - 5), rounded by
    `round_tolerance`. ``tabulated=False`` gives the unrounded formulas at the actual m, d, b.

    Keys (µm): single_pitch_um (f_pt), total_cumulative_pitch_um (F_p), total_profile_um (F_alpha),
    profile_form_um (f_f_alpha), profile_slope_um (f_H_alpha), total_helix_um (F_beta), helix_form_um
    (f_f_beta), helix_slope_um (f_H_beta), radial_runout_um (F_r).
    """
    m = _check_positive("normal_module_mm", normal_module_mm)
    d = _check_positive("reference_diameter_mm", reference_diameter_mm)
    b = _check_positive("face_width_mm", face_width_mm)
    q = _check_grade("grade", grade, GRADES_1995)
    if tabulated:
        m = range_mean_1995("normal_module_mm", m, MODULE_LIMITS_1995_MM)
        d = range_mean_1995("reference_diameter_mm", d, DIAMETER_LIMITS_1995_MM)
        b = range_mean_1995("face_width_mm", b, FACE_WIDTH_LIMITS_1995_MM)
    factor = STEP_FACTOR ** (q - 5)
    values = {key: value * factor for key, value in _base_values_1995(m, d, b).items()}
    if tabulated:
        values = {key: round_tolerance(value) for key, value in values.items()}
    return values


def tolerances_2013(normal_module_mm, reference_diameter_mm, face_width_mm, tolerance_class,
                    rounded: bool = True) -> dict[str, float]:
    """ISO 1328-1:2013 tolerances [µm] for flank tolerance class 1..11, at the actual m_n, d, b [mm].

    Raises `InputError` outside the standard's range of application (no extrapolation). The totals
    F_alphaT and F_betaT are root-sum-squares of the unrounded slope and form values; every value is then
    rounded by `round_tolerance` unless ``rounded=False``.

    Keys (µm): single_pitch_um (f_pT), total_cumulative_pitch_um (F_pT), profile_slope_um (f_HalphaT),
    profile_form_um (f_falphaT), total_profile_um (F_alphaT), helix_slope_um (f_HbetaT), helix_form_um
    (f_fbetaT), total_helix_um (F_betaT).
    """
    m = _check_positive("normal_module_mm", normal_module_mm)
    d = _check_positive("reference_diameter_mm", reference_diameter_mm)
    b = _check_positive("face_width_mm", face_width_mm)
    a = _check_grade("tolerance_class", tolerance_class, CLASSES_2013)
    for field, value in (("normal_module_mm", m), ("reference_diameter_mm", d), ("face_width_mm", b)):
        low, high = APPLICATION_RANGE_2013_MM[field]
        if not low <= value <= high:
            raise InputError(field, f"must be within {low:g}..{high:g} mm (ISO 1328-1:2013 range of "
                                   f"application), got {value:g}")
    factor = STEP_FACTOR ** (a - 5)
    profile_slope = (0.4 * m + 0.001 * d + 4.0) * factor
    profile_form = (0.55 * m + 5.0) * factor
    helix_slope = (0.05 * math.sqrt(d) + 0.35 * math.sqrt(b) + 4.0) * factor
    helix_form = (0.07 * math.sqrt(d) + 0.45 * math.sqrt(b) + 4.0) * factor
    values = {
        "single_pitch_um": (0.001 * d + 0.4 * m + 5.0) * factor,
        "total_cumulative_pitch_um": (0.002 * d + 0.55 * math.sqrt(d) + 0.7 * m + 12.0) * factor,
        "profile_slope_um": profile_slope,
        "profile_form_um": profile_form,
        "total_profile_um": math.hypot(profile_slope, profile_form),
        "helix_slope_um": helix_slope,
        "helix_form_um": helix_form,
        "total_helix_um": math.hypot(helix_slope, helix_form),
    }
    if rounded:
        values = {key: round_tolerance(value) for key, value in values.items()}
    return values


def pitch_deviation_normal(single_pitch_deviation_um, transverse_pressure_angle_rad, base_helix_angle_rad):
    """Normal base pitch deviation f_pbn [µm] from the single pitch deviation f_pt [µm] (paper, Eq. 9).

    f_pbn = f_pt cos(alpha_t) cos(beta_b): f_pt is measured along the reference circle in the transverse
    plane; cos(alpha_t) takes it to the transverse base pitch, cos(beta_b) to the normal plane. Angles in
    radians; accepts scalars or numpy arrays.
    """
    return (np.asarray(single_pitch_deviation_um, dtype=float) * np.cos(transverse_pressure_angle_rad)
            * np.cos(base_helix_angle_rad))


#: deviation kind -> shape -> (ISO 1328-1:1995 tolerance, fraction of it that is the amplitude A, measuring
#: direction): the tolerance is the peak-to-peak of the shape (form: A(2u-1)^2 spans A; slope: A(u-1/2) spans
#: A; sinusoid A sin: 2A = F_p; alternating +/-A: pitch deviation 2A = f_pt; random in +/-A with A = f_pt)
DEVIATION_TOLERANCES = {
    "profile": {"parabolic": ("profile_form_um", 1.0, "transverse"),
                "linear": ("profile_slope_um", 1.0, "transverse")},
    "helix": {"crowning": ("helix_form_um", 1.0, "transverse"), "linear": ("helix_slope_um", 1.0, "transverse")},
    "pitch": {"random": ("single_pitch_um", 1.0, "reference"), "alternating": ("single_pitch_um", 0.5, "reference")},
    "accumulated_pitch": {"sinusoid": ("total_cumulative_pitch_um", 0.5, "reference")},
    "runout": {"": ("radial_runout_um", 1.0, "normal")},
}


def deviation_amplitude(kind: str, shape: str, grade: int, normal_module: float, reference_diameter: float,
                        face_width: float) -> tuple[float, str]:
    """Amplitude A [m] and measuring direction of a deviation shape from an ISO 1328-1:1995 grade.

    Parameters
    ----------
    kind : {"profile", "helix", "pitch", "accumulated_pitch", "runout"}
        The deviation.
    shape : str
        Its shape (see `DEVIATION_TOLERANCES`; "" for runout).
    grade : int
        Accuracy grade 0..12.
    normal_module, reference_diameter, face_width : float
        The gear's size [m].

    Returns
    -------
    tuple of (float, str)
        A [m] and the direction the standard measures in ("transverse", "reference" or "normal").

    >>> a, d = deviation_amplitude("accumulated_pitch", "sinusoid", 6, 10e-3, 220.68e-3, 60e-3)
    >>> round(a * 1e6, 2), d   # F_p / 2 (tabulated F_p = 37 um)
    (18.5, 'reference')
    """
    from ..errors import InputError

    shapes = DEVIATION_TOLERANCES[kind]
    if shape not in shapes:
        raise InputError("shape", f"a grade gives the amplitude of shape {' or '.join(sorted(shapes))}, not of "
                                  f"shape {shape!r}")
    tolerance, fraction, direction = shapes[shape]
    tol = tolerances_1995(normal_module * 1e3, reference_diameter * 1e3, face_width * 1e3, grade)
    return tol[tolerance] * fraction * 1e-6, direction  # the standard's unit (um) to SI
