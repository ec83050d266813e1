"""The public API is documented: every public module, class, function and method has a docstring, and the entry
points a user calls first have numpydoc Parameters and Returns sections."""
import importlib
import inspect
import pkgutil

import pytest

import helixdyn

#: modules whose docstrings are being rewritten on other branches at the time of writing (compliance model,
#: contact solver); their public objects are checked once those land
PENDING = {"helixdyn.contact.compliance", "helixdyn.contact.solver"}

#: entry points with full numpydoc sections (Parameters and Returns)
NUMPYDOC = [
    "helixdyn.pipeline.run_ltca", "helixdyn.contact.model.LtcaModel", "helixdyn.case.Case.ltca_inputs",
    "helixdyn.system.modal.solve_modes", "helixdyn.system.static.solve_static",
    "helixdyn.system.model.SystemModel.add_mesh",
    "helixdyn.system.model.SystemModel.add_gear_mesh", "helixdyn.system.model.SystemModel.add_gear_blank",
    "helixdyn.pipeline.system_model", "helixdyn.pipeline.mesh_stiffness", "helixdyn.pipeline.ltca_excitation",
    "helixdyn.system.case_section.build_system", "helixdyn.figures.ltca.plot_curves",
    "helixdyn.figures.system.plot_mode_shapes",
    "helixdyn.contact.fe.tables.build_flank_tables", "helixdyn.contact.fe.cache.load_or_build",
    "helixdyn.gear.iso6336.pair_mesh_stiffness", "helixdyn.errors.positive_values", "helixdyn.errors.choose",
    "helixdyn.system.settings.SystemSettings", "helixdyn.system.modal.crossing_speed",
    "helixdyn.deflection.coupled_ltca.run_coupled_ltca", "helixdyn.deflection.coupled_ltca.system_misalignment",
    "helixdyn.deflection.iteration.couple", "helixdyn.deflection.iteration.CouplingSettings",
    "helixdyn.deflection.mesh_motion.SystemResponse", "helixdyn.system.mesh_frame.MeshFrame",
    "helixdyn.gear.iso6336.face_load_factor", "helixdyn.gear.iso6336.shaft_misalignment",
    "helixdyn.measurement.reader.read_measurement", "helixdyn.measurement.alignment.measured_flanks",
    "helixdyn.measurement.evaluation.inspect_measurement", "helixdyn.measurement.export.measurement_from_errors",
    "helixdyn.gear.inspection.trace_deviations", "helixdyn.gear.inspection.pitch_deviations",
    "helixdyn.gear.flanks.ToothFlanks",
    "helixdyn.design.run.run_design", "helixdyn.design.problem.DesignProblem", "helixdyn.design.problem.Robust",
    "helixdyn.design.variables.Modification",
]


def _modules():
    for info in pkgutil.walk_packages(helixdyn.__path__, "helixdyn."):
        if info.name not in PENDING:
            yield importlib.import_module(info.name)


def _public(module):
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(obj) or inspect.isclass(obj):
            yield f"{module.__name__}.{name}", obj
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    if isinstance(member, (classmethod, staticmethod)):
                        member = member.__func__
                    if not attr.startswith("_") and (inspect.isfunction(member) or isinstance(member, property)):
                        yield f"{module.__name__}.{name}.{attr}", member


def _documented(obj) -> bool:
    doc = (obj.__doc__ or "").strip()
    if inspect.isclass(obj):  # a dataclass without a docstring gets its signature as __doc__
        return bool(doc) and not doc.startswith(f"{obj.__name__}(")
    return bool(doc)


def test_every_public_object_has_a_docstring():
    missing = [m.__name__ for m in _modules() if not m.__doc__]
    missing += [name for m in _modules() for name, obj in _public(m) if not _documented(obj)]
    assert not missing, "no docstring: " + ", ".join(missing)


@pytest.mark.parametrize("path", NUMPYDOC)
def test_entry_points_have_numpydoc_sections(path):
    obj = helixdyn
    for part in path.split(".")[1:]:
        obj = getattr(obj, part) if hasattr(obj, part) else importlib.import_module(f"{obj.__name__}.{part}")
    doc = inspect.getdoc(obj)
    assert "Parameters\n----------" in doc, path
    if not inspect.isclass(obj):
        assert "Returns\n-------" in doc, path
