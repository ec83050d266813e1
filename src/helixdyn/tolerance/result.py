"""`ToleranceStudy`: the result of a tolerance study, with its summary, variance shares, table and figure.

The dataset holds per sample the drawn values and the outputs of `OUTPUTS` (sample, torque), with
``DYNAMIC_OUTPUTS`` (sample, torque, speed) when the study ran the dynamics, and the error-free value of
each output (``error_free_<name>``). The methods here treat an output at one speed as one target, labelled
``"<name> at <speed> rpm"``.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError, choose

#: per-sample outputs: name -> (units, long name); all mesh quantities along the contact normal
OUTPUTS = {
    "lste_peak_to_peak": ("m", "peak-to-peak loaded static transmission error over the cycle"),
    "lste_mesh_peak_to_peak": ("m", "peak-to-peak of the LSTE's mesh-periodic part (the mean mesh period)"),
    "mesh_stiffness_mean": ("N/m", "mean time-varying mesh stiffness k_m"),
    "mesh_stiffness_peak_to_peak": ("N/m", "peak-to-peak time-varying mesh stiffness k_m"),
    "lcme_peak_to_peak": ("m", "peak-to-peak loaded composite mesh error e_m"),
    "face_load_factor": ("1", "face load factor: largest / mean cycle-averaged load per unit face width"),
    "lste_non_mesh_rms": ("m", "RMS of the LSTE's part not periodic with the mesh (sideband content)"),
}
#: per-sample outputs of the steady-state dynamics (`helixdyn.dynamics.sweep.run_sweep`) at each speed
DYNAMIC_OUTPUTS = {
    "rms_dte": ("m", "RMS dynamic transmission error (mesh deflection), mean removed"),
    "dynamic_factor": ("1", "dynamic factor: largest mesh force / static mesh force"),
    "bearing_acceleration_rms_max": ("m/s^2", "largest RMS bearing acceleration over bearings and directions"),
}
#: the short name (an axis label) of each output; the sentences above are their descriptions
LABELS = {"lste_peak_to_peak": "peak-to-peak LSTE", "lste_mesh_peak_to_peak": "mesh-order peak-to-peak LSTE",
          "mesh_stiffness_mean": "mean mesh stiffness", "mesh_stiffness_peak_to_peak": "peak-to-peak mesh stiffness",
          "lcme_peak_to_peak": "peak-to-peak LCME", "face_load_factor": "face load factor K_Hβ",
          "lste_non_mesh_rms": "non-mesh RMS of the LSTE", "rms_dte": "RMS DTE", "dynamic_factor": "dynamic factor",
          "bearing_acceleration_rms_max": "max RMS bearing acceleration"}
#: the drawn values a sensitivity is reported for: name in the dataset -> label
FEATURES = {
    **{f"{g}_{k}": f"{g} {k.replace('_', ' ')}" for g in ("pinion", "wheel")
       for k in ("profile_slope", "profile_form", "helix_slope", "helix_form")},
    "pinion_pitch_spread": "pinion pitch spread", "wheel_pitch_spread": "wheel pitch spread",
    "pinion_single_pitch_max": "pinion largest single pitch", "wheel_single_pitch_max": "wheel largest single pitch",
    "pinion_accumulated_pitch_amplitude": "pinion accumulated pitch", "wheel_accumulated_pitch_amplitude":
        "wheel accumulated pitch", "pinion_runout": "pinion runout", "wheel_runout": "wheel runout",
    "pinion_long_term_amplitude": "pinion long-term (F_p + runout)", "wheel_long_term_amplitude":
        "wheel long-term (F_p + runout)",
    "in_plane_misalignment": "in-plane misalignment", "out_of_plane_misalignment": "out-of-plane misalignment",
}


def target_label(name: str, speed=None) -> str:
    """``lste_peak_to_peak``, or ``rms_dte at 5000 rpm`` for a dynamic output at a speed."""
    return name if speed is None else f"{name} at {float(speed):g} rpm"


class ToleranceStudy:
    """The result of `run_tolerance_study`: ``dataset`` (xarray) with the drawn values and the outputs per sample,
    and `summary`, `sensitivity`, `to_pandas` and `plot` on it."""

    def __init__(self, dataset, error_sets=(), design=None):
        self.dataset = dataset
        self._error_sets = list(error_sets)
        self.design = design

    def error_set(self, i: int):
        """The `ErrorSet` sample `i` was solved with (its draws merged into the design's modifications):
        ``run_ltca(pair, study.error_set(i), ...)`` over the study's cycle reproduces the sample."""
        if not self._error_sets:
            raise InputError("error_set", "this study was loaded without its error sets (rerun it, or draw them "
                                          "with sample_error_sets and the same seed)")
        n = len(self._error_sets)
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not 0 <= i < n:
            raise InputError("sample", f"must be a whole number in 0..{n - 1}, got {i!r}")
        return self._error_sets[int(i)]

    def __repr__(self):
        a = self.dataset.attrs
        return (f"ToleranceStudy({a.get('samples')} samples, torques {[float(t) for t in self.dataset.torque.values]}"
                f" N m, {a.get('distribution')} inside grades {a.get('pinion_grade')}/{a.get('wheel_grade')})")

    @property
    def outputs(self) -> tuple[str, ...]:
        """Names of the per-sample outputs in the dataset (static, then dynamic)."""
        return tuple(n for n in (*OUTPUTS, *DYNAMIC_OUTPUTS) if n in self.dataset)

    @property
    def speeds(self) -> tuple[float, ...]:
        """Pinion speeds [r/min] of the dynamic outputs (empty without dynamics)."""
        return tuple(float(s) for s in self.dataset.speed.values) if "speed" in self.dataset.coords else ()

    def targets(self):
        """(label, name, speed or None, values (sample, torque), error-free (torque,)) of every output, dynamic
        outputs once per speed."""
        ds = self.dataset
        for name in self.outputs:
            if "speed" in ds[name].dims:
                for s in ds.speed.values:
                    yield (target_label(name, s), name, float(s), ds[name].sel(speed=s).values,
                           ds[f"error_free_{name}"].sel(speed=s).values)
            else:
                yield name, name, None, ds[name].values, ds[f"error_free_{name}"].values

    def summary(self, quantiles=(0.05, 0.5, 0.95)) -> list[dict]:
        """Per torque and output (and speed, for the dynamic outputs): error-free value, mean, its standard
        error, standard deviation, the `quantiles` and the largest value, in the output's units; for the dynamic
        outputs also the largest estimated numerical error over the samples (`dynamics.accuracy`)."""
        ds = self.dataset
        rows = []
        for j, t in enumerate(ds.torque.values):
            for _, name, speed, values, free in self.targets():
                x = values[:, j]
                row = {"torque [N m]": float(t), "speed [rpm]": "" if speed is None else speed, "output": name,
                       "units": ds[name].attrs["units"], "error-free": float(free[j]), "mean": float(x.mean()),
                       "std error of mean": float(x.std(ddof=1) / math.sqrt(x.size)) if x.size > 1 else math.nan,
                       "std": float(x.std(ddof=1)) if x.size > 1 else math.nan}
                for q in quantiles:
                    row[f"p{100 * q:g}"] = float(np.quantile(x, q))
                row["max"] = float(x.max())
                if f"{name}_error" in ds:  # the dynamics' estimated numerical error, the largest over the samples
                    err = ds[f"{name}_error"].sel(speed=speed).values[:, j]
                    row["numerical error (largest)"] = float(np.nanmax(err)) if np.isfinite(err).any() else math.nan
                rows.append(row)
        return rows

    def features(self) -> dict:
        """The drawn scalar values that vary over the samples, by name (the sensitivity's inputs)."""
        ds = self.dataset
        return {k: ds[k].values for k in FEATURES if k in ds and np.ptp(ds[k].values) > 0}

    @staticmethod
    def feature_label(name: str) -> str:
        """The label of the drawn value ``name`` (a sensitivity input): ``pinion_runout`` -> ``pinion runout``."""
        return FEATURES[name]

    def sensitivity(self, bins: int | None = None):
        """First-order share of each output's variance explained by each drawn value alone, per torque.

        The share is the correlation ratio η² = Var(E[y | x]) / Var(y), estimated with `bins` equal-count bins of
        x (default √N, 2 … 20), minus its noise floor (B − 1)/(N − 1) (what an x with no effect gives on
        average) and rescaled to [0, 1]. It needs no monotone relation: a symmetric effect of a signed
        deviation (larger |f| → larger PPTE) counts in full, where a correlation coefficient would be near 0.
        With independent inputs the shares add up to at most about 1; what is missing is interaction.

        Returns
        -------
        xarray.DataArray
            Dimensions (output, input, torque), no units; ``output`` holds the target labels (dynamic outputs
            as ``"rms_dte at 5000 rpm"``); attributes ``noise_floor`` and ``bins``.
        """
        import xarray as xr
        ds = self.dataset
        n = ds.sizes["sample"]
        feats = self.features()
        if n < 4:
            raise InputError("samples", f"a sensitivity needs >= 4 samples, got {n}")
        if not feats:
            raise InputError("vary", "a sensitivity needs a deviation that varies over the samples; every drawn "
                                     "value is the same (zero tolerances?)")
        b = int(bins) if bins is not None else int(min(20, max(2, round(math.sqrt(n)))))
        if not 2 <= b <= n // 2:
            raise InputError("bins", f"must be between 2 and {n // 2} for {n} samples, got {b}")
        floor = (b - 1) / (n - 1)
        targets = list(self.targets())
        share = variance_shares(list(feats.values()), [t[3] for t in targets], b)
        return xr.DataArray(share, dims=("output", "input", "torque"),
                            coords={"output": [t[0] for t in targets], "input": list(feats),
                                    "torque": ds.torque.values},
                            attrs={"units": "1", "long_name": "first-order variance share",
                                                 "description": "first-order variance share (bias-corrected "
                                                              "correlation ratio)", "noise_floor": floor,
                                   "bins": b})

    def sensitivity_interval(self, resamples: int = 200, level: float = 0.9, seed: int = 0, bins=None):
        """The variance shares (`sensitivity`) with bootstrap confidence intervals, and the samples a stable
        ranking needs.

        The samples are drawn again with replacement `resamples` times and the shares recomputed; the interval
        holds the central `level` of them. The ranking of the three largest shares (per output and torque) is
        stable when each one's lead over the next is larger than z(`level`) times its bootstrap spread; the
        spread falls as 1/√N, so ``stable_samples`` = N (z·spread / lead)² of the closest pair (at least N when
        the ranking is stable already; inf when two leads are equal).

        Returns
        -------
        xarray.Dataset
            ``share``, ``share_low``, ``share_high`` (output, input, torque) and ``stable_samples`` (output,
            torque); attributes ``resamples``, ``level``, ``samples``.
        """
        import xarray as xr
        from scipy.stats import norm
        point = self.sensitivity(bins)
        b = point.attrs["bins"]
        feats, targets = list(self.features().values()), [t[3] for t in self.targets()]
        n = self.dataset.sizes["sample"]
        rng = np.random.default_rng(seed)
        draws = np.empty((resamples,) + point.shape)
        for r in range(resamples):
            idx = rng.integers(0, n, n)
            draws[r] = variance_shares([x[idx] for x in feats], [y[idx] for y in targets], b)
        tail = (1 - level) / 2
        low, high = np.quantile(draws, tail, axis=0), np.quantile(draws, 1 - tail, axis=0)
        z = float(norm.ppf(1 - tail))
        share = point.values
        stable = np.full((share.shape[0], share.shape[2]), float(n))
        for i in range(share.shape[0]):
            for k in range(share.shape[2]):
                order = np.argsort(-share[i, :, k])[:3]
                for a, c in zip(order, order[1:]):
                    lead = share[i, a, k] - share[i, c, k]
                    spread = np.std(draws[:, i, a, k] - draws[:, i, c, k])
                    need = np.inf if lead <= 0 else n * (z * spread / lead) ** 2
                    stable[i, k] = max(stable[i, k], need)
        dims = ("output", "input", "torque")
        return xr.Dataset({"share": point, "share_low": (dims, low), "share_high": (dims, high),
                           "stable_samples": (("output", "torque"), np.ceil(stable))},
                          attrs={"resamples": resamples, "level": level, "samples": n})

    def to_pandas(self):
        """One row per sample and torque: the drawn scalar values [m] and the outputs (SI units in the column
        names; dynamic outputs once per speed)."""
        import pandas as pd
        ds = self.dataset
        feats = {k: ds[k].values for k in FEATURES if k in ds}
        targets = list(self.targets())
        rows = []
        for i in range(ds.sizes["sample"]):
            for j, t in enumerate(ds.torque.values):
                row = {"sample": i, "torque [N m]": float(t)}
                row.update({f"{k} [m]": float(v[i]) for k, v in feats.items()})
                row.update({f"{label} [{ds[name].attrs['units']}]": float(y[i, j])
                            for label, name, _, y, _ in targets})
                rows.append(row)
        return pd.DataFrame(rows)

    def values(self, output: str, torque=None, speed=None):
        """(samples, error-free value, target label) of `output` at a torque (default: the first) and, for a
        dynamic output, a speed (default: the first)."""
        ds = self.dataset
        choose("output", output, self.outputs)
        torques = [float(x) for x in ds.torque.values]
        t = torques[0] if torque is None else choose("torque", float(torque), torques)
        j = torques.index(t)
        if "speed" in ds[output].dims:
            s = self.speeds[0] if speed is None else choose("speed", float(speed), self.speeds)
            sel = {"speed": s}
        else:
            s, sel = None, {}
        return (ds[output].sel(**sel).values[:, j], float(ds[f"error_free_{output}"].sel(**sel).values[j]),
                target_label(output, s))

    def plot(self, output: str = "lste_peak_to_peak", torque=None, speed=None):
        """Distribution of `output` at a torque (default: the first) and speed (dynamic outputs) with the
        error-free value and the 5/50/95 % quantiles, and the drawn values' variance shares; returns the
        figure."""
        from ..figures.tolerance import plot_tolerance_study
        return plot_tolerance_study(self, output, torque, speed)


def variance_shares(features, outputs, bins: int):
    """The bias-corrected correlation ratios (`ToleranceStudy.sensitivity`) of each output (sample, torque) on each
    drawn value (sample,): an array (output, input, torque).

    Each drawn value's samples are sorted into `bins` groups of consecutive ranks (`np.array_split`'s sizes); the
    between-group sums of squares of every output and torque come from one product of the groups' membership
    with the centred outputs (group sum² / group size), so the cost is one matrix product, not a loop over groups
    and outputs (the bootstrap of `sensitivity_interval` calls this hundreds of times)."""
    n = len(features[0])
    floor = (bins - 1) / (n - 1)
    y = np.stack([np.asarray(o, float) for o in outputs], axis=1)  # (sample, output, torque)
    shape = y.shape[1:]
    y = y.reshape(n, -1)
    centred = y - y.mean(axis=0)
    total = (centred ** 2).sum(axis=0)
    sizes = np.full(bins, n // bins)
    sizes[:n % bins] += 1
    group = np.repeat(np.arange(bins), sizes)  # group of each rank
    member = np.zeros((len(features), bins, n))
    for j, x in enumerate(features):
        member[j, group, np.argsort(x, kind="stable")] = 1.0
    sums = member.reshape(-1, n) @ centred  # (input x group, output x torque)
    between = (sums.reshape(len(features), bins, -1) ** 2 / sizes[:, None]).sum(axis=1)
    eta2 = np.divide(between, total, out=np.zeros_like(between), where=total > 0)
    share = np.clip((eta2 - floor) / (1 - floor), 0.0, 1.0).reshape((len(features),) + shape)
    return np.moveaxis(share, 0, 1)


__all__ = ["ToleranceStudy", "OUTPUTS", "DYNAMIC_OUTPUTS", "FEATURES", "target_label"]
