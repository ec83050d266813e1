"""``helixdyn compliance build|info [CASE]``: precompute or inspect the cached FE flank-compliance tables."""
from __future__ import annotations

from .common import add_case_argument, print_table


def register(sub) -> None:
    """Add the ``compliance`` command to the subparsers."""
    p = sub.add_parser("compliance", help="FE flank-compliance tables: build the cache or show what is cached")
    actions = p.add_subparsers(dest="action", required=True)
    for name, helptext in (("build", "build (or verify) the FE tables of the case's gears"),
                           ("info", "show the cache folder, the case's table files and every cached table")):
        q = actions.add_parser(name, help=helptext)
        add_case_argument(q)
        q.add_argument("--resolution", choices=("coarse", "default", "fine"), default=None,
                       help="FE mesh resolution (default: the case's ltca.fe_resolution)")
        q.add_argument("--cache-dir", default=None, help="cache folder (default: $HELIXDYN_CACHE or ~/.cache/helixdyn)")
        if name == "build":
            q.add_argument("--force", action="store_true", help="rebuild even if a valid table is cached")
            q.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def _resolution(args, case) -> str:
    return args.resolution or case.ltca.model.fe_resolution or "default"


def run(args) -> int:
    """Run ``helixdyn compliance`` with parsed arguments; returns the exit code."""
    from ..cache_entry import DamagedEntry, cache_folder
    from ..case import load_case
    from ..contact.fe import cache
    from ..contact.fe.mesh import resolution_named
    from ..contact.fe.tables import key_hash, table_key

    case = load_case(args.case)
    pair = case.pair
    res = _resolution(args, case)
    folder = cache_folder(args.cache_dir)
    if args.action == "build":
        from .fe import fe_tables
        for role, path, seconds, state in fe_tables(pair, res, cache_dir=args.cache_dir, force=args.force,
                                                    quiet=args.quiet, body=case.ltca.model.gear_body == "elastic"):
            print(f"{role}: {path} ({state}, {seconds:.1f} s)")
        return 0
    print(f"cache folder: {folder}")
    rows = []
    from ..contact.fe.compliance import table_gear
    body = case.ltca.model.gear_body == "elastic"
    for name, gear in (("pinion", pair.pinion), ("wheel", pair.wheel)):
        gear = table_gear(gear, body)
        path = cache.cache_path(pair, gear, res, args.cache_dir)
        state = "missing"
        if path.exists():
            try:
                cache.load_tables(path, table_key(pair, gear, resolution_named(res)))
                state = "valid"
            except DamagedEntry as exc:
                state = f"invalid ({exc})"
        rows.append({"gear": name, "resolution": res, "file": path.name, "state": state})
    print(f"\ncase {case.name}:")
    print_table(rows)
    entries = cache.cached_entries(args.cache_dir)
    print(f"\n{len(entries)} cached table file(s):")
    listing = []
    for path, key, size, problem in entries:
        if key is None:
            listing.append({"file": path.name, "teeth": "?", "module [mm]": "?", "helix [deg]": "?",
                            "resolution": "?", "size [MB]": f"{size / 1e6:.1f}", "note": problem or "no key"})
            continue
        import math
        note = "" if key_hash(key) == path.stem[3:] or path.stem[3:] == key_hash(key)[:16] else "name/key mismatch"
        listing.append({"file": path.name, "teeth": str(key.get("teeth")),
                        "module [mm]": f"{1e3 * key.get('normal_module', 0):.3f}",
                        "helix [deg]": f"{math.degrees(key.get('helix_angle', 0)):.2f}",
                        "resolution": str(key.get("resolution", {}).get("name")),
                        "size [MB]": f"{size / 1e6:.1f}", "note": note})
    print_table(listing)
    return 0
