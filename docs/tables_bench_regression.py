"""Generated table of docs/benchmarks.md: each benchmark figure now next to its value of 2026-12-20 (the regression
view, see docs/doctables.py).

The baseline is bench/measurements/baseline/2026-12-20.json, which ``bench/extract_baseline.py`` reads from the git
history of docs/benchmarks.md (tests/structure/test_benchmark_baseline.py keeps it equal to that source); the
figures now come from the newest measurements file of each bench script. A figure is flagged slower when it
exceeds the baseline's high end (its range, when that day gave one) by more than the noise measured in its
own run, faster when below the low end by as much.
"""
from __future__ import annotations

import json
import re
import statistics

from doctables import MEASUREMENTS, newest_measurements, table


def _rel(values) -> float:
    """(max − min) / min of repeated runs: their noise (0 for one run)."""
    values = list(values)
    return (max(values) - min(values)) / min(values) if len(values) > 1 else 0.0


def _runs(runs, clock):
    return dict(value=statistics.median(r[clock] for r in runs), noise=_rel(r[clock] for r in runs))


def _solver(kind, *keys, what=None):
    """The figure of solver rows `keys` of bench/measurements/`kind` (the slowest when several: the baseline gave
    one range for them): their measured time, or their ratio to their floor when `what` is "×"."""
    def get(src):
        d = src[kind]
        rows = [r for r in d["rows"] if r["key"] in keys]
        if not rows:
            return dict(missing=True, file=d["file"], load=d["load"])
        if any(r["measured"] is None for r in rows):
            return dict(failed=True, file=d["file"], load=d["load"])
        value = max(r["measured"] / r["floor"] if what == "×" else r["measured"] for r in rows)
        return dict(value=value, noise=max(r["spread"] for r in rows), clock=rows[0].get("clock", "cpu"),
                    file=d["file"], load=d["load"])
    return get


def _command(name, clock, peer=False):
    def get(src):
        d = src["commands"]
        r = next((r for r in d["rows"] if r["name"] == name), None)
        if r is None:
            return dict(missing=True, file=d["file"], load=d["load"])
        out = _runs(r["runs"], clock)
        if peer:  # ours over the peer's (the coupled job over the uncoupled one)
            out = dict(value=out["value"] / _runs(r["peer"], clock)["value"], noise=out["noise"])
        return dict(out, clock=clock[:-2], file=d["file"], load=r["load"])
    return get


def _cold(process=None, ratio=None):
    """A process of the cold-start file (median wall of its runs), or one of its paired figures (its noise: the
    spread of the interleaved pairs' own figures)."""
    def get(src):
        d = src["cold_start"]
        if process:
            out = _runs(d["runs"][process], "wall_s")
        else:
            runs = d["runs"]
            pairs = zip(runs["ltca"], runs["ltca --no-figures" if "figures /" in ratio else "bare imports"])
            each = [a["wall_s"] / b["wall_s"] if "figures /" in ratio else a["wall_s"] - b["wall_s"] for a, b in pairs]
            out = dict(value=d["ratios"][ratio], noise=(max(each) - min(each)) / abs(statistics.median(each)))
        return dict(out, clock="wall", file=d["file"], load=d["load"])
    return get


def _floors(start, part):
    def get(src):
        d = src["floors"]
        r = next((r for r in d["rows"] if r["what"].startswith(start)), None)
        if r is None:
            return dict(missing=True, file=d["file"], load=d["load"])
        value = {"measured": r["measured"], "peer": r.get("peer"), "ratio": r["measured"] / (r.get("peer") or 1)}
        again = re.search(r"re-measured .* at load ([\d.]+)-([\d.]+)", r["what"])  # a row re-measured later
        load = [float(again[1]), float(again[2])] if again else d["load"]
        return dict(value=value[part], noise=0.0, clock="cpu", file=d["file"], load=load)
    return get


def _workers(workers):
    def get(src):
        d = src["workers"]
        return dict(_runs(d["rows"][0][workers], "wall_s"), clock="wall", file=d["file"], load=d["load"])
    return get


