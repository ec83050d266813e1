"""Generated tables of docs/design.md (see docs/doctables.py): ``python docs/doctables.py --slow --write`` rewrites
every design number of the page from the code (each of these takes seconds to minutes)."""
from __future__ import annotations

import functools
import math

import numpy as np
from doctables import table

UM, MM = 1e-6, 1e-3
PAPER_TORQUES = (100.0, 300.0, 500.0, 1000.0, 1500.0, 2000.0, 2500.0)


def _spur():
    from helixdyn import Gear, GearPair
    return GearPair(Gear(23, "spur"), Gear(37, "spur"), 4 * MM, math.radians(20), 0.0, 20 * MM)


@functools.cache
def _case():
    import helixdyn
    return helixdyn.load_case("yuan2018")


def _relieved(amount, length):
    from helixdyn.gear.deviations import Component, ErrorSet, GearErrors
    c = Component("linear", amount, length=length)
    return ErrorSet(pinion=GearErrors(tip_relief=c), wheel=GearErrors(tip_relief=c))


@table("design-harris", slow=True)
def harris():
    """Harris's design load of the spur 23/37 pair with long linear tip relief between its bounds W_a, W_b
    (tests/design/test_design_physics.py::test_harris_design_load_of_long_linear_tip_relief)."""
    from helixdyn import LtcaModel
    from helixdyn.design import DesignProblem, DesignSpace, Modification
    from helixdyn.design.evaluation import Evaluator
    from helixdyn.design.harris import contact_approach, contact_zones, harris_bounds
    from helixdyn.design.report_data import design_load, harris_map
    pair = _spur()
    double, _ = contact_zones(pair)
    rows = ["| gear body | relief C [µm] | W_a [N m] | design load [N m] | W_b [N m] | δ_double(W) / δ_one pair(W/2) |",
            "|---|---:|---:|---:|---:|---:|"]
    torques = np.linspace(20.0, 800.0, 40)
    for body in ("rigid", "elastic"):
        model = LtcaModel(positions_per_mesh=64, points_per_line=8, gear_body=body)
        space = DesignSpace([Modification("both", "tip_relief", amount=(0.0, 40 * UM), length=double)])
        evaluator = Evaluator(DesignProblem(pair, space, torques=[100.0], model=model, candidates=8, starts=0))
        for relief_um in (10.0, 20.0):
            ppte = harris_map(evaluator, [[relief_um * UM]], torques)[0]
            found, _ = design_load(evaluator, [relief_um * UM], torques, ppte)
            w_a, w_b = harris_bounds(pair, model, relief_um * UM)
            middle = contact_approach(pair, model, double / 2, found)
            one = contact_approach(pair, model, double / 2, found / 2, one_line=True)
            rows.append(f"| {body} | {relief_um:.0f} | {w_a:.1f} | {found:.0f} | {w_b:.1f} | {middle / one:.3f} |")
    return "\n".join(rows)


@table("design-overlap", slow=True)
def overlap():
    """What the best tip relief takes off the PPTE at overlap ratio 1 and 1.5
    (tests/design/test_design_physics.py::test_integer_overlap_ratio_gains_little_from_profile_relief)."""
    from helixdyn import Gear, GearPair, LtcaModel
    from helixdyn.design import DesignProblem, DesignSpace, Modification, run_design
    rows = ["| pair | overlap ratio ε_β | PPTE unmodified [µm] | with the best relief [µm] | gain [µm] |",
            "|---|---:|---:|---:|---:|"]
    for z1, z2, module, helix in ((23, 37, 4.0, 20.0), (19, 47, 2.5, 30.0)):
        for ratio in (1.0, 1.5):
            axial_pitch = math.pi * module * MM / math.sin(math.radians(helix))
            pair = GearPair(Gear(z1, "right"), Gear(z2, "left"), module * MM, math.radians(20), math.radians(helix),
                            ratio * axial_pitch)
            t = 150e3 * pair.face_width * pair.base_radius(pair.wheel) * math.cos(pair.base_helix_angle)
            space = DesignSpace([Modification("both", "tip_relief", (0.0, 30 * UM), 0.5 * pair.path_length)])
            result = run_design(DesignProblem(pair, space, torques=[0.5 * t, t, 1.5 * t], candidates=14, starts=1,
                                              model=LtcaModel(positions_per_mesh=32, points_per_line=24)))
            base, best = result.dataset.attrs["baseline_objective"] / UM, result.best_objective / UM
            rows.append(f"| {z1}/{z2}, {helix:.0f}° | {ratio:.1f} | {base:.2f} | {best:.2f} | {base - best:.2f} |")
    return "\n".join(rows)


