"""The gear-body element's stiffness from the axisymmetric FE of the blank (`contact.fe.axisymmetric`), cached in
memory and on disk like the FE tooth tables, so only the first process that meets a blank pays its FE.

* Key: the blank's annuli (radii, widths, offsets, face width), the material (E, ν), the mesh level (elements
  across the blank's thinnest feature), and ``code``, the fingerprint of the helixdyn version and of the FE code
  (`helixdyn.cache_entry.code_fingerprint`): a change in any of them is another entry.
* Folder: the cache folder (``$HELIXDYN_CACHE``, `helixdyn.cache_entry.cache_folder`); files ``body-<hash16>.nc``
  (NetCDF, variable ``stiffness`` (dof_i, dof_j), DOFs x, y, z [m] and θx, θy, θz [rad]), written atomically with
  their checksum; a file that does not verify (checksum, key, a stiffness that is not finite, symmetric and
  positive definite) is reported and rebuilt, never used.

The stiffness is Richardson's extrapolation of the FE on two meshes, `DIVISIONS` and half as many elements across,
K = K_8 + (K_8 − K_4)/(2^p − 1) with p = `ORDER` = 2λ = 1.09: the energy of a uniform mesh converges as h^{2λ},
λ = 0.5445 the leading exponent of the stress at a re-entrant right-angle corner of free faces (Williams, 1952),
the corners where a web meets its hub and rim; elsewhere (the held bore's corners, no web) the order is higher
and the extrapolation with the lowest one errs on the soft side by a fraction of the level-8 error. Measured
(`tests/validation/test_body_axisymmetric.py`, limits from three levels 4, 8, 16): observed orders 1.1–1.6 (up
to 3 for torsion), level 8 alone within 0.1–1.9 % of the limit, the extrapolated element within 0.4 %; cost
0.2–6 s CPU per blank (a thin web needs the most elements), once.
"""
from __future__ import annotations

import hashlib
import json
import warnings
from functools import lru_cache

import numpy as np

from ...cache_entry import DamagedEntry, cache_folder, code_fingerprint, read_entry, write_entry

#: elements across the blank's thinnest feature (web, or face / radial span for a solid blank) of the finer mesh
DIVISIONS = 8
#: the convergence order the extrapolation assumes (module docstring)
ORDER = 2 * 0.5445
#: the file format's name and version
FORMAT, VERSION = "helixdyn-body-element", 1
#: the modules whose code (with all they import) makes the stiffness
CODE = ("helixdyn.contact.fe.axisymmetric", "helixdyn.contact.fe.body_element")
DOFS = ["x", "y", "z", "theta_x", "theta_y", "theta_z"]


def element_key(layers, youngs_modulus: float, poisson_ratio: float, divisions: int = DIVISIONS) -> dict:
    """Everything the element's stiffness depends on (floats exactly, by their repr in JSON)."""
    return {"format": FORMAT, "version": VERSION, "radii": [float(r) for r in layers.radii],
            "widths": [float(w) for w in layers.widths], "offsets": [float(e) for e in layers.offsets],
            "face_width": float(layers.face_width), "youngs_modulus": float(youngs_modulus),
            "poisson_ratio": float(poisson_ratio), "divisions": int(divisions), "order": ORDER,
            "code": code_fingerprint(*CODE)}


def _text(key: dict) -> str:
    return json.dumps(key, sort_keys=True)


def entry_name(text: str) -> str:
    """The file name of the entry of key `text` (``body-<hash16>.nc``)."""
    return f"body-{hashlib.sha256(text.encode()).hexdigest()[:16]}.nc"


def check_stiffness(k) -> None:
    """`DamagedEntry` unless `k` is a finite, symmetric, positive definite 6×6."""
    k = np.asarray(k, float)
    if k.shape != (6, 6) or not np.all(np.isfinite(k)):
        raise DamagedEntry("the stiffness is not a finite 6x6")
    if np.abs(k - k.T).max() > 1e-9 * np.abs(k).max():
        raise DamagedEntry("the stiffness is not symmetric")
    scale = 1 / np.sqrt(np.diag(k)) if np.all(np.diag(k) > 0) else None
    if scale is None or np.linalg.eigvalsh(k * np.outer(scale, scale)).min() <= 0:
        raise DamagedEntry("the stiffness is not positive definite")