#: the baseline's key -> where the figure is now
NOW = {
    "ltca-figures": _cold("ltca"), "ltca-no-figures": _cold("ltca --no-figures"),
    "cold-figures-ratio": _cold(ratio="figures / no figures (wall)"),
    "cold-over-bare": _cold(ratio="ltca - bare imports (wall) [s]"),
    "cmd-long": _command("long-term", "wall_s"), "ltca-long": _solver("ltca", "ltca-long"),
    "cmd-hunting": _command("hunting", "wall_s"), "ltca-short": _solver("ltca", "ltca-short"),
    "cmd-coupled-ratio": _command("coupled", "cpu_s", peer=True),
    "contact-default-warm": _solver("ltca", "contact-default-warm-500", "contact-default-warm-1500", what="×"),
    "contact-default-cold": _solver("ltca", "contact-default-cold-500", "contact-default-cold-1500", what="×"),
    "contact-fine-warm": _solver("ltca", "contact-fine-warm-500", "contact-fine-warm-1500", what="×"),
    "contact-fine-cold": _solver("ltca", "contact-fine-cold-500", "contact-fine-cold-1500", what="×"),
    "ltca-stalls": _solver("ltca", "ltca-stalls", what="×"),
    "hb-short-2500": _solver("dynamics", "hb-short-2500"), "floquet-short-2500": _solver("dynamics",
                                                                                       "floquet-short-2500"),
    "hb-long-2500": _solver("dynamics", "hb-long-2500"), "hb-long-300": _solver("dynamics", "hb-long-300"),
    "floquet-long-300": _solver("dynamics", "floquet-long-300"),
    "newmark-step": _solver("dynamics", "newmark-step"), "newmark-loop": _solver("dynamics", "newmark-loop"),
    "fig8": _floors("Fig. 8 map", "measured"), "sweep-point": _floors("sweep point of a user's", "peer"),
    "sweep-point-pair-ratio": _floors("sweep point of a user's", "ratio"),
    "cmd-nonlinear": _command("nonlinear", "wall_s"), "tolerance-2": _workers("two"), "tolerance-1": _workers("one"),
    "cmd-design": _command("design", "cpu_s"), "cmd-study": _command("study", "cpu_s"),
}


#: the baseline's key -> the figures of bench/bench_pairs.py that pair it (several: the slowest of them per round,
#: as the baseline gave one range for them) and the row of bench_pairs.py that measures them
PAIRS = {
    "ltca-figures": (("ltca-figures",), "cold-start"), "ltca-no-figures": (("ltca-no-figures",), "cold-start"),
    "cold-figures-ratio": (("cold-figures-ratio",), "cold-start"), "cold-over-bare": (("cold-over-bare",),
                                                                                       "cold-start"),
    "cmd-long": (("cmd-long",), "long-term"), "ltca-long": (("ltca-long",), "ltca"),
    "cmd-hunting": (("cmd-hunting",), "hunting"), "ltca-short": (("ltca-short",), "ltca"),
    "cmd-coupled-ratio": (("cmd-coupled-ratio",), "coupled"),
    "contact-default-warm": (("contact-default-warm-500", "contact-default-warm-1500"), "contact"),
    "contact-default-cold": (("contact-default-cold-500", "contact-default-cold-1500"), "contact"),
    "contact-fine-warm": (("contact-fine-warm-500", "contact-fine-warm-1500"), "contact"),
    "contact-fine-cold": (("contact-fine-cold-500", "contact-fine-cold-1500"), "contact"),
    "ltca-stalls": (("ltca-stalls",), "stalls"),
    "hb-short-2500": (("hb-short-2500",), "hb"), "floquet-short-2500": (("floquet-short-2500",), "hb"),
    "hb-long-2500": (("hb-long-2500",), "hb"), "hb-long-300": (("hb-long-300",), "hb"),
    "floquet-long-300": (("floquet-long-300",), "hb"),
    "newmark-step": (("newmark-step",), "newmark"), "newmark-loop": (("newmark-loop",), "newmark"),
    "fig8": (("fig8",), "fig8"), "sweep-point": (("sweep-point",), "sweep-point"),
    "sweep-point-pair-ratio": (("sweep-point-pair-ratio",), "sweep-point"),
    "cmd-nonlinear": (("cmd-nonlinear",), "nonlinear"), "tolerance-2": (("tolerance-2",), "tolerance"),
    "tolerance-1": (("tolerance-1",), "tolerance"), "cmd-design": (("cmd-design",), "design"),
    "cmd-study": (("cmd-study",), "study"),
}
#: what a figure's work records that is the code's doing, not the problem's size (compared figures may differ in it)
NOT_WORK = {"iterations"}
def _size(figure: dict) -> dict:
    """The work of a paired figure that must be the same in both trees (H, DOF, positions, ...)."""
    return {k: v for k, v in figure.get("work", {}).items() if k not in NOT_WORK}


