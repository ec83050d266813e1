"""The regression view's baseline (bench/measurements/baseline/2026-12-20.json) says what its source says: the
figures of docs/benchmarks.md in git history, read by bench/extract_baseline.py; and every figure has a place in
the measurements now (docs/tables_bench_regression.py). The table itself is kept current by test_doc_tables."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT / "docs"))
import doctables  # noqa: E402
import extract_baseline  # noqa: E402

doctables.load_generators()
regression = sys.modules["doctables_tables_bench_regression"]


def _source():
    try:
        return extract_baseline.git_text()
    except (OSError, subprocess.CalledProcessError):
        pytest.skip(f"git history without {extract_baseline.COMMIT[:7]} (a shallow clone): the source is not here")


def test_the_baseline_file_is_what_git_history_gives():
    data = json.loads(extract_baseline.OUT.read_text(encoding="utf-8"))
    assert data == extract_baseline.extract(_source())


def test_each_baseline_figure_is_the_number_its_row_prints():
    text = _source()
    rows = {r[0]: r[2] for r in extract_baseline.table_rows(text)}
    for f in json.loads(extract_baseline.OUT.read_text(encoding="utf-8"))["figures"]:
        assert f["text"] in rows[f["what"]], f["key"]
        assert f["low"] <= f["value"] <= f["high"], f["key"]
        printed = [float(t) for t in doctables.NUMBER.findall(f["text"])]
        assert any(abs(p - f["value"]) < 1e-9 for p in printed) or f["low"] != f["high"], f["key"]


def test_a_row_missing_from_the_source_is_an_error_not_a_guess():
    text = _source()
    broken = text.replace("| default short-term set, solve only |", "| renamed row |")
    with pytest.raises(ValueError, match="ltca-short: 0 rows"):
        extract_baseline.extract(broken)


def test_every_baseline_figure_has_a_figure_now():
    keys = [f["key"] for f in json.loads(extract_baseline.OUT.read_text(encoding="utf-8"))["figures"]]
    assert sorted(keys) == sorted(regression.NOW)


def test_verdict_is_slower_only_beyond_the_range_and_the_noise():
    base = dict(low=5.8, high=7.9)
    assert regression.verdict(base, dict(value=8.5, noise=0.1)) == "within noise"
    assert regression.verdict(base, dict(value=8.8, noise=0.1)) == "**slower**"
    assert regression.verdict(base, dict(value=5.0, noise=0.1)) == "faster"
    assert regression.verdict(base, dict(value=5.5, noise=0.1)) == "within noise"
    assert regression.verdict(base, dict(failed=True)) == "**failed now**"
    assert regression.verdict(base, dict(missing=True)) == "**not measured now**"


def test_a_pair_is_slower_only_when_every_round_is_and_beyond_the_spread():
    assert regression.pair_verdict([1.3, 1.4, 1.2], 0.1) == "**slower**"
    assert regression.pair_verdict([1.3, 0.98, 1.4], 0.1) == "within noise"  # one round says otherwise
    assert regression.pair_verdict([1.05, 1.06, 1.07], 0.1) == "within noise"  # inside the baseline's spread
    assert regression.pair_verdict([0.7, 0.8, 0.75], 0.1) == "faster"


def test_every_baseline_figure_has_a_row_of_the_paired_run():
    sys.path.insert(0, str(ROOT / "bench"))
    import bench_pairs
    keys = [f["key"] for f in json.loads(extract_baseline.OUT.read_text(encoding="utf-8"))["figures"]]
    assert sorted(keys) == sorted(regression.PAIRS)
    assert {row for _, row in regression.PAIRS.values()} <= set(bench_pairs.ROWS)


def _pairs_file(base, this, work_then=None, work_now=None, failed=None):
    def runs(values, work):
        return [{"hb-long-300": dict(value=v, unit="ms", clock="cpu", work=work or {})} for v in values]
    return dict(file="pairs.json", rows=[dict(name="hb", scale="", load=[1.0, 1.2], failed=failed or {},
                                              runs={"baseline": runs(base, work_then), "this": runs(this, work_now)})])


def test_a_paired_figure_is_this_tree_over_that_one_per_round():
    p = regression.paired(_pairs_file([100, 110, 90], [130, 140, 120]), ("hb-long-300",), "hb")
    assert p["ratios"] == [1.3, 140 / 110, 120 / 90]
    assert regression._pair_cell(p)[1] == "**slower**"
    p = regression.paired(_pairs_file([100, 100], [101, 130]), ("hb-long-300",), "hb")
    assert regression._pair_cell(p)[1] == "within noise"  # 1.155 median, but a spread of 29 %


def test_a_pair_of_different_work_is_not_compared_and_a_failed_tree_is_no_pair():
    p = regression.paired(_pairs_file([1], [2], {"harmonics": 399}, {"harmonics": 798}), ("hb-long-300",), "hb")
    cell, v = regression._pair_cell(p)
    assert v == "not the same work" and "399" in cell and "798" in cell
    p = regression.paired(_pairs_file([], [2], failed={"baseline": "no module named x"}), ("hb-long-300",), "hb")
    assert p["missing"].startswith("failed in the 2026-12-20 tree") and "no module named x" in p["missing"]
    p = regression.paired(_pairs_file([1], [2]), ("fig8",), "fig8")
    assert p["missing"].startswith("not in `pairs.json`")
    p = regression.paired(_pairs_file([None], [2]), ("hb-long-300",), "hb")
    assert p["missing"].startswith("failed in the 2026-12-20 tree")
    p = regression.paired(_pairs_file([1], [2], {"n": 58, "iterations": 6}, {"n": 58, "iterations": 4}),
                          ("hb-long-300",), "hb")
    assert p["ratios"] == [2.0]  # fewer iterations is the code's doing, the same problem
