"""One verified cache file: what every cache of helixdyn (LTCA results, FE tables) stores with an entry and checks
before it serves it.

* ``code_fingerprint(*modules)``: SHA-256 of the helixdyn version and of the source of `modules` and of every
  helixdyn module they import, at module level or inside functions (the import closure, read from the source
  text) — part of each entry's key, so a change in any code that shapes a value never returns an old one.
* ``content_digest(ds)``: SHA-256 of every variable and coordinate of a Dataset (names, dtypes, shapes, bytes) and
  of its key; stored as the attribute ``sha256`` and recomputed on load: one flipped bit, a NaN written in, a
  table scaled by hand are all caught.
* ``write_entry(ds, path)`` writes the file atomically, the NetCDF built in memory first (the disk sees plain
  writes only: a full disk is an `OSError`, never a crash inside HDF5); ``read_entry(path, key)`` loads and
  verifies it, raising `DamagedEntry` with a one-line reason.

Physical sanity bounds are the caller's (`helixdyn.result_cache`, `helixdyn.contact.fe.cache`): they know what
the values are.
"""
from __future__ import annotations

import functools
import hashlib
import os
import re
from pathlib import Path

import numpy as np

ROOT = Path(__file__).parent

# ``from .x import a, b``, ``from ..x import (a, b)``, ``from helixdyn.x import a``, ``import helixdyn.x``
_IMPORT = re.compile(r"^\s*(?:from\s+(?P<module>\.+[\w.]*|helixdyn[\w.]*)\s+import\s+(?P<names>\([^)]*\)|[^\n#]+)"
                     r"|import\s+(?P<plain>helixdyn[\w.]*))", re.MULTILINE)


def cache_folder(cache_dir=None) -> Path:
    """The cache folder: `cache_dir`, else ``$HELIXDYN_CACHE``, else ``~/.cache/helixdyn``."""
    if cache_dir is not None:
        return Path(cache_dir)
    env = os.environ.get("HELIXDYN_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "helixdyn"


class DamagedEntry(Exception):
    """A cache file that must not be served (unreadable, wrong key or format, checksum or bounds failed)."""


def _module_file(name: str) -> Path | None:
    path = ROOT.joinpath(*name.split(".")[1:])
    for candidate in (path / "__init__.py", path.with_suffix(".py")):
        if candidate.is_file():
            return candidate
    return None


def imported_modules(name: str, source: str) -> set:
    """The helixdyn modules (and names that may be modules) that the source of module `name` imports."""
    package = name if _module_file(name) and _module_file(name).name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for m in _IMPORT.finditer(source):
        if m["plain"]:
            found.add(m["plain"])
            continue
        module = m["module"]
        if module.startswith("."):
            level = len(module) - len(module.lstrip("."))
            base = package.split(".")[:len(package.split(".")) - level + 1]
            module = ".".join(base + ([module.lstrip(".")] if module.lstrip(".") else []))
        found.add(module)
        names = m["names"].strip("() \n")
        found.update(f"{module}.{n.split(' as ')[0].strip()}" for n in names.split(",") if n.strip())
    return found


def source_closure(*modules: str) -> list[Path]:
    """The source files of `modules` and of every helixdyn module they import, directly or not, sorted."""
    seen: dict[str, Path] = {}
    todo = list(modules)
    while todo:
        name = todo.pop()
        path = _module_file(name) if name not in seen else None
        if path is None:
            continue
        seen[name] = path
        todo.extend(imported_modules(name, path.read_text(encoding="utf-8")))
    return sorted(set(seen.values()))


@functools.cache
def code_fingerprint(*modules: str) -> str:
    """SHA-256 of the helixdyn version and of the source closure of `modules` (see `source_closure`)."""
    from . import __version__

    h = hashlib.sha256(f"helixdyn {__version__}".encode())
    for path in source_closure(*modules):
        h.update(path.relative_to(ROOT).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def object_digest(obj) -> str:
    """SHA-256 of the repr of a frozen dataclass (a `GearPair`, an `ErrorSet`: every field, exactly)."""
    return hashlib.sha256(repr(obj).encode()).hexdigest()


def _array_bytes(values) -> bytes:
    a = np.ascontiguousarray(values)
    if a.dtype.kind in "OUS":  # text: its characters, not the pointers of an object array
        return "\x00".join(map(str, a.ravel())).encode()
    return a.tobytes()


def content_digest(ds, key: str = "") -> str:
    """SHA-256 of every variable and coordinate of `ds` (name, dtype, shape, values) and of `key`."""
    h = hashlib.sha256(key.encode())
    for name in sorted(map(str, ds.variables)):
        v = ds.variables[name]
        h.update(f"\x00{name}\x00{v.dtype.str}\x00{v.shape}\x00".encode())
        h.update(_array_bytes(v.values))
    return h.hexdigest()


def write_entry(ds, path, key: str = "") -> Path:
    """Write `ds` to `path` with its `content_digest` (attribute ``sha256``), atomically; returns the path.

    Raises `OSError` (a full disk, no permission): the previous file at `path` is then unchanged.
    """
    from .output import atomic_write_bytes, netcdf_bytes

    ds = ds.copy()
    ds.attrs["sha256"] = content_digest(ds, key)
    atomic_write_bytes(path, netcdf_bytes(ds))
    return Path(path)


def read_entry(path, key: str = ""):
    """The Dataset in `path`, loaded, after checking its ``sha256``; `DamagedEntry` with the reason otherwise."""
    import xarray as xr

    try:
        with xr.open_dataset(path, engine="h5netcdf") as f:
            ds = f.load()
    except Exception as exc:  # unreadable, truncated, not NetCDF, damaged HDF5 structure
        raise DamagedEntry(f"unreadable ({type(exc).__name__})") from None
    stored = ds.attrs.get("sha256")
    if not isinstance(stored, str):
        raise DamagedEntry("no checksum (written by an older helixdyn)")
    if content_digest(ds, key) != stored:
        raise DamagedEntry("checksum mismatch: the values were changed or damaged on disk")
    return ds


def check_bounds(name: str, values, lower: float, upper: float, unit: str) -> None:
    """`DamagedEntry` unless every value of `name` is finite and inside [lower, upper] (in `unit`)."""
    a = np.asarray(values, float)
    if a.size == 0 or not np.all(np.isfinite(a)):
        raise DamagedEntry(f"{name} has {'no' if a.size == 0 else 'non-finite'} values")
    lo, hi = float(a.min()), float(a.max())
    if lo < lower or hi > upper:
        raise DamagedEntry(f"{name} outside its physical range {lower:g} .. {upper:g} {unit} "
                           f"(found {lo:.3g} .. {hi:.3g})")
