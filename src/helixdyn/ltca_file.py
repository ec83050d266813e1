"""The ``ltca.nc`` file: which fields it holds (``--fields``), how it stores them, and its size before the run.

The mesh quantities (k_m, LSTE, LCME, face load, ... — one value per position or per torque) are stored as
computed, in double precision, so every summary number read back from the file is the one the run printed. The
per-contact-point fields (load, load intensity, separation, roll distances: positions × lines × face slices) are
most of the file over a long cycle; they are stored in single precision (7 significant digits, far below the
solver's tolerance and the resolution of the contact grid) with the HDF5 shuffle filter and zlib, or left out
with ``--fields mesh``.
"""
from __future__ import annotations

#: the choices of ``helixdyn ltca --fields``
FIELDS = ("all", "mesh")
#: the dimensions that make a field a per-contact-point field
POINT_DIMS = ("line", "face")
#: zlib level of the per-point fields (4: within a few per cent of level 9's size, about twice as fast)
COMPRESSION_LEVEL = 4
#: per-point fields of ``helixdyn ltca``: per torque (load, load intensity) and per position (the others)
TORQUE_POINT_FIELDS, POSITION_POINT_FIELDS = 2, 3
#: stored size of a per-point value over its float64 size (float32, shuffle, zlib): 0.077 measured on the
#: automotive case's hunting cycle (33 232 positions x 4 lines x 30 slices; load 0.099, separation 0.178, roll
#: distances 0.004); rounded up for the estimate
STORED_SHARE = 0.1
#: HDF5 metadata and attributes of an LTCA file [bytes] (about 60 kB measured on small runs)
OVERHEAD = 55e3


def point_fields(ds) -> list[str]:
    """The variables of `ds` with a contact-point dimension (line and face slice)."""
    return [name for name, var in ds.data_vars.items() if set(POINT_DIMS) <= set(var.dims)]


def select_fields(ds, fields: str = "all"):
    """`ds` with the fields ``--fields`` asks for: ``all``, or ``mesh`` (the per-point fields dropped; the file
    records which in its ``fields`` attribute)."""
    if fields not in FIELDS:
        from .errors import InputError
        raise InputError("--fields", f"must be one of {', '.join(FIELDS)}, got {fields!r}")
    dropped = point_fields(ds) if fields == "mesh" else []
    out = ds.drop_vars(dropped)
    out.attrs["fields"] = fields if not dropped else f"mesh (left out: {', '.join(dropped)})"
    return out


def compact_encoding(ds) -> dict:
    """The NetCDF encoding of an LTCA dataset: per-point float fields in single precision, shuffled and
    compressed; everything else as it is."""
    encoding = {}
    for name in point_fields(ds):
        var = ds[name]
        if var.dtype.kind == "f":
            encoding[name] = {"dtype": "float32", "zlib": True, "complevel": COMPRESSION_LEVEL, "shuffle": True}
        elif var.dtype.kind in "iu":
            encoding[name] = {"zlib": True, "complevel": COMPRESSION_LEVEL, "shuffle": True}
    return encoding


def file_bytes(positions: int, lines: int, points_per_line: int, torques: int, fields: str = "all") -> float:
    """Expected size of ``ltca.nc`` [bytes]: the metadata, the mesh quantities (~12 float64 per position and
    torque) plus, with ``all``, the per-point fields at their measured stored share (`STORED_SHARE`)."""
    mesh = OVERHEAD + 8.0 * positions * (12 * torques + 4) + 8.0 * positions * lines * 2
    if fields == "mesh":
        return mesh
    points = positions * lines * points_per_line * (TORQUE_POINT_FIELDS * torques + POSITION_POINT_FIELDS)
    return mesh + 8.0 * points * STORED_SHARE


def format_bytes(size: float) -> str:
    """'164 MB', '12.5 MB', '850 kB'."""
    if size >= 100e6:
        return f"{size / 1e6:.0f} MB"
    if size >= 1e6:
        return f"{size / 1e6:.1f} MB"
    return f"{size / 1e3:.0f} kB"
