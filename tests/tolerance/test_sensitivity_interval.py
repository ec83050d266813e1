"""Variance shares with bootstrap confidence intervals and the samples a stable ranking needs
(`ToleranceStudy.sensitivity_interval`), on synthetic studies whose shares are known."""
from __future__ import annotations

import numpy as np
import xarray as xr

from helixdyn.tolerance.result import ToleranceStudy


def _study(n, weights, seed=0):
    """A study of `n` samples whose PPTE is sum(w_k x_k) + noise over independent uniform inputs: first-order
    shares w_k² var(x) / var(y)."""
    rng = np.random.default_rng(seed)
    names = ["pinion_profile_form", "pinion_helix_slope", "pinion_single_pitch"]
    x = {k: rng.uniform(-1, 1, n) * 1e-6 for k in names}
    y = sum(w * x[k] for w, k in zip(weights, names)) + rng.normal(0, 0.2e-6, n)
    ds = xr.Dataset({k: ("sample", v, {"units": "m"}) for k, v in x.items()},
                    coords={"sample": np.arange(n), "torque": ("torque", [300.0])})
    ds["lste_peak_to_peak"] = (("sample", "torque"), y[:, None], {"units": "m"})
    ds["error_free_lste_peak_to_peak"] = ("torque", [0.0], {"units": "m"})
    return ToleranceStudy(ds), names


def test_the_interval_holds_the_known_share_and_narrows_with_samples():
    weights = (3.0, 1.5, 0.5)
    var = np.array(weights) ** 2 / 3
    exact = var / (var.sum() + 0.04)
    widths = []
    for n in (100, 1600):
        study, names = _study(n, weights)
        d = study.sensitivity_interval(resamples=200).sel(output="lste_peak_to_peak", torque=300.0)
        low, high = d.share_low.sel(input=names[0]).item(), d.share_high.sel(input=names[0]).item()
        assert low <= exact[0] <= high + 0.05, (n, low, exact[0], high)
        widths.append(high - low)
    assert widths[1] < 0.5 * widths[0], widths  # about 1/sqrt(16) narrower, bins grow too


def test_stable_samples_say_whether_the_ranking_holds():
    clear, _ = _study(400, (3.0, 1.0, 0.3))
    need = float(clear.sensitivity_interval(resamples=200).stable_samples.sel(output="lste_peak_to_peak", torque=300.0))
    assert need <= 400  # the ranking 3 > 1 > 0.3 is stable with 400 samples
    close, _ = _study(40, (1.0, 0.95, 0.9))
    need = float(close.sensitivity_interval(resamples=200).stable_samples.sel(output="lste_peak_to_peak", torque=300.0))
    assert need > 400  # nearly equal shares: 40 samples cannot rank them


def _shares_by_groups(features, outputs, bins):
    """The bias-corrected correlation ratio from its definition, group by group: η² = Σ n_g (ȳ_g − ȳ)² / Σ (y − ȳ)²
    over `bins` groups of consecutive ranks, then (η² − floor) / (1 − floor) clipped to [0, 1]."""
    n = len(features[0])
    floor = (bins - 1) / (n - 1)
    share = np.zeros((len(outputs), len(features), outputs[0].shape[1]))
    for j, x in enumerate(features):
        groups = np.array_split(np.argsort(x, kind="stable"), bins)
        for i, y in enumerate(outputs):
            for t in range(y.shape[1]):
                col = y[:, t]
                total = ((col - col.mean()) ** 2).sum()
                between = sum(g.size * (col[g].mean() - col.mean()) ** 2 for g in groups)
                eta2 = between / total if total > 0 else 0.0
                share[i, j, t] = min(max((eta2 - floor) / (1 - floor), 0.0), 1.0)
    return share


def test_variance_shares_match_their_definition_group_by_group():
    """The one-product form of `variance_shares` against the group-by-group definition: unequal group sizes (n not
    a multiple of the bins), tied drawn values, a constant output (share 0) and a step output (share 1)."""
    from helixdyn.tolerance.result import variance_shares
    rng = np.random.default_rng(3)
    for n, bins in ((100, 10), (37, 6), (203, 14)):
        feats = [rng.normal(size=n) for _ in range(5)]
        feats[1][: n // 4] = 0.25  # ties
        outs = [rng.normal(size=(n, 3)) + feats[i][:, None] for i in range(4)]
        outs[2][:, 1] = 7.0  # constant: no variance to share
        ranks = np.argsort(np.argsort(feats[0], kind="stable"), kind="stable")
        step = np.repeat(np.arange(bins), [len(g) for g in np.array_split(np.arange(n), bins)])[ranks]
        outs[3][:, 0] = step  # constant within each group of the first input: all its variance is between groups
        got = variance_shares(feats, outs, bins)
        want = _shares_by_groups(feats, outs, bins)
        assert got.shape == (4, 5, 3)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
        assert got[2, :, 1].max() == 0.0 and abs(got[3, 0, 0] - 1.0) < 1e-12