def _tree(name: str) -> str:
    """A pairs file's tree key in words."""
    return "2026-12-20 tree" if name == "baseline" else "tree now"


def _failed(failed: dict) -> str:
    """Why a row of a pairs file has no figures: the trees that failed and the end of their messages."""
    return ("failed in the " + " and the ".join(_tree(t) for t in failed) + ": "
            + "; ".join(failed.values())[-120:])


def paired(d: dict, keys, row_name: str) -> dict:
    """The pair of figures `keys` in the pairs file `d`: dict(ratios (this / baseline per round), baseline, this
    (medians), unit, noise (the ratios' spread), scale, load) or dict(missing=why)."""
    rows = d["rows"]
    row = next((r for r in rows if any(k in (r["runs"]["this"] or r["runs"]["baseline"] or [{}])[0] for k in keys)),
               None)
    if row is None:
        failed = next((r for r in rows if r["name"] == row_name and r.get("failed")), None)
        if failed is not None:
            return dict(missing=_failed(failed["failed"]))
        return dict(missing=f"not in `{d['file']}` (`python bench/bench_pairs.py --only {row_name}`)")
    if row.get("failed"):
        return dict(missing=_failed(row["failed"]))
    base, this = row["runs"]["baseline"], row["runs"]["this"]
    for tree, rs in ((_tree("baseline"), base), (_tree("this"), this)):
        errors = [r[k].get("error", "failed") for r in rs for k in keys if k in r and r[k]["value"] is None]
        if errors:
            return dict(missing=f"failed in the {tree}: {errors[0][-120:]}")
    works = [[{k: _size(r[k]) for k in keys if k in r} for r in rs] for rs in (base, this)]
    differs = ""
    if works[0][0] != works[1][0]:
        then = ", ".join(f"{k} {v}" for w in works[0][0].values() for k, v in w.items())
        now = ", ".join(f"{k} {v}" for w in works[1][0].values() for k, v in w.items())
        differs = f"{then} then; {now} now"
    b = [max(r[k]["value"] for k in keys if k in r) for r in base]
    t = [max(r[k]["value"] for k in keys if k in r) for r in this]
    ratios = [y / x for x, y in zip(b, t)]
    return dict(ratios=ratios, baseline=statistics.median(b), this=statistics.median(t),
                unit=this[0][keys[0]]["unit"], noise=_rel(ratios) if len(ratios) > 1 else 0.0,
                scale=row.get("scale", ""), load=row["load"], clock=this[0][keys[0]].get("clock", "cpu"),
                differs=differs)


def verdict(base, now) -> str:
    """slower / faster beyond the noise of the run now, else within it."""
    if now.get("missing"):
        return "**not measured now**"
    if now.get("failed"):
        return "**failed now**"
    noise = 1.0 + now["noise"]
    if now["value"] > base["high"] * noise:
        return "**slower**"
    return "faster" if now["value"] < base["low"] / noise else "within noise"


