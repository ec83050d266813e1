"""On-disk cache folder of helixdyn, and the cache of LTCA mesh excitations the system commands reuse.

* Folder: ``$HELIXDYN_CACHE`` if set, else ``~/.cache/helixdyn`` (the FE tables live there too).
* LTCA entries ``ltca-<hash16>.nc``: k_m(θ) and e_m(θ) at one torque (NetCDF, inspectable). The key holds
  everything the result depends on — the gear pair, the error set, the `LtcaModel`, the torque — and the
  fingerprint of every line of code that shapes it (`code_fingerprint`: the helixdyn version and the source of
  the LTCA, the excitation and every module they import), so a changed model never returns a stale result.
* Every entry is verified before it is served (`helixdyn.cache_entry`): its checksum, its key, and physical
  bounds on its values (`BOUNDS`). An entry that fails is removed, one line says why, and the result is
  recomputed (and cached again). Writes are atomic; a full disk only costs the cache, never the run.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from .cache_entry import DamagedEntry, check_bounds, read_entry, write_entry
from .cache_entry import code_fingerprint as _fingerprint

FORMAT = "helixdyn-ltca-excitation"
VERSION = 2
#: the modules whose code (with all they import) shapes an LTCA mesh excitation
CODE = ("helixdyn.contact.ltca", "helixdyn.system.excitation", "helixdyn.result_cache")
COUPLED_CODE = CODE + ("helixdyn.deflection.coupled_ltca",)
#: physical bounds on what an entry may hold: variable -> (lower, upper, unit); far outside any gear pair
BOUNDS = {"mesh_stiffness": (1.0, 1e13, "N/m"), "lcme": (-0.1, 0.1, "m"), "pinion_angle": (-1e3, 1e3, "rad")}


def code_fingerprint(coupled: bool = False) -> str:
    """SHA-256 of the helixdyn version and of the code an LTCA mesh excitation depends on (`CODE`; a coupled
    LTCA also on the system model and the coupling, `COUPLED_CODE`)."""
    return _fingerprint(*(COUPLED_CODE if coupled else CODE))


def ltca_key(pair, errors, model, torque: float, coupling=None) -> str:
    """Hash of everything an LTCA mesh excitation depends on (frozen dataclasses print all their fields);
    `coupling`: what else a coupled LTCA depends on (the ``[system]`` table and the coupling's settings)."""
    import hashlib

    code = code_fingerprint(coupling is not None)
    text = repr((FORMAT, VERSION, pair, errors, model, float(torque), code) + (() if coupling is None else (coupling,)))
    return hashlib.sha256(text.encode()).hexdigest()


def _path(folder: Path, key: str) -> Path:
    return Path(folder) / f"ltca-{key[:16]}.nc"


def verify_excitation(ds, key: str | None = None) -> None:
    """`DamagedEntry` unless `ds` (read and checksum-verified) is a sound LTCA entry (for `key`, if given)."""
    if ds.attrs.get("format") != FORMAT or int(ds.attrs.get("version", -1)) != VERSION:
        raise DamagedEntry(f"foreign format {ds.attrs.get('format')!r} v{ds.attrs.get('version')}")
    if key is not None and ds.attrs.get("key") != key:
        raise DamagedEntry("holds another key (hash prefix collision or edited file)")
    missing = [v for v in BOUNDS if v not in ds.variables]
    if missing:
        raise DamagedEntry(f"missing {', '.join(missing)}")
    for name, (lo, hi, unit) in BOUNDS.items():
        check_bounds(name, ds[name].values, lo, hi, unit)
    angle = ds["pinion_angle"].values
    if angle.size < 2 or not np.all(np.diff(angle) > 0):
        raise DamagedEntry("pinion_angle is not strictly increasing")
    torque = ds.attrs.get("torque_Nm")
    if not isinstance(torque, (int, float, np.number)) or not 0 < float(torque) < 1e12:
        raise DamagedEntry(f"torque_Nm attribute {torque!r} is not a torque")


def load_excitation(folder, key: str):
    """``(MeshExcitation, path)`` stored under `key`, or None when absent or not usable (a damaged entry is
    removed with a warning naming the reason)."""
    from .system.excitation import MeshExcitation

    path = _path(folder, key)
    if not path.exists():
        return None
    try:
        ds = read_entry(path, key)
        verify_excitation(ds, key)
    except DamagedEntry as exc:
        discard(path, "LTCA cache", exc)
        return None
    point = tuple(float(v) for v in ds.attrs["load_point_m"]) if "load_point_m" in ds.attrs else None
    ex = MeshExcitation(ds["pinion_angle"].values.astype(float), ds["mesh_stiffness"].values.astype(float),
                        ds["lcme"].values.astype(float), float(ds.attrs["torque_Nm"]), point)
    return ex, path


def discard(path: Path, what: str, reason) -> None:
    """Remove a cache file that failed verification, with one warning line saying so and why."""
    try:
        Path(path).unlink()
        done = "removed; recomputing"
    except FileNotFoundError:
        done = "already gone; recomputing"
    except OSError as exc:
        done = f"could not be removed ({exc.strerror}); recomputing without it"
    warnings.warn(f"{what} entry {path} failed verification: {reason}; {done}", stacklevel=3)


def save_excitation(folder, key: str, excitation, attrs: dict | None = None, coupled: bool = False):
    """Store `excitation` under `key` (atomic, with its checksum; `coupled`: made by the coupled LTCA); return the
    path, or None if it cannot be written (a warning says why; the run goes on)."""
    import xarray as xr

    path = _path(folder, key)
    normal = "contact normal (flank normal in the plane of action)"
    ds = xr.Dataset(
        {"mesh_stiffness": (("pinion_angle",), np.asarray(excitation.stiffness),
                            {"units": "N/m", "long_name": "mesh stiffness k_m", "direction": normal}),
         "lcme": (("pinion_angle",), np.asarray(excitation.error),
                  {"units": "m", "long_name": "loaded composite mesh error e_m", "direction": normal})},
        coords={"pinion_angle": ("pinion_angle", np.asarray(excitation.pinion_angle), {"units": "rad"})},
        attrs={"format": FORMAT, "version": VERSION, "key": key, "torque_Nm": float(excitation.torque),
               **({} if excitation.load_point is None else {"load_point_m": list(excitation.load_point)}),
               "code": code_fingerprint(coupled), "coupled": int(coupled), **(attrs or {})})
    try:
        verify_excitation(ds, key)  # never store what would be refused on reading
    except DamagedEntry as exc:
        warnings.warn(f"LTCA result at {excitation.torque:g} N m not cached: {exc}", stacklevel=3)
        return None
    try:
        write_entry(ds, path, key)
    except OSError as exc:
        warnings.warn(f"could not write the LTCA cache {path}: {exc.strerror or exc}", stacklevel=3)
        return None
    return path


def check_file(path) -> tuple[str, str]:
    """``(state, detail)`` of one LTCA entry: ``ok``, ``stale`` (sound but made by other code: never served) or
    ``damaged`` (unreadable, wrong checksum, values outside `BOUNDS`); `helixdyn cache verify` lists them."""
    import xarray as xr
    try:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            key, code, coupled = ds.attrs.get("key"), ds.attrs.get("code"), bool(ds.attrs.get("coupled", 0))
    except Exception as exc:  # unreadable or not our file
        return "damaged", f"unreadable ({type(exc).__name__})"
    if not isinstance(key, str) or not Path(path).name.startswith(f"ltca-{key[:16]}"):
        return "damaged", "its key does not match its file name"
    try:
        ds = read_entry(path, key)
        verify_excitation(ds, key)
    except DamagedEntry as exc:
        return ("stale", "written by an older helixdyn") if code is None else ("damaged", str(exc))
    if code != code_fingerprint(coupled):
        return "stale", "made by other LTCA code or another helixdyn version"
    return "ok", f"{ds.attrs.get('case', '?')}, errors {ds.attrs.get('error_set', '?')}, " \
                 f"{float(ds.attrs['torque_Nm']):g} N m"
