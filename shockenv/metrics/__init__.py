"""Ride-comfort and road-holding metrics: ISO 2631-1 Wk weighting, tyre load, travel, damper.

Pure numpy/scipy, SI units. See :mod:`shockenv.metrics.iso2631` (Wk weighting, weighted r.m.s.,
VDV, crest factor, comfort categories) and :mod:`shockenv.metrics.ride` (time-series metrics and
the :class:`RideMetrics` summary). The metric set is :data:`METRICS`: one key per metric
(the :class:`RideMetrics` field), computed from time series (:func:`summarize`) or from an
environment episode's per-step series (:func:`from_env_steps`).
"""

from __future__ import annotations

from shockenv.metrics.iso2631 import (
    COMFORT_CATEGORIES,
    FS_MAX_HZ,
    FS_MIN_HZ,
    WkFilter,
    comfort_category,
    crest_factor,
    vdv,
    weighted_rms,
    wk_analog,
    wk_analog_factors,
    wk_filter,
    wk_sos,
)
from shockenv.metrics.ride import (
    ENV_STEP_SERIES,
    METRIC_KEYS,
    METRICS,
    Metric,
    RideMetrics,
    bump_stop_contacts,
    cavitation_fraction,
    count_episodes,
    damper_energy,
    dynamic_tyre_load,
    from_env_steps,
    lift_off_fraction,
    peak_abs,
    pressure_peak,
    rms,
    summarize,
    travel_peak,
    travel_rms,
    tyre_load_peak,
    tyre_load_rms,
    valve_activity,
)

__all__ = [
    "COMFORT_CATEGORIES",
    "ENV_STEP_SERIES",
    "FS_MAX_HZ",
    "FS_MIN_HZ",
    "METRICS",
    "METRIC_KEYS",
    "Metric",
    "RideMetrics",
    "WkFilter",
    "bump_stop_contacts",
    "cavitation_fraction",
    "comfort_category",
    "count_episodes",
    "crest_factor",
    "damper_energy",
    "dynamic_tyre_load",
    "from_env_steps",
    "lift_off_fraction",
    "peak_abs",
    "pressure_peak",
    "rms",
    "summarize",
    "travel_peak",
    "travel_rms",
    "tyre_load_peak",
    "tyre_load_rms",
    "valve_activity",
    "vdv",
    "weighted_rms",
    "wk_analog",
    "wk_analog_factors",
    "wk_filter",
    "wk_sos",
]