def _figure(b) -> str:
    """The baseline's row (its first words) and the figure's text in it, without Markdown code marks."""
    what = b["what"] if len(b["what"]) <= 60 else b["what"][:60].rsplit(" ", 1)[0] + " …"
    return f"{what}: “{b['text'].replace('`', '')}”".replace("`", "")


def _value(v: float, unit: str) -> str:
    return f"{v:.3g} {unit}" if unit != "×" else f"{v:.3g}×"


def _pair_cell(p) -> tuple[str, str]:
    """(the paired ratio's cell, the paired verdict) of one baseline figure."""
    if "missing" in p:
        return "no pair: " + p["missing"].replace("|", "/"), "—"
    r = p["ratios"]
    rounds = f"{len(r)} round{'s' if len(r) > 1 else ''}"
    cell = (f"{statistics.median(r):.2f} ({min(r):.2f}–{max(r):.2f}, {rounds}, {p['clock']}, load "
            f"{p['load'][0]:g}–{p['load'][1]:g})")
    if p.get("differs"):
        return cell + f"; not the same work: {p['differs']}", "not the same work"
    return cell, pair_verdict(r, p["noise"])


@table("benchmarks-regression")
def regression() -> str:
    base = json.loads((MEASUREMENTS / "baseline" / "2026-12-20.json").read_text(encoding="utf-8"))
    src = {k: newest_measurements(k) for k in ("ltca", "dynamics", "commands", "cold_start", "workers")}
    src["floors"] = newest_measurements()
    pairs_file = newest_measurements("pairs")
    path, _, commit = base["source"].partition(" at ")
    head = (f"The figures of {base['date']} read from `{path}` at {commit[:7]} by `python bench/extract_baseline.py` "
            "(`bench/measurements/baseline/2026-12-20.json`), each next to the same figure in the newest "
            "measurements file now. Slower or faster: beyond the baseline's range (when it gave one) by more than "
            "the noise measured in the run now (the relative spread of its repeats or pairs; 0 where it ran once or "
            "its file records none). The loads "
            "differ: wall times at a load above 2 are up to several times their idle value; CPU times and ratios "
            "measured in one run are the figures to compare.\n\n"
            f"The paired columns are the verdict on the code: the same figure measured on this tree and on the tree "
            f"of 2026-12-20 ({commit[:7]}) alternately in one run by `python bench/bench_pairs.py` "
            f"(`{pairs_file['file']}`, {pairs_file['date']}, commit {pairs_file['commit']}), this / that per round, "
            "median (range, rounds, clock, load during the row); slower (faster) when every round's ratio is above "
            "(below) 1 and their median is beyond 1 by more than their spread ((max − min) / min of the rounds' "
            "ratios; 0 for one round); not compared where the two trees did different work (H, DOF, steps, ...: "
            "both given). A row without a pair says why.\n\n")
    lines = ["| figure (its row on 2026-12-20) | 2026-12-20 (load) | now (load, file) | now / then | noise now | "
             "verdict | paired: this / 2026-12-20 tree | paired verdict |", "|---|---|---|---|---|---|---|---|"]
    counts, pair_counts = {}, {}
    for b in base["figures"]:
        now = NOW[b["key"]](src)
        v = verdict(b, now)
        counts[v] = counts.get(v, 0) + 1
        keys, row_name = PAIRS[b["key"]]
        cell, pv = _pair_cell(paired(pairs_file, keys, row_name))
        kind = pv if pv != "—" else "no pair"
        pair_counts[kind] = pair_counts.get(kind, 0) + 1
        then = _value(b["value"], b["unit"]) + (f" ({b['low']:g}–{b['high']:g})" if b["low"] != b["high"] else "")
        load = f"{now['load'][0]:g}–{now['load'][1]:g}"
        if now.get("failed") or now.get("missing"):
            lines.append(f"| {_figure(b)} | {then} {b['clock']} ({b['load']}) | {v.strip('*')} ({load}, "
                         f"`{now['file']}`) | — | — | {v} | {cell} | {pv} |")
            continue
        lines.append(f"| {_figure(b)} | {then} {b['clock']} ({b['load']}) | "
                     f"{_value(now['value'], b['unit'])} {now['clock']} ({load}, `{now['file']}`) | "
                     f"{now['value'] / b['value']:.2f} | {100 * now['noise']:.0f} % | {v} | {cell} | {pv} |")
    summary = ", ".join(f"{k.strip('*')} {n}" for k, n in sorted(counts.items()))
    paired_summary = ", ".join(f"{k.strip('*')} {n}" for k, n in sorted(pair_counts.items()))
    return (head + f"Of {len(base['figures'])} figures: against the figures of that day {summary}; paired "
            f"{paired_summary}.\n\n" + "\n".join(lines))


