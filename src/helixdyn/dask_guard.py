"""Keep dask (and the duck-array modules that import it) out of commands that do not use them.

When dask is installed, xarray imports ``dask.array`` the first time it builds any variable (to learn the dask
array type), ``dask`` whenever it asks whether an array is a dask collection, and ``dask.distributed`` in every
``to_netcdf`` (to learn the scheduler): 0.5–1 s of a ``helixdyn ltca`` that never touches dask. No dask object
can exist before dask has been imported, so `defer_dask` gives xarray a record of the dask module and a
collection test that answer from what is imported *now*: "no dask" until some code (a sweep on workers)
imports dask itself, xarray's own answers after. Called before xarray is imported, it imports nothing: the
deferral is made right after xarray's own import, wherever that happens (a command imports xarray when it first
needs it, and ``helixdyn ltca`` forks its figure worker before that). `netcdf_store_bytes`
writes a NetCDF file through xarray's h5netcdf store without asking for the dask scheduler.
"""
from __future__ import annotations

import importlib.util
import io
import sys

__all__ = ["defer_dask", "netcdf_store_bytes"]


#: duck-array modules xarray looks up whenever it builds a variable: (module, the module that defines the array
#: type, the type's name). An array of one of them cannot exist before its module is imported, so the answer "not
#: available" is right until then. Pint is here because it imports dask itself (pint.compat), so a user with pint
#: installed (ROSS needs it) paid dask's import in every `helixdyn ltca`.
DUCK_ARRAYS = (("dask", "dask.array", "Array"), ("pint", "pint", "Quantity"), ("cupy", "cupy", "ndarray"),
               ("sparse", "sparse", "SparseArray"), ("cubed", "cubed", "Array"))


class _WhenImported:
    """Stands in xarray's cache of duck-array modules for one of `DUCK_ARRAYS`; every answer is read from
    ``sys.modules``."""

    def __init__(self, name: str, holder: str, type_name: str):
        self.name, self.holder, self.type_name = name, holder, type_name

    @property
    def module(self):
        return sys.modules.get(self.name) if self.holder in sys.modules else None

    @property
    def available(self) -> bool:
        return self.module is not None

    @property
    def type(self) -> tuple:
        holder = sys.modules.get(self.holder) if self.available else None
        return (getattr(holder, self.type_name),) if holder is not None else ()

    @property
    def version(self):
        from packaging.version import Version
        return Version(self.module.__version__ if self.available else "0.0.0")


def defer_dask() -> None:
    """Stop xarray from importing dask until something else has (idempotent; no-op when xarray has already
    looked dask up, or its internals differ from the ones this was written against). Before xarray is imported
    this imports nothing: the deferral is made when xarray's import has run (`_AfterImport`)."""
    if "xarray" in sys.modules:
        _defer_in_xarray()
    elif not any(isinstance(f, _AfterImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _AfterImport("xarray", _defer_in_xarray))


class _AfterImport:
    """A finder of ``sys.meta_path`` that finds nothing itself: on the first import of the module `name` it leaves
    the list, lets the other finders find the module and runs `then()` right after the module has executed (before
    the ``import`` statement returns)."""

    def __init__(self, name: str, then):
        self.name, self.then = name, then

    def find_spec(self, fullname, path=None, target=None):
        if fullname != self.name:
            return None
        if self in sys.meta_path:
            sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        if spec is not None and spec.loader is not None and hasattr(spec.loader, "exec_module"):
            spec.loader = _ThenLoader(spec.loader, self.then)
        return spec


class _ThenLoader:
    """`loader` (every attribute its own), with `then()` run after it has executed a module. (Neither class
    derives from `importlib.abc`, whose import costs each command ~15 ms: the import system asks for the methods.)"""

    def __init__(self, loader, then):
        self._loader, self._then = loader, then

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module):
        self._loader.exec_module(module)
        self._then()

    def __getattr__(self, name):
        return getattr(self._loader, name)


def _defer_in_xarray() -> None:
    """`defer_dask` in an imported xarray."""
    try:
        from xarray.namedarray import pycompat
    except ImportError:
        return
    if "dask" in sys.modules:
        return
    cache = getattr(pycompat, "_cached_duck_array_modules", None)
    if isinstance(cache, dict):
        for name, holder, type_name in DUCK_ARRAYS:
            if name not in cache and name not in sys.modules:
                cache[name] = _WhenImported(name, holder, type_name)
    from xarray.namedarray import utils
    original = getattr(utils, "is_dask_collection", None)
    if original is not None and not getattr(original, "_helixdyn_deferred", False):
        def is_dask_collection(x) -> bool:
            return "dask" in sys.modules and original(x)
        is_dask_collection._helixdyn_deferred = True
        utils.is_dask_collection = is_dask_collection


def netcdf_store_bytes(ds, encoding: dict | None = None) -> bytes:
    """`ds` (no dask-backed variables) as the bytes of a NetCDF4 file, built in memory through xarray's h5netcdf
    store: the same file as ``ds.to_netcdf(engine="h5netcdf", encoding=encoding)`` without importing
    ``dask.distributed``, with h5netcdf's path lookups memoized (`helixdyn.lookup_memo`)."""
    import h5netcdf
    from xarray.backends import H5NetCDFStore

    from .lookup_memo import memoized_lookups
    buffer = io.BytesIO()
    nc_file = h5netcdf.File(buffer, "w")
    store = H5NetCDFStore(nc_file, mode="w")
    try:
        with memoized_lookups(nc_file):
            ds.dump_to_store(store, encoding=encoding or {})
    finally:
        store.close()
    return buffer.getvalue()