def _corner_intensity(grid, eps, load, out):
    """Largest point load per unit length of contact line [N/m] (the quantity that does not converge)."""
    width = grid.slice_width / math.cos(grid.pair.base_helix_angle)
    return {"point_intensity": (load / width).max(axis=(1, 2, 3))}


def _both(grid, eps, load, out):
    from helixdyn.design.metrics import flank_loads
    return {**flank_loads(grid, eps, load, out), **_corner_intensity(grid, eps, load, out)}


@table("design-line-load", slow=True)
def line_load():
    """The averaged line load, its pressure and the edge share of yuan2018 at 1500 N m against the points per line,
    and the spur pair in single contact against F_n/b and Hertz (tests/design/test_design_metrics.py)."""
    from helixdyn import LtcaModel
    from helixdyn.contact.ltca import mesh_force
    from helixdyn.design.harris import contact_zones
    from helixdyn.gear.deviations import ErrorSet
    from helixdyn.tolerance.grid import StudyGrid
    case = _case()
    rows = ["| yuan2018, 1500 N m | points per line | point intensity [N/mm] | line load [N/mm] | "
            "contact pressure [MPa] | edge load share |", "|---|---:|---:|---:|---:|---:|"]
    for name, errors in (("error-free", ErrorSet()), ("20 µm tip relief, 8 mm", _relieved(20 * UM, 8 * MM))):
        for points in (20, 40, 80):
            grid = StudyGrid(case.pair, case.ltca.model.replace(points_per_line=points), [1500.0], 1)
            q = grid.solve(errors, extra=_both)
            rows.append(f"| {name} | {points} | {q['point_intensity'][0] * 1e-3:.0f} | {q['line_load'][0] * 1e-3:.1f} "
                        f"| {q['contact_pressure'][0] * 1e-6:.0f} | {q['edge_load_share'][0]:.3f} |")
    pair = _spur()
    double, _ = contact_zones(pair)
    pb = pair.path_length - double
    grid = StudyGrid(pair, LtcaModel(positions_per_mesh=64, points_per_line=20), [300.0], 1)
    q = grid.solve(_relieved(20 * UM, double), extra=_both)
    w = mesh_force(pair, 300.0) / pair.face_width
    single = pair.pinion_roll_start + double + np.linspace(0, 2 * pb - pair.path_length, 201)
    rho = single * (pair.line_of_action_length - single) / pair.line_of_action_length
    m = pair.pinion.material
    p0 = math.sqrt(w * m.youngs_modulus / (2 * (1 - m.poisson_ratio ** 2)) / (math.pi * rho.min()))
    rows += ["", "| spur 23/37, 300 N m, single contact | model | closed form |", "|---|---:|---:|",
             f"| line load [N/mm] (F_n/b) | {q['line_load'][0] * 1e-3:.1f} | {w * 1e-3:.1f} |",
             f"| contact pressure [MPa] (Hertz at the zone's smallest ρ) | {q['contact_pressure'][0] * 1e-6:.0f} | "
             f"{p0 * 1e-6:.0f} |"]
    return "\n".join(rows)


@table("design-one-variable", slow=True)
def one_variable():
    """The one-variable search against the dense scan
    (tests/design/test_design_search.py::test_one_variable_optimum_is_the_dense_scan_minimum)."""
    from helixdyn import LtcaModel
    from helixdyn.design import DesignProblem, DesignSpace, Modification, run_design
    from helixdyn.design.evaluation import Evaluator
    space = DesignSpace([Modification("both", "tip_relief", (0.0, 60 * UM), 8 * MM)])
    problem = DesignProblem(_case().pair, space, (500.0, 1500.0, 2500.0), candidates=18, starts=1,
                            model=LtcaModel(positions_per_mesh=16, points_per_line=16))
    result = run_design(problem)
    evaluator = Evaluator(problem)
    scan = np.arange(0.0, 60.0 + 1e-9, 0.5) * UM
    values = np.array([evaluator.score(evaluator.evaluate([x]))["objective"] for x in scan])
    i = int(values.argmin())
    return ("| | evaluations | tip relief [µm] | weighted PPTE [µm] |\n|---|---:|---:|---:|\n"
            f"| search | {result.dataset.sizes['candidate']} | {result.best_x[0] / UM:.2f} | "
            f"{result.best_objective / UM:.4f} |\n"
            f"| scan, 0.5 µm step | {scan.size} | {scan[i] / UM:.2f} | {values[i] / UM:.4f} |")


