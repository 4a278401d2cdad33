"""Per-episode metrics, changes relative to a reference, means per split, transmissibility.

One metric set (:data:`shockenv.metrics.METRICS`, computed by :func:`shockenv.metrics.from_env_steps`)
serves the benchmark, the training evaluation and the env.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from shockenv.metrics import METRIC_KEYS, from_env_steps
from shockenv.scenario import SPLITS, Scenario

from ..base import Episode

#: metrics of the bar chart and the summary's % columns
KEY_METRICS = ("wk_rms_mps2", "vdv_mps175", "tyre_load_rms_rel", "tyre_load_peak_rel", "travel_rms_m",
               "travel_peak_m", "damper_energy_j")


def episode_metrics(episode: Episode, static_tyre_force_n: float) -> dict[str, float]:
    """Every metric of :data:`shockenv.metrics.METRICS` for one recorded episode
    (:func:`shockenv.metrics.from_env_steps`), keyed by :data:`METRIC_KEYS`."""
    if np.size(episode.series.get("wk_acc_sq_mean_m2ps4", ())) == 0:
        raise ValueError(f"episode {episode.controller!r} on {episode.scenario!r} has no steps")
    m = from_env_steps(episode.series, episode.dt_s, static_tyre_force_n, episode.valve_position).as_dict()
    return {k: float(m[k]) for k in METRIC_KEYS}


def relative_pct(value: float, reference: float) -> float:
    """``100 (value / reference - 1)``: 0 when both are 0, NaN when only the reference is 0."""
    if not (math.isfinite(value) and math.isfinite(reference)):
        return math.nan
    if reference == 0.0:
        return 0.0 if value == 0.0 else math.nan
    return 100.0 * (value / reference - 1.0)


def relative_metrics(metrics: Mapping[str, float], reference: Mapping[str, float]) -> dict[str, float]:
    """Every metric relative to the reference's on the same scenario, in %."""
    return {k: relative_pct(metrics[k], reference[k]) for k in metrics}


def _nanmean(values: Sequence[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else math.nan


def aggregate(metrics: Mapping[str, Mapping[str, Mapping[str, float]]],
              relative: Mapping[str, Mapping[str, Mapping[str, float]]],
              scenarios: Sequence[Scenario]) -> dict[str, dict[str, dict[str, Any]]]:
    """Per split (and ``all``) and controller: means over the split's scenarios.

    ``mean``: mean of the absolute values; ``mean_relative_pct``: mean of the per-scenario
    values relative to passive nominal (scenarios where it is undefined, a zero reference, are
    left out); ``n_scenarios``.
    """
    out: dict[str, dict[str, dict[str, Any]]] = {}
    groups = {split: [s.name for s in scenarios if s.split == split] for split in SPLITS}
    groups["all"] = [s.name for s in scenarios]
    for split, names in groups.items():
        if not names:
            continue
        out[split] = {}
        for ctrl, per in metrics.items():
            out[split][ctrl] = {
                "n_scenarios": len(names),
                "mean": {k: _nanmean([per[n][k] for n in names]) for k in METRIC_KEYS},
                "mean_relative_pct": {k: _nanmean([relative[ctrl][n][k] for n in names]) for k in METRIC_KEYS},
            }
    return out


def transmissibility(x: np.ndarray, y: np.ndarray, fs_hz: float, f_min_hz: float, f_max_hz: float, *,
                     bands_per_octave: int = 6, segment_s: float = 20.0) -> dict[str, np.ndarray]:
    """|H(f)| from input ``x`` to output ``y`` by Welch cross-spectra, averaged in fractional-octave bands.

    ``H1 = sum P_xy / sum P_xx`` over the Welch bins of each band (Hann, ``segment_s`` long,
    75 % overlap), so the segments of a sweep weigh by the excitation they hold; ``coherence``
    is ``|sum P_xy|^2 / (sum P_xx sum P_yy)``. Bands narrower than a bin take the nearest bin.
    """
    from scipy import signal

    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    nperseg = int(min(x.size, 2 ** round(math.log2(max(segment_s * fs_hz, 16)))))
    kw = dict(fs=fs_hz, window="hann", nperseg=nperseg, noverlap=3 * nperseg // 4, detrend="constant")
    f, pxy = signal.csd(x, y, **kw)
    _, pxx = signal.welch(x, **kw)
    _, pyy = signal.welch(y, **kw)
    lo, hi = min(f_min_hz, f_max_hz), min(max(f_min_hz, f_max_hz), 0.5 * fs_hz)
    n_bands = max(int(math.ceil(math.log2(hi / lo) * bands_per_octave - 1e-9)), 1)
    edges = lo * 2.0 ** (np.arange(n_bands + 1) / bands_per_octave)
    edges[-1] = hi
    centres = np.sqrt(edges[:-1] * edges[1:])
    gain, coh = np.zeros(n_bands), np.zeros(n_bands)
    for i in range(n_bands):
        m = (f >= edges[i]) & (f < edges[i + 1])
        if not m.any():
            m = np.zeros(f.size, dtype=bool)
            m[int(np.argmin(np.abs(f - centres[i])))] = True
        sxy, sxx, syy = pxy[m].sum(), pxx[m].sum(), pyy[m].sum()
        gain[i] = abs(sxy) / sxx if sxx > 0 else math.nan
        coh[i] = abs(sxy) ** 2 / (sxx * syy) if sxx > 0 and syy > 0 else math.nan
    return {"f_hz": centres, "gain": gain, "coherence": coh}
