"""Synthetic dyno records from known parameters: for round-trip tests and the shipped example.

The rig is a slider-crank of crank radius ``R`` (the stroke amplitude) and connecting rod
``L``: ``x(theta) = R cos(theta) + sqrt(L^2 - R^2 sin^2(theta)) - L``, which carries a second
harmonic of about ``R / (4 L)`` (docs/references.md, dyno records), starting at full
extension. The motor holds still for ``hold_s`` before and after the cycles (trimmed by
``preprocess.prepare``). The force is the model's (``run_rig`` on the exact motion) plus a tare
and Gaussian load-cell noise; the displacement gets its own sensor noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..damper import Damper, DamperParams
from ..rig import MeasuredStroke, run_rig

__all__ = ["SyntheticRecord", "slider_crank", "synthetic_record"]


@dataclass(frozen=True)
class SyntheticRecord:
    t_s: np.ndarray
    x_m: np.ndarray  # measured (with sensor noise)
    force_n: np.ndarray  # measured (model + tare + noise)
    x_true_m: np.ndarray
    force_true_n: np.ndarray  # model, no tare, no noise


def slider_crank(t_s: np.ndarray, frequency_hz: float, amplitude_m: float, rod_ratio: float) -> np.ndarray:
    """Stroke of a slider-crank (``rod_ratio = L / R``), full extension at ``t = 0``."""
    if rod_ratio <= 1.0:
        raise ValueError(f"rod_ratio = {rod_ratio!r}: the connecting rod must be longer than the crank (> 1)")
    theta = 2.0 * math.pi * frequency_hz * np.asarray(t_s, float)
    r, length = amplitude_m, amplitude_m * rod_ratio
    return r * np.cos(theta) + np.sqrt(length**2 - (r * np.sin(theta)) ** 2) - length


def synthetic_record(params: DamperParams, *, frequency_hz: float, amplitude_m: float, cycles: int = 2,
                     sample_rate_hz: float = 1000.0, noise_n: float = 0.5, x_noise_m: float = 2e-6,
                     tare_n: float = 0.0, rod_ratio: float = 6.0, hold_s: float = 0.1, x_start_m: float = 0.0,
                     fidelity: str = "reduced", dt_s: float = 2e-4, mode: str = "fixed",
                     seed: int = 0) -> SyntheticRecord:
    """A dyno record of the model with ``params`` (rig convention, SI units)."""
    rng = np.random.default_rng(seed)
    period = 1.0 / frequency_hz
    n = int(round((2 * hold_s + cycles * period) * sample_rate_hz)) + 1
    t = np.arange(n) / sample_rate_hz
    tau = np.clip(t - hold_s, 0.0, cycles * period)
    x = x_start_m + slider_crank(tau, frequency_hz, amplitude_m, rod_ratio)
    fine = np.arange(0.0, t[-1] + 0.5 / sample_rate_hz, dt_s)
    tau_f = np.clip(fine - hold_s, 0.0, cycles * period)
    x_f = x_start_m + slider_crank(tau_f, frequency_hz, amplitude_m, rod_ratio)
    result = run_rig(Damper(params, fidelity), MeasuredStroke(fine, x_f, "synthetic"), dt_s=dt_s, mode=mode)
    force = np.interp(t, result.t_s, result.column("force_rig"))
    return SyntheticRecord(t, x + x_noise_m * rng.standard_normal(n), force + tare_n + noise_n * rng.standard_normal(n),
                           x, force)


#: the hidden truth of the shipped example (configs/fit/example/): the thesis set with its own
#: rebound and compression valving (asymmetric), from which the example records are simulated
EXAMPLE_TRUTH = {
    "rebound_valve.blow_off_pressure_pa": 3.0e5, "rebound_valve.bleed_slot_area_m2": 5.0e-7,
    "rebound_valve.compliance_open_mpn": 1.5e-7, "compression_valve.blow_off_pressure_pa": 1.5e5,
    "compression_valve.bleed_slot_area_m2": 9.0e-7, "compression_valve.compliance_open_mpn": 7.0e-8,
}
#: the example's records: (file, frequency [Hz], amplitude [m], cycles, tare [N], rig convention)
EXAMPLE_RECORDS = (
    ("slow_1hz.csv", 1.0, 0.025, 2, 3.0, "tension"),
    ("fast_2hz.csv", 2.0, 0.030, 2, -2.0, "compression"),  # this rig logs compression positive
)


def write_example(folder: str | Path, sample_rate_hz: float = 1000.0) -> list[Path]:
    """(Re)write the example records into ``folder``: slider-crank strokes of the
    ``EXAMPLE_TRUTH`` damper at 1 kHz with 0.5 N load-cell noise, 2 um displacement noise and
    a tare, in a rig's own format (``time_s``, ``position_mm``, ``load_N``; see spec.yaml)."""
    import csv

    from .. import _output
    from ..config import apply_overrides

    truth = apply_overrides(DamperParams(), EXAMPLE_TRUTH)
    folder = Path(folder)
    written = []
    for i, (name, freq, amp, cycles, tare, force_positive) in enumerate(EXAMPLE_RECORDS):
        rec = synthetic_record(truth, frequency_hz=freq, amplitude_m=amp, cycles=cycles, tare_n=tare,
                               sample_rate_hz=sample_rate_hz, seed=100 + i)
        force = rec.force_n if force_positive == "tension" else -rec.force_n
        with _output.replace_files([folder / name], "example") as (tmp,), tmp.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["time_s", "position_mm", "load_N"])
            w.writerows(zip((f"{v:.4f}" for v in rec.t_s), (f"{v:.5f}" for v in rec.x_m * 1e3),
                            (f"{v:.2f}" for v in force)))
        written.append(folder / name)
    return written


if __name__ == "__main__":  # python -m shockenv.fit.synthetic DIR: rewrite the example records
    import sys

    for path in write_example(sys.argv[1] if len(sys.argv) > 1 else "configs/fit/example"):
        print(f"wrote {path}")