def pair_verdict(ratios, noise) -> str:
    """slower / faster when every pair says so and their median is beyond 1 by more than `noise` (the spread of
    the pairs' ratios)."""
    mid = statistics.median(ratios)
    if min(ratios) > 1 and mid > 1 + noise:
        return "**slower**"
    return "faster" if max(ratios) < 1 and mid < 1 / (1 + noise) else "within noise"


def _work(runs, key) -> str:
    w = _size(runs[0][key]) if runs else {}
    return ", ".join(f"{k} {v}" for k, v in w.items())


@table("benchmarks-pairs")
def pairs() -> str:
    d = newest_measurements("pairs")
    rows = d["rows"]
    head = (f"Measured {d['date']} by `python bench/bench_pairs.py` (`{d['file']}`): this tree ({d['commit']}) and the "
            f"tree of 2026-12-20 ({d['baseline'][:7]}, the one the baseline above is read from) alternately in fresh "
            f"processes; 1-minute load {d['load'][0]:g} before and {d['load'][1]:g} after, {d['machine']}. "
            "In-process figures: CPU time on one BLAS thread, the best of a few calls per process; commands: CPU of "
            "the process and every process under it. A figure is slower (faster) when every pair says so and the "
            "pairs' median ratio is beyond 1 by more than the spread of the pairs' ratios; a figure whose work "
            "differs between the trees (H, DOF, positions, ...) is not compared.\n\n")
    lines = ["| row | figure | work then / now | 2026-12-20 tree | this tree | this / that, median (range) | rounds | "
             "spread | verdict |", "|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        base, this = row["runs"]["baseline"], row["runs"]["this"]
        name = row["name"] + (f" ({row['scale']})" if row.get("scale") else "")
        for tree, message in row.get("failed", {}).items():
            lines.append(f"| {name} | — | — | — | — | — | — | — | **failed in the "
                         f"{_tree(tree)}**: {message[-120:]} |")
        if not base or not this:
            continue
        for key in this[0]:
            b, t = [r[key]["value"] for r in base], [r[key]["value"] for r in this]
            if None in b or None in t:
                error = next(r[key].get("error", "") for r in base + this if r[key]["value"] is None)
                tree = "2026-12-20 tree" if None in b else "tree now"
                lines.append(f"| {name} | {key} | {_work(base, key) or '—'} | — | — | — | — | — | **failed in the "
                             f"{tree}**: {error[-120:]} |")
                continue
            unit, ratios = this[0][key]["unit"], [y / x for x, y in zip(b, t)]
            wb, wt = _work(base, key), _work(this, key)
            noise = _rel(ratios) if len(ratios) > 1 else 0.0
            v = pair_verdict(ratios, noise) if wb == wt else "not the same work"
            work = wt if wb == wt else f"{wb} / {wt}"
            lines.append(f"| {name} | {key} | {work or '—'} | {statistics.median(b):.3g} {unit} | "
                         f"{statistics.median(t):.3g} {unit} | {statistics.median(ratios):.2f} ({min(ratios):.2f}–"
                         f"{max(ratios):.2f}) | {len(ratios)} | {100 * noise:.0f} % | {v} |")
    return head + "\n".join(lines)
