"""``helixdyn init [PATH]``: write the documented example case file (default ``my_case.toml``) to edit;
``helixdyn init --measurement [PATH]``: an annotated example measurement (default ``my_measurement.toml``)."""
from __future__ import annotations


def register(sub) -> None:
    """Add the ``init`` command to the subparsers."""
    p = sub.add_parser("init", help="write a documented example case file to start from (default my_case.toml)",
                       description="Write the annotated example case (a helical pair with an ISO 1328 grade-6 error "
                                   "set and a gear–shaft–bearing model) to PATH, to edit and run with "
                                   "'helixdyn ltca PATH'. Every key is documented in docs/case-file.md.")
    p.add_argument("path", nargs="?", default=None,
                   help="file to write (default: my_case.toml, with --measurement my_measurement.toml)")
    p.add_argument("--measurement", action="store_true",
                   help="write an annotated example gear measurement instead (a TOML header and its CSV files: the "
                        "yuan2018 pinion as measured, docs/measurement.md)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(run=run)


def run(args) -> int:
    """Run ``helixdyn init``: write the example case; returns the exit code."""
    from importlib import resources
    from pathlib import Path

    from ..errors import InputError
    from ..output import atomic_write_bytes

    if args.measurement:
        return _measurement(Path(args.path or "my_measurement.toml"), args.force)
    path = Path(args.path or "my_case.toml")
    if path.is_dir():
        raise InputError("path", f"{path} is a folder; give a file name such as {path / 'my_case.toml'}")
    if path.exists() and not args.force:
        raise InputError("path", f"{path} exists; choose another name or add --force to overwrite it")
    text = resources.files("helixdyn.cases").joinpath("example.toml").read_bytes()
    try:
        atomic_write_bytes(path, text)
    except OSError as exc:
        raise InputError("path", f"cannot write {path}: {exc.strerror or exc}") from None
    print(f"wrote {path} (the example case; edit it, then run: helixdyn ltca {path})")
    return 0


def _measurement(path, force: bool) -> int:
    """Write the shipped example measurement of the pinion as `path` (and ``<stem>-<kind>.csv`` beside it)."""
    from ..errors import InputError
    from ..measurement import example_measurement, read_measurement, write_measurement
    from ..measurement.example import COMMENTS
    from ..measurement.writer import data_files

    if path.suffix != ".toml":
        raise InputError("path", f"a measurement header is a .toml file, got {path}")
    if path.is_dir():
        raise InputError("path", f"{path} is a folder; give a file name such as {path / 'my_measurement.toml'}")
    m = read_measurement(example_measurement("pinion"))
    files = [path] + [path.parent / f"{path.stem}-{kind}.csv" for kind in data_files(m)]
    existing = [str(f) for f in files if f.exists()]
    if existing and not force:
        raise InputError("path", f"{', '.join(existing)} exist(s); choose another name or add --force to overwrite")
    try:
        write_measurement(m, path, COMMENTS)
    except OSError as exc:
        raise InputError("path", f"cannot write {path}: {exc.strerror or exc}") from None
    print(f"wrote {path} and {', '.join(f.name for f in files[1:])} (an example measurement; inspect it with: "
          f"helixdyn inspect {path})")
    return 0
