"""Atomic result writing.

``output_folder(path)`` checks and locks the target folder first (a bad location is a one-line error before any
work; a second run into the same folder is refused while the first holds it: `helixdyn.folder_lock`), cleans
what a killed run left there, stages every file in a hidden temporary folder inside the target and moves each
one into place only when the whole run succeeded, removes what the previous run in that folder wrote and this
one did not, then moves ``run.json`` in last as the completion marker (with each file's SHA-256). A run that
fails — an error, Ctrl-C, a full disk — leaves the target folder as it was: no half-written file that looks
complete; `run_file` accepts a file as input only with its ``run.json``.
"""
from __future__ import annotations

import contextlib
import datetime
import errno
import json
import os
import shutil
import tempfile
from pathlib import Path

from .errors import InputError, WriteError
from .folder_lock import FolderLock


class OutputFolder:
    """The staging folder of one run (see `output_folder`): files written here are moved in on success."""

    def __init__(self, target: Path, staging: Path):
        self.target = target
        self.staging = staging
        self.files: list[str] = []
        self.manifest: dict = {}

    def path(self, name: str) -> Path:
        """Staging path for a file the caller writes itself; it is moved in on success."""
        self.files.append(name)
        return self.staging / name

    def write_dataset(self, ds, name: str, encoding: dict | None = None) -> None:
        """Write an xarray Dataset as NetCDF (h5netcdf), built in memory first (`netcdf_bytes`); `encoding` per
        variable as xarray takes it (``{"point_load": {"dtype": "float32", "zlib": True}}``)."""
        self.path(name).write_bytes(netcdf_bytes(ds, encoding))

    def savefig(self, fig, name: str, dpi: int = 130) -> None:
        """Save a matplotlib Figure."""
        fig.savefig(self.path(name), dpi=dpi, bbox_inches="tight")

    def write_text(self, name: str, text: str) -> None:
        """Write a UTF-8 text file."""
        self.path(name).write_text(text, encoding="utf-8")


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside `path`; on success it replaces `path` atomically, on failure it is removed.

    Parameters
    ----------
    path : path-like
        The file to write (its folder is created).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "x.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("done")
    >>> target.read_text()
    'done'
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        yield Path(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


def netcdf_bytes(ds, encoding: dict | None = None) -> bytes:
    """`ds` as the bytes of a NetCDF4 file (h5netcdf), built in memory.

    HDF5 never writes to the disk itself: a full disk is then an `OSError` of a plain write, which helixdyn
    reports in one line, instead of a crash inside the HDF5 library (seen as a segmentation fault)."""
    if any(v.chunks is not None for v in ds.variables.values()):  # dask-backed: xarray's own writer
        return bytes(ds.to_netcdf(engine="h5netcdf", encoding=encoding or None))
    from .dask_guard import netcdf_store_bytes
    return netcdf_store_bytes(ds, encoding)


def atomic_write_bytes(path, data: bytes) -> None:
    """Write `data` to `path` atomically (see `atomic_path`)."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def os_reason(exc: OSError) -> str:
    """What went wrong, in words (``no space left on the device``)."""
    names = {errno.EACCES: "permission denied", errno.EPERM: "not permitted", errno.EROFS: "read-only file system",
             errno.ENOENT: "no such folder (and it cannot be created there)", errno.ENOTDIR: "a parent is a file",
             errno.EEXIST: "a file of that name exists", errno.ENOSPC: "no space left on the device"}
    return names.get(exc.errno, exc.strerror or str(exc) or type(exc).__name__)


def claim_folder(target, command: str = "") -> tuple[FolderLock, list[Path]]:
    """Create `target` (and its parents) and lock it, or raise a one-line `InputError` (field ``out``).

    Holding the lock, it removes what an earlier run that was killed left in the folder (its staging folders
    and temporary files: no run can be writing them now). Returns the lock and the folders that were created
    (removed again if the run fails and leaves them empty).
    """
    target = Path(target)
    if target.exists() and not target.is_dir():
        raise InputError("out", f"{target} is a file, not a folder")
    created = []
    for parent in reversed([target, *target.parents]):
        if not parent.exists():
            created.append(parent)
    try:
        target.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise InputError("out", f"cannot create the folder {target}: a file is in the way") from None
    except OSError as exc:
        raise InputError("out", f"cannot create the folder {target}: {os_reason(exc)}") from None
    lock = FolderLock(target, command)
    try:
        lock.acquire()
        remove_leftovers(target)
        probe = tempfile.NamedTemporaryFile(dir=target, prefix=".write-test-", delete=True)
        probe.close()
    except OSError as exc:
        lock.release()
        _remove_empty(created)
        raise InputError("out", f"cannot write into {target}: {os_reason(exc)}") from None
    except InputError:
        _remove_empty(created)
        raise
    return lock, created


def remove_leftovers(folder: Path) -> list[str]:
    """Remove the staging folders and temporary files of earlier runs in `folder` that were killed; call it only
    while holding the folder's lock. Returns their names."""
    gone = []
    for path in folder.iterdir():
        name = path.name
        if name.startswith(".staging-") and path.is_dir():
            shutil.rmtree(path, ignore_errors=True)
        elif name.startswith((".write-test-", ".run.json.")) or (name.startswith(".") and name.endswith(".tmp")):
            with contextlib.suppress(OSError):
                path.unlink()
        else:
            continue
        gone.append(name)
    return gone


def _remove_empty(folders) -> None:
    for folder in reversed(folders):
        with contextlib.suppress(OSError):
            folder.rmdir()


def _write_error(exc: OSError, target: Path) -> WriteError:
    what = f" ({Path(exc.filename).name})" if exc.filename else ""
    return WriteError(f"cannot write the results into {target}{what}: {os_reason(exc)}; nothing of this run was "
                      f"kept and the previous results there are unchanged")


@contextlib.contextmanager
def output_folder(target, manifest: dict | None = None, command: str = ""):
    """Context manager yielding an `OutputFolder`; files appear in `target` only if the block succeeds.

    Entering checks that `target` can be written and locks it (`InputError` with field ``out`` otherwise), so
    put the computation inside the block: a bad location fails before any work and a second run into the same
    folder fails while the first one holds it. On success ``run.json`` is written into the staging folder first
    — the files with their SHA-256, the time and `manifest` (extended through ``out.manifest``) — then the old
    ``run.json`` is removed, every staged file moved in, the files of the previous run that this run did not
    write again removed (no stale figure beside new results) and the new ``run.json`` moved in last. A write
    that fails (a full disk, `OSError` on a staged file) raises `WriteError`: one line, the previous results
    unchanged. A folder without ``run.json`` is never a complete result (`run_file`).
    """
    target = Path(target)
    lock, created = claim_folder(target, command)
    ok = False
    try:
        staging = Path(tempfile.mkdtemp(dir=target, prefix=".staging-"))
        out = OutputFolder(target, staging)
        out.manifest.update(manifest or {})
        try:
            try:
                yield out
                info = {"files": out.files, "finished": datetime.datetime.now(datetime.UTC).isoformat(),
                        "sha256": {name: file_digest(staging / name) for name in out.files}}
                info.update(out.manifest)
                (staging / "run.json").write_bytes(json.dumps(info, indent=2, default=str).encode())
            except OSError as exc:
                if exc.errno in _FULL or (exc.filename and Path(exc.filename).parent == staging):
                    raise _write_error(exc, target) from None
                raise
            _commit(target, staging, out.files)
            ok = True
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    finally:
        lock.release()
        if not ok:
            _remove_empty(created)


#: errors of a full disk or quota, or of a file too large for the file system
_FULL = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG}