def _load(path, text: str) -> np.ndarray:
    ds = read_entry(path, text)
    if ds.attrs.get("key") != text:
        raise DamagedEntry("key differs (blank, material, mesh level or code changed)")
    k = ds["stiffness"].values
    check_stiffness(k)
    return k


def _save(path, k, text: str) -> None:
    import xarray as xr
    ds = xr.Dataset({"stiffness": (("dof_i", "dof_j"), k, {"units": "N/m, N, N m/rad by DOF pair",
                                                            "long_name": "gear-body element stiffness"})},
                    coords={"dof_i": DOFS, "dof_j": DOFS},
                    attrs={"format": FORMAT, "format_version": VERSION, "key": text,
                           "description": "helixdyn gear-body element from the axisymmetric FE; see "
                                          "docs/gear-body.md"})
    write_entry(ds, path, text)


@lru_cache(maxsize=128)
def _cached(text: str, folder: str | None) -> np.ndarray:
    from ...gear.blank import BlankLayers
    from .axisymmetric import rim_stiffness_matrix
    key = json.loads(text)
    path = cache_folder(folder) / entry_name(text)
    if path.exists():
        try:
            return _load(path, text)
        except DamagedEntry as exc:
            warnings.warn(f"gear-body cache entry {path} failed verification: {exc}; rebuilding", stacklevel=3)
    layers = BlankLayers(np.array(key["radii"]), np.array(key["widths"]), np.array(key["offsets"]),
                         key["face_width"])
    fine, coarse = (rim_stiffness_matrix(layers, key["youngs_modulus"], key["poisson_ratio"], d)
                    for d in (key["divisions"], key["divisions"] // 2))
    k = fine + (fine - coarse) / (2 ** key["order"] - 1)
    check_stiffness(k)
    try:
        _save(path, k, text)
    except OSError as exc:
        warnings.warn(f"could not write the gear-body cache {path}: {exc}", stacklevel=3)
    return k


def check_file(path) -> tuple[str, str]:
    """``(state, detail)`` of one cached element file: ``ok`` (it verifies and the current code would serve it),
    ``stale`` (sound, but made by other FE code, another helixdyn version or file format: never served, rebuilt on
    use) or ``damaged`` (unreadable, a key that does not match its file name, wrong checksum, a stiffness that is
    not finite, symmetric and positive definite); `helixdyn cache verify` lists them."""
    from pathlib import Path

    import xarray as xr
    try:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            text = ds.attrs.get("key")
    except Exception as exc:  # unreadable or not our file
        return "damaged", f"unreadable ({type(exc).__name__})"
    try:
        key = json.loads(text) if isinstance(text, str) else None
    except ValueError:
        key = None
    if not isinstance(key, dict) or Path(path).name != entry_name(text):
        return "damaged", "its key does not match its file name"
    try:
        k = _load(path, text)
    except DamagedEntry as exc:
        return "damaged", str(exc)
    if key.get("format") != FORMAT or key.get("version") != VERSION or key.get("code") != code_fingerprint(*CODE):
        return "stale", "made by other FE code, another helixdyn version or file format"
    radii = key.get("radii") or [0.0]
    return "ok", f"blank to {2e3 * max(radii):g} mm diameter, {key.get('divisions')} elements across, " \
                 f"axial {k[2, 2] / 1e6:.4g} N/µm"


def element_stiffness(layers, youngs_modulus: float, poisson_ratio: float, divisions: int = DIVISIONS,
                      cache_dir=None) -> np.ndarray:
    """The element's 6×6 stiffness of the blank `layers` (`axisymmetric.rim_stiffness_matrix` extrapolated from
    `divisions` and half as many, module docstring), from the memory cache, the disk cache, or the FE (then
    cached); a copy, the caller may change it."""
    text = _text(element_key(layers, youngs_modulus, poisson_ratio, divisions))
    folder = None if cache_dir is None else str(cache_dir)
    if folder is None:  # the folder named by the environment now (tests change it), not at the first call
        folder = str(cache_folder())
    return _cached(text, folder).copy()
