"""A memo of the HDF5 path lookups of one NetCDF write.

h5netcdf keeps no h5py objects: every time it needs a variable's or a dimension's dataset (its dtype, its
length, whether it is unlimited, its attributes) it looks the path up in the file again, and each lookup builds
new h5py objects — about 1200 lookups, ~40 % of the CPU of writing ``ltca.nc``'s 27 variables. `memoized_lookups`
hands h5netcdf a file whose ``file[path]`` answers a path it has looked up before with the same h5py object, and
forgets every answer as soon as a group creates or deletes anything (h5netcdf replaces a dimension's placeholder
by the coordinate variable of the same name), so an answer is never a stale object and no h5py object stays open
across a change of the file (which would change the bytes HDF5 writes). The file written is the same, byte for
byte (tests/unit/test_netcdf_write.py); the write costs about half the CPU.
"""
from __future__ import annotations

import contextlib


class _Memo:
    """Stands in the h5py File for h5netcdf: string lookups answered from `cache`; all else is the file's."""

    def __init__(self, h5file):
        self._file = h5file
        self._cache: dict = {}

    def __getitem__(self, key):
        if not isinstance(key, str):
            return self._file[key]
        found = self._cache.get(key)  # h5netcdf spells each path one way: no normalising needed
        if found is None:
            found = self._file[key]
            if hasattr(found, "create_dataset"):  # a group: it must tell the memo when it changes
                found = _Group(found, self._cache)
            self._cache[key] = found
        return found

    def __getattr__(self, name):
        return getattr(self._file, name)


class _Group:
    """An h5py Group whose changes (create a dataset or a group, delete a link) clear the memo."""

    def __init__(self, group, cache: dict):
        self._group, self._cache = group, cache

    def create_dataset(self, *args, **kwargs):
        self._cache.clear()
        return self._group.create_dataset(*args, **kwargs)

    def create_group(self, *args, **kwargs):
        self._cache.clear()
        return self._group.create_group(*args, **kwargs)

    def __delitem__(self, key):
        self._cache.clear()
        del self._group[key]

    def __getitem__(self, key):
        return self._group[key]

    def __contains__(self, key):
        return key in self._group

    def __iter__(self):
        return iter(self._group)

    def __len__(self):
        return len(self._group)

    def __getattr__(self, name):
        return getattr(self._group, name)


@contextlib.contextmanager
def memoized_lookups(nc_file):
    """Within the block, `nc_file` (an open ``h5netcdf.File``) looks paths up through a `_Memo` of its h5py
    file; it gets its own file back after (also when the block fails). A no-op when h5netcdf's internals differ
    from the ones this was written against (its private ``_File__h5file``)."""
    attribute = "_File__h5file"
    h5file = getattr(nc_file, attribute, None)
    if h5file is None:
        yield nc_file
        return
    setattr(nc_file, attribute, _Memo(h5file))
    try:
        yield nc_file
    finally:
        setattr(nc_file, attribute, h5file)