@functools.cache
def _example():
    """yuan2018's [design] run, the unmodified and the best case at the paper's torques: PPTE [µm], face load
    factor, the Fig. 8 map's largest RMS DTE [µm] (tests/validation/test_design_yuan2018.py)."""
    import tomllib

    from helixdyn.case import parse_case
    from helixdyn.contact.ltca import face_load_factor
    from helixdyn.design import run_design
    from helixdyn.design.case_table import design_problem
    from helixdyn.dynamics.sweep import run_sweep, speed_grid
    from helixdyn.pipeline import run_ltca
    case = _case()
    result = run_design(design_problem(case))
    best = parse_case(tomllib.loads(result.case_text(case)), "best")
    out = {"result": result}
    for name, c in (("unmodified", case), ("best", best)):
        ds = run_ltca(c, torques=PAPER_TORQUES, errors="short")
        sweep = run_sweep(c, speed_grid(1000, 10000, 25), PAPER_TORQUES, errors="short", ltca=ds, workers=1,
                          resonances=False)
        out[name] = (np.ptp(ds.lste.values, axis=1) * 1e6, face_load_factor(ds.point_load.values),
                     sweep.rms_dte.values.max(axis=1) * 1e6)
    return out


@table("design-yuan2018-best", slow=True)
def yuan2018_best():
    """The best design of yuan2018's [design] table and its objective."""
    result = _example()["result"]
    relief, length, crowning, lead = result.best.values()
    base, best = result.dataset.attrs["baseline_objective"] * 1e6, result.best_objective * 1e6
    loads = dict(zip(result.dataset.shown.values, result.dataset.design_load.values))
    return ("| tip relief, both gears | its roll length | crowning | pinion lead correction | weighted PPTE over the "
            "spectrum | design load, unmodified → best |\n|---|---|---|---|---|---|\n"
            f"| {relief:.1f} µm | {length:.1f} mm | {crowning:.1f} µm | {lead:.1f} µm | {base:.2f} → {best:.2f} µm | "
            f"{loads['baseline']:.0f} → {loads['best']:.0f} N m |")


@table("design-yuan2018-torques", slow=True)
def yuan2018_torques():
    """PPTE, face load factor and the Fig. 8 peaks at the paper's torques, unmodified and best."""
    ex = _example()

    def row(label, values, spec):
        return f"| {label} | " + " | ".join(format(v, spec) for v in values) + " |"

    (p0, f0, d0), (p1, f1, d1) = ex["unmodified"], ex["best"]
    return "\n".join([row("torque [N m]", PAPER_TORQUES, ".0f"), "|---|" + "---|" * len(PAPER_TORQUES),
                      row("PPTE, unmodified [µm]", p0, ".2f"), row("PPTE, best design [µm]", p1, ".2f"),
                      row("face load factor, unmodified", f0, ".2f"), row("face load factor, best design", f1, ".2f"),
                      row("Fig. 8: largest RMS DTE over 1000–10000 r/min, unmodified [µm]", d0, ".2f"),
                      row("Fig. 8: largest RMS DTE, best design [µm]", d1, ".2f")])


@table("design-robust", slow=True)
def robust():
    """The robust spur design against the nominal optimum on 100 fresh draws
    (tests/design/test_design_search.py::test_robust_design_is_no_worse_than_the_nominal_one_on_fresh_draws)."""
    from helixdyn import LtcaModel
    from helixdyn.design import DesignProblem, DesignSpace, Modification, Robust, run_design
    from helixdyn.tolerance import ToleranceModel
    pair = _spur()
    space = DesignSpace([Modification("both", "tip_relief", (0.0, 40 * UM), (1 * MM, 8 * MM))])
    tol = ToleranceModel.from_grades(pair, 6, vary=("profile_slope", "profile_form"))
    problem = DesignProblem(pair, space, (150.0, 300.0, 450.0), robust=Robust(tol, draws=20, seed=1),
                            model=LtcaModel(positions_per_mesh=32, points_per_line=8), candidates=40)
    result = run_design(problem)
    rows = ["| design | relief [µm] | length [mm] | q90 PPTE [µm] | mean PPTE [µm] |", "|---|---|---|---|---|"]
    for label, row in zip(("robust optimum", "nominal optimum"), result.comparison()):
        relief, length, q90, mean = list(row.values())[1:]
        rows.append(f"| {label} | {relief:.1f} | {length:.2f} | {q90:.2f} | {mean:.2f} |")
    gain, error = result.robust_gain
    nominal_q90 = list(result.comparison()[1].values())[3]
    rows += ["", f"The robust design's 90 % quantile is {gain / UM:.2f} ± {error / UM:.2f} µm lower "
             f"({100 * gain / UM / nominal_q90:.0f} %)."]
    return "\n".join(rows)
