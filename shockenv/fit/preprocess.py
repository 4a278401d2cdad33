"""Preprocessing of dyno records before a fit (docs/references.md, dyno records).

* **Zero-phase low-pass of the displacement** before differentiating: a 4th-order
  Butterworth run forwards and backwards (``scipy.signal.sosfiltfilt``), default cut-off 12
  times the stroke frequency (10-15 Hz for 1 Hz strokes); the stroke rate is the derivative of
  the filtered displacement. (A record given as a velocity is filtered the same way.) The kept
  cycles are filtered on their own with a mirror (even) extension at their ends, which are
  turning points: the kinks of the motor's start and stop outside do not ring into them.
* **Whole cycles only, motor start and stop trimmed**: cycles are cut at the extension
  turning points (maxima of the stroke); only the longest run of consecutive cycles whose
  stroke range and period are within ``amplitude_tolerance`` of the median cycle's (period:
  of the dominant frequency's) is kept, which drops the
  ramps at motor start and stop. The kept record starts at a turning point, so the model
  starts there at rest (``MeasuredStroke.rest_state``).
* **Force noise** is estimated from the record itself (robust MAD of the force's second
  differences, ``var = 6 sigma^2`` for white noise), to weight records in a joint fit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from .io import Record, RecordError

__all__ = ["Prepared", "prepare", "prepare_motion", "stroke_frequency_hz"]


@dataclass(frozen=True)
class Prepared:
    """A record ready for fitting: whole cycles, filtered stroke, SI units, rig convention."""

    name: str
    t_s: np.ndarray  # from 0 at the first kept turning point
    x_m: np.ndarray  # filtered stroke
    v_mps: np.ndarray  # its derivative
    force_n: np.ndarray  # measured (unfiltered)
    frequency_hz: float
    cycles: int
    cutoff_hz: float
    noise_n: float  # estimated force noise (standard deviation)
    zero_speed_force_n: float
    source: str = ""
    t0_s: float = 0.0  # time of the first kept sample in the file
    temperature_c: float | None = None  # oil temperature the model runs at (fluid.temperature_c), if given

    @property
    def v_max(self) -> float:
        return float(np.max(np.abs(self.v_mps)))


def stroke_frequency_hz(t_s: np.ndarray, x_m: np.ndarray) -> float:
    """Dominant stroke frequency from the periodogram of the detrended stroke [Hz]."""
    fs = 1.0 / float(np.median(np.diff(t_s)))
    f, pxx = signal.periodogram(signal.detrend(x_m), fs=fs, nfft=max(8 * x_m.size, 4096))
    k = int(np.argmax(pxx[1:])) + 1
    return float(f[k])


def _lowpass(y: np.ndarray, cutoff_hz: float, fs: float, padtype: str = "odd") -> np.ndarray:
    if cutoff_hz >= 0.45 * fs:
        return y.copy()
    sos = signal.butter(4, cutoff_hz, btype="low", fs=fs, output="sos")
    return signal.sosfiltfilt(sos, y, padtype=padtype, padlen=min(y.size - 1, int(3 * fs / cutoff_hz)))


def prepare_motion(t_s: np.ndarray, x_m: np.ndarray, *, cutoff_hz: float | None = None,
                   cutoff_factor: float = 12.0, label: str = "measured stroke"):
    """A measured displacement, zero-phase low-passed (default 12 x its stroke frequency), as a
    ``shockenv.rig.MeasuredStroke`` for ``run_rig`` (``shockenv dyno --motion``)."""
    from ..rig import MeasuredStroke

    t = np.asarray(t_s, float)
    x = np.asarray(x_m, float)
    if t.size < 8:
        raise RecordError(f"{label}: needs at least 8 samples, has {t.size}")
    fs = 1.0 / float(np.median(np.diff(t)))
    if not np.allclose(np.diff(t), 1.0 / fs, rtol=1e-3, atol=0.0):
        raise RecordError(f"{label}: the samples must be evenly spaced (rate ~{fs:.4g} Hz)")
    fc = cutoff_factor * stroke_frequency_hz(t, x) if cutoff_hz is None else float(cutoff_hz)
    return MeasuredStroke(t, _lowpass(x, fc, fs), label)


def prepare(record: Record, *, cutoff_hz: float | None = None, cutoff_factor: float = 12.0,
            amplitude_tolerance: float = 0.1, max_cycles: int | None = None, trim: bool = True,
            temperature: str | float | None = None) -> Prepared:
    """Filter, differentiate and trim ``record`` to its steady whole cycles.

    ``temperature``: the oil temperature the model of this record runs at: a value [degC],
    ``"record"`` for the mean of the record's temperature column over the kept cycles, or None
    (the parameter set's own viscosity)."""
    t = record.t_s
    fs = record.sample_rate_hz
    if not np.allclose(np.diff(t), 1.0 / fs, rtol=1e-3, atol=0.0):
        raise RecordError(f"record {record.name!r}: the samples must be evenly spaced (rate ~{fs:.4g} Hz)")
    if record.x_m is not None:
        x_raw = record.x_m
    else:
        assert record.v_mps is not None
        x_raw = np.concatenate([[0.0], np.cumsum(0.5 * (record.v_mps[1:] + record.v_mps[:-1]) * np.diff(t))])
    freq = stroke_frequency_hz(t, x_raw)
    fc = cutoff_factor * freq if cutoff_hz is None else float(cutoff_hz)
    if not (np.isfinite(fc) and fc > freq):
        raise RecordError(f"record {record.name!r}: cutoff_hz = {fc!r} must be above the stroke frequency "
                          f"{freq:.4g} Hz")
    x = _lowpass(x_raw, fc, fs)  # for finding the turning points
    # turning points at full extension: maxima of x one period apart
    period_n = fs / freq
    peaks, _ = signal.find_peaks(x, distance=max(int(0.6 * period_n), 1))
    if peaks.size < 2:
        raise RecordError(f"record {record.name!r}: fewer than one whole stroke cycle "
                          f"({peaks.size} turning point(s) at {freq:.3g} Hz)")
    # the periodogram of a short record with holds is coarse: the turning points give the period
    period_n = float(np.median(np.diff(peaks)))
    freq = fs / period_n
    if trim:
        ranges = np.array([np.ptp(x[a:b + 1]) for a, b in zip(peaks[:-1], peaks[1:])])
        periods = np.diff(peaks).astype(float)
        # a steady cycle: its stroke range and its period within the tolerance of the median
        # cycle's (the motor's start, stop and any hold are not)
        good = ((np.abs(ranges / np.median(ranges) - 1.0) <= amplitude_tolerance)
                & (np.abs(periods / period_n - 1.0) <= amplitude_tolerance))
        # the longest run of consecutive good cycles (motor start and stop trimmed)
        best, run_start = (0, 0), None
        for k, g in enumerate(np.append(good, False)):
            if g and run_start is None:
                run_start = k
            elif not g and run_start is not None:
                if k - run_start > best[1] - best[0]:
                    best = (run_start, k)
                run_start = None
        if best[1] == best[0]:
            raise RecordError(f"record {record.name!r}: no steady whole cycle (stroke ranges {np.round(ranges, 4)})")
        first, last = best
    else:
        first, last = 0, peaks.size - 1
    if max_cycles is not None:
        last = min(last, first + max_cycles)
    a, b = peaks[first], peaks[last]
    sl = slice(a, b + 1)
    # filter again inside the kept cycles only: they start and end at turning points, where the
    # even (mirror) extension is smooth, so the motor's start and stop do not ring into them
    x_keep = _lowpass(x_raw[sl], fc, fs, padtype="even")
    v_keep = (np.gradient(x_keep, t[sl]) if record.x_m is not None
              else _lowpass(record.v_mps[sl], fc, fs, padtype="even"))
    f = record.force_n
    # white load-cell noise from second differences (a smooth force has almost none at the
    # sampling rate; valve events are outliers to the MAD): var(d2 f) = 6 sigma^2
    d2 = np.diff(f[sl], 2)
    noise = float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / np.sqrt(6.0))
    from .io import check_signs

    offset = check_signs(record.name, v_keep, f[sl])
    temp_c: float | None = None
    if temperature == "record":
        if record.temperature_c is None:
            raise RecordError(f"record {record.name!r}: temperature from the record asked for, but the format "
                              f"maps no temperature column (format.columns.temperature)")
        temp_c = float(np.mean(record.temperature_c[sl]))
    elif temperature is not None:
        temp_c = float(temperature)
    return Prepared(record.name, t[sl] - t[a], x_keep, v_keep, f[sl].copy(), freq, int(last - first), fc,
                    max(noise, 1e-6), offset, record.source, float(t[a]), temp_c)
