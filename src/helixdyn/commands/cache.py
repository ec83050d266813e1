"""``helixdyn cache info|verify|clear``: what the result cache holds, whether every entry verifies, and removing
entries (all, or only the damaged and stale ones) and the temporary files of interrupted writes."""
from __future__ import annotations

import time
from pathlib import Path

from .common import print_table

#: entry kinds by file-name prefix: what they hold
KINDS = {"ltca-": "LTCA mesh excitation", "fe-": "FE compliance tables", "body-": "gear-body element stiffness"}
#: a temporary file of a cache write older than this [s] belongs to no running write
TEMPORARY_AGE = 600.0


def register(sub) -> None:
    """Add the ``cache`` command to the subparsers."""
    p = sub.add_parser("cache", help="the result cache: list, verify or clear its entries",
                       description="The result cache ($HELIXDYN_CACHE or ~/.cache/helixdyn) holds LTCA mesh "
                                   "excitations, FE compliance tables and gear-body element "
                                   "stiffnesses. Every entry carries a checksum and the "
                                   "fingerprint of the code that made it, and is verified each time it is used; "
                                   "see docs/reliability.md.")
    actions = p.add_subparsers(dest="action", required=True)
    for name, text in (("info", "the cache folder, its entries and their size"),
                       ("verify", "check every entry (checksum, physical bounds, code); exit 1 if one is damaged"),
                       ("clear", "remove every entry (or, with --stale, the damaged and stale ones) and leftover "
                                 "temporary files")):
        q = actions.add_parser(name, help=text, description=text)
        q.add_argument("--cache-dir", metavar="DIR", default=None,
                       help="cache folder (default: $HELIXDYN_CACHE or ~/.cache/helixdyn)")
        if name == "clear":
            q.add_argument("--stale", action="store_true", help="remove only damaged and stale entries")
    p.set_defaults(run=run)


def entries(folder: Path) -> list[Path]:
    """The cache entries in `folder` (files ``ltca-*.nc``, ``fe-*.nc`` and ``body-*.nc``), sorted."""
    return sorted(p for prefix in KINDS for p in folder.glob(f"{prefix}*.nc") if p.is_file())


def temporaries(folder: Path, age: float = TEMPORARY_AGE) -> list[Path]:
    """Temporary files of cache writes that were interrupted (older than `age` seconds)."""
    now = time.time()
    out = []
    for p in folder.glob(".*.tmp"):
        try:
            if p.is_file() and now - p.stat().st_mtime > age:
                out.append(p)
        except FileNotFoundError:
            continue
    return sorted(out)


def check(path: Path) -> tuple[str, str]:
    """``(state, detail)`` of one entry: ok, stale or damaged (see `result_cache.check_file`)."""
    if path.name.startswith("ltca-"):
        from ..result_cache import check_file
    elif path.name.startswith("body-"):
        from ..contact.fe.body_element import check_file
    else:
        from ..contact.fe.cache import check_file
    return check_file(path)


def run(args) -> int:
    """Run ``helixdyn cache`` with parsed arguments; returns the exit code (verify: 1 if an entry is damaged)."""
    from ..cache_entry import cache_folder

    folder = cache_folder(args.cache_dir)
    print(f"cache folder: {folder}")
    found = entries(folder) if folder.is_dir() else []
    if args.action == "info":
        rows = []
        for prefix, what in KINDS.items():
            files = [p for p in found if p.name.startswith(prefix)]
            rows.append({"kind": what, "entries": str(len(files)),
                         "size [MB]": f"{sum(p.stat().st_size for p in files) / 1e6:.1f}"})
        print_table(rows)
        leftovers = temporaries(folder) if folder.is_dir() else []
        if leftovers:
            print(f"{len(leftovers)} temporary file(s) of interrupted writes (helixdyn cache clear removes them)")
        return 0
    states = {p: check(p) for p in found} if args.action == "verify" or args.stale else {}
    if args.action == "verify":
        print_table([{"file": p.name, "state": s, "detail": d} for p, (s, d) in states.items()])
        damaged = sum(s == "damaged" for s, _ in states.values())
        stale = sum(s == "stale" for s, _ in states.values())
        print(f"{len(found)} entries: {len(found) - damaged - stale} ok, {stale} stale (never served), "
              f"{damaged} damaged (never served; helixdyn cache clear --stale removes both)")
        return 1 if damaged else 0
    doomed = [p for p in found if not args.stale or states[p][0] != "ok"]
    removed = sum(_remove(p) for p in doomed)
    temporary = sum(_remove(p) for p in temporaries(folder)) if folder.is_dir() else 0
    print(f"removed {removed} entr{'y' if removed == 1 else 'ies'}"
          + (f" ({len(found) - removed} sound entries kept)" if args.stale else "")
          + (f" and {temporary} temporary file(s)" if temporary else ""))
    return 0


def _remove(path: Path) -> bool:
    try:
        path.unlink()
        return True
    except FileNotFoundError:
        return False