def _commit(target: Path, staging: Path, files: list) -> None:
    """Move the staged files and then run.json into `target` (renames only: nothing is written any more)."""
    marker = target / "run.json"
    previous = _previous_files(marker)
    with contextlib.suppress(FileNotFoundError):
        marker.unlink()  # the old marker goes first: a crash mid-move leaves no false marker
    for name in files:
        os.replace(staging / name, target / name)
    for name in previous - set(files):
        stale = target / name
        if stale.parent == target and stale.is_file():
            stale.unlink()
    with open(staging / "run.json", "rb+") as f:
        os.fsync(f.fileno())
    os.replace(staging / "run.json", marker)


def file_digest(path) -> str:
    """SHA-256 of a file's bytes (hex)."""
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def run_file(path, field: str, commands=None) -> dict:
    """The ``run.json`` of the run that wrote `path`, after checking that `path` is a complete result of it.

    A file is accepted as input only when the ``run.json`` beside it exists (the run finished), lists it, holds
    its SHA-256 and that checksum matches, and (if `commands` is given) was written by one of `commands`.
    Otherwise a one-line `InputError` naming `field` says what is wrong.
    """
    path = Path(path)
    marker = path.parent / "run.json"
    if not path.is_file():
        raise InputError(field, f"file not found: {path}")
    try:
        info = json.loads(marker.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(field, f"{path} is not the result of a finished helixdyn run (no run.json beside it): "
                                f"the run that wrote it did not finish, or it was written outside helixdyn") from None
    except (OSError, ValueError):
        raise InputError(field, f"{marker} is not readable JSON: the run folder is damaged") from None
    if not isinstance(info, dict) or path.name not in (info.get("files") or ()):
        raise InputError(field, f"{path} is not listed in {marker}: not a result of that run")
    if commands is not None and info.get("command") not in commands:
        raise InputError(field, f"{path} was written by helixdyn {info.get('command')}, not by "
                                f"{' or '.join(commands)}")
    expected = (info.get("sha256") or {}).get(path.name)
    if expected is None:
        raise InputError(field, f"{marker} holds no checksum of {path.name} (written by an older helixdyn): "
                                f"run the command again")
    if file_digest(path) != expected:
        raise InputError(field, f"{path} does not match the checksum in {marker}: it was changed or damaged "
                                f"after the run")
    return info


def _previous_files(marker: Path) -> set:
    """The file names a previous run listed in its run.json (only plain names: nothing outside the folder)."""
    try:
        files = json.loads(marker.read_text()).get("files", [])
    except (OSError, ValueError, AttributeError):
        return set()
    return {f for f in files if isinstance(f, str) and f and "/" not in f and f not in ("run.json", "..", ".")}
