"""Local maxima of a sampled curve and their prominences: the indices ``scipy.signal.find_peaks`` gives, found
here because importing scipy.signal loads scipy.stats (about a second of a command's start, serial work beside the
sweep's workers). `resonance.find_peaks` refines them into peak speeds and heights.
"""
from __future__ import annotations

import numpy as np


def local_maxima(y):
    """Indices of the local maxima of ``y``: a value, or a run of equal values (a plateau, given by its middle
    index, rounded down), with a lower neighbour on either side; the ends and NaN are never maxima. The same
    indices as ``scipy.signal.find_peaks(y)`` (which this module does not import: scipy.signal loads scipy.stats,
    ~1 s of a command's start)."""
    y = np.asarray(y, float)
    if y.size < 3:
        return np.zeros(0, np.intp)
    start = np.flatnonzero(np.concatenate(([True], y[1:] != y[:-1])))  # each run of equal values (NaN: one each)
    end = np.append(start[1:], y.size) - 1
    v = y[start]
    inner = np.arange(1, start.size - 1)
    top = inner[(v[inner - 1] < v[inner]) & (v[inner + 1] < v[inner])]
    return (start[top] + end[top]) // 2


def prominences(y, peaks):
    """Prominence of each of the maxima ``peaks`` of ``y``: its height above the higher of the two lowest points
    reached on its left and on its right before a higher value (or NaN, or the end) — the definition of
    ``scipy.signal.peak_prominences`` with no window."""
    y = np.asarray(y, float)
    out = np.empty(len(peaks))
    for k, p in enumerate(peaks):  # one pass of numpy per peak (few peaks; each scan is vectorised)
        h = y[p]
        left = y[p::-1]
        stop = np.flatnonzero(~(left <= h))
        left_min = left[:stop[0] if stop.size else left.size].min()
        right = y[p:]
        stop = np.flatnonzero(~(right <= h))
        right_min = right[:stop[0] if stop.size else right.size].min()
        out[k] = h - max(left_min, right_min)
    return out


def prominent_maxima(y, min_prominence):
    """The `local_maxima` of ``y`` whose `prominences` are at least ``min_prominence`` (``scipy.signal.find_peaks(y,
    prominence=min_prominence)[0]``)."""
    peaks = local_maxima(y)
    return peaks[prominences(y, peaks) >= min_prominence]
