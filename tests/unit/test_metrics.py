"""Tests of shockenv.metrics: ISO 2631-1 Wk weighting (analog and digital) and ride metrics.

Reference values are either from the standard's published table (ISO 2631-1 Table 3) or
computed by hand from the closed-form definitions, never from the code under test.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy import signal

from shockenv.metrics import (
    COMFORT_CATEGORIES,
    RideMetrics,
    WkFilter,
    bump_stop_contacts,
    cavitation_fraction,
    comfort_category,
    count_episodes,
    crest_factor,
    damper_energy,
    lift_off_fraction,
    pressure_peak,
    rms,
    summarize,
    travel_peak,
    travel_rms,
    tyre_load_peak,
    tyre_load_rms,
    valve_activity,
    vdv,
    weighted_rms,
    wk_analog,
    wk_analog_factors,
    wk_filter,
    wk_sos,
)


def _db(x: np.ndarray | complex | float) -> np.ndarray:
    return 20.0 * np.log10(np.abs(x))


def _digital_error_db(fs: float, f: np.ndarray, method: str = "fit") -> np.ndarray:
    _, h = signal.sosfreqz(wk_sos(fs, method), worN=f, fs=fs)
    return _db(h) - _db(wk_analog(f))


# --------------------------------------------------------------------------------------------
# Analog Wk
# --------------------------------------------------------------------------------------------

# ISO 2631-1:1997 Table 3, Wk weighting factors (x 1000) at the nominal one-third-octave band
# frequencies, three significant figures.
_ISO_TABLE_3_WK = {
    0.1: 31.2, 0.125: 48.6, 0.16: 79.0, 0.2: 121, 0.25: 182, 0.315: 263, 0.4: 352, 0.5: 418,
    0.63: 459, 0.8: 477, 1.0: 482, 1.25: 484, 1.6: 494, 2.0: 531, 2.5: 631, 3.15: 804, 4.0: 967,
    5.0: 1039, 6.3: 1054, 8.0: 1036, 10.0: 988, 12.5: 902, 16.0: 768, 20.0: 636, 25.0: 513,
    31.5: 405, 40.0: 314, 50.0: 246, 63.0: 186, 80.0: 132, 100.0: 88.7, 125.0: 54.0,
    160.0: 28.5, 200.0: 15.2, 250.0: 7.90, 315.0: 3.98, 400.0: 1.95,
}  # fmt: skip


@pytest.mark.parametrize("f_hz", sorted(_ISO_TABLE_3_WK))
def test_wk_analog_matches_iso_table_3(f_hz: float) -> None:
    # Three significant figures: half a unit in the last place is <= 0.42 % of these values.
    expected = _ISO_TABLE_3_WK[f_hz] / 1000.0
    assert abs(wk_analog(f_hz)) == pytest.approx(expected, rel=5e-3)


def test_wk_analog_peak_gain_and_place() -> None:
    f = np.geomspace(0.5, 80.0, 20001)
    mag = np.abs(wk_analog(f))
    f_peak = f[np.argmax(mag)]
    assert 6.0 < f_peak < 6.4  # in the 4-8 Hz region of greatest sensitivity
    assert _db(mag.max()) == pytest.approx(0.461, abs=0.002)  # +0.461 dB, |Wk| = 1.0545


def test_wk_factors_at_their_corner_frequencies() -> None:
    butterworth_corner = 1.0 / math.sqrt(2.0)  # -3.0103 dB
    hp = wk_analog_factors(0.4)["high_pass"]
    lp = wk_analog_factors(100.0)["low_pass"]
    assert abs(hp) == pytest.approx(butterworth_corner, rel=1e-12)
    assert abs(lp) == pytest.approx(butterworth_corner, rel=1e-12)
    assert np.angle(hp, deg=True) == pytest.approx(90.0)  # 2nd-order high-pass at its corner
    assert np.angle(lp, deg=True) == pytest.approx(-90.0)

    # Ht at f3 = f4: |1 + j| / |j/Q4| = sqrt(2) Q4.
    ht = wk_analog_factors(12.5)["transition"]
    assert abs(ht) == pytest.approx(math.sqrt(2.0) * 0.63, rel=1e-12)

    # Hs: r = f5/f6. At f5 the numerator is j/Q5; at f6 the denominator is j/Q6.
    r = 2.37 / 3.35
    hs_f5 = r**2 * (1.0 / 0.91) / abs(1.0 - r**2 + 1j * r / 0.91)
    hs_f6 = r**2 * abs(1.0 - 1.0 / r**2 + 1j / (r * 0.91)) / (1.0 / 0.91)
    assert abs(wk_analog_factors(2.37)["step"]) == pytest.approx(hs_f5, rel=1e-12)
    assert abs(wk_analog_factors(3.35)["step"]) == pytest.approx(hs_f6, rel=1e-12)
    # Upward step: gain (f5/f6)^2 at DC, 1 at high frequency.
    assert abs(wk_analog_factors(0.0)["step"]) == pytest.approx(r**2, rel=1e-12)
    assert abs(wk_analog_factors(1e6)["step"]) == pytest.approx(1.0, rel=1e-6)


def test_wk_asymptotic_slopes() -> None:
    # Velocity-proportional region: Ht * Hs falls at -20 dB/decade above 12.5 Hz.
    def ht_hs(f: float) -> complex:
        fac = wk_analog_factors(f)
        return fac["transition"] * fac["step"]

    assert (_db(ht_hs(1000.0)) - _db(ht_hs(100.0))) == pytest.approx(-20.0, abs=0.1)
    # Full Wk from 16 to 40 Hz, before the 100 Hz band limit bites.
    assert (_db(wk_analog(40.0)) - _db(wk_analog(16.0))) / math.log10(40.0 / 16.0) == pytest.approx(
        -20.0, abs=1.0
    )
    # Below 0.4 Hz: 2nd-order high-pass, +12.04 dB/octave (40 dB/decade).
    octave_db = _db(wk_analog(0.02)) - _db(wk_analog(0.01))
    assert octave_db == pytest.approx(20 * math.log10(4.0), abs=0.01)
    # Far above 100 Hz: low-pass (-40) plus transition (-20) = -60 dB/decade.
    assert _db(wk_analog(10000.0)) - _db(wk_analog(1000.0)) == pytest.approx(-60.0, abs=0.2)


# --------------------------------------------------------------------------------------------
# Digital Wk
# --------------------------------------------------------------------------------------------

_F_LOW = np.geomspace(0.5, 40.0, 400)
_F_HIGH = np.geomspace(40.0, 80.0, 100)


@pytest.mark.parametrize(
    ("fs", "method", "tol_to_40_db", "tol_to_80_db"),
    [
        # The brief asks for 0.1 dB to 40 Hz and 1 dB to 80 Hz; these are tighter, set at about
        # twice the measured error so that a regression of the design shows.
        (1000.0, "fit", 0.001, 0.002),  # measured 0.00019 / 0.00039 dB
        (400.0, "fit", 0.01, 0.03),  # measured 0.0045 / 0.013 dB
        (250.0, "fit", 0.1, 0.25),  # lowest rate: measured 0.044 / 0.12 dB
        (1000.0, "bilinear", 0.06, 0.25),  # measured 0.031 / 0.12 dB
        (10000.0, "bilinear", 0.001, 0.003),  # measured 0.0003 / 0.0012 dB
    ],
)
def test_digital_wk_magnitude_matches_analog(
    fs: float, method: str, tol_to_40_db: float, tol_to_80_db: float
) -> None:
    assert np.max(np.abs(_digital_error_db(fs, _F_LOW, method))) < tol_to_40_db
    assert np.max(np.abs(_digital_error_db(fs, _F_HIGH, method))) < tol_to_80_db


def test_bilinear_warping_is_why_fit_is_default() -> None:
    # At 400 Hz the plain prewarped bilinear design misses the 0.1 dB target at 40 Hz.
    assert np.max(np.abs(_digital_error_db(400.0, _F_LOW, "bilinear"))) > 0.1


@pytest.mark.parametrize("fs", [250.0, 400.0, 1000.0, 10000.0])
def test_fit_design_above_band_stays_bounded(fs: float) -> None:
    # No resonance or hole between the 100 Hz band edge and Nyquist.
    err = _digital_error_db(fs, np.linspace(100.0, 0.499 * fs, 400))
    assert err.min() > -0.1
    assert err.max() < 6.0


def test_fit_design_phase_is_a_small_pure_lead() -> None:
    fs = 400.0
    _, h = signal.sosfreqz(wk_sos(fs), worN=_F_LOW, fs=fs)
    dphi = np.degrees(np.unwrap(np.angle(h / wk_analog(_F_LOW))))
    slope, offset = np.polyfit(_F_LOW, dphi, 1)
    lead_samples = slope / 360.0 * fs
    assert 0.5 < lead_samples < 1.5
    assert abs(offset) < 0.5
    assert np.max(np.abs(dphi - (slope * _F_LOW + offset))) < 0.5  # deg, non-linear part


def test_fit_design_is_valid_across_the_rate_range() -> None:
    f = np.geomspace(0.5, 80.0, 200)
    for fs in np.geomspace(250.0, 1e5, 25):
        sos = wk_sos(float(fs))
        assert sos.shape == (4, 6)
        assert np.all(np.abs([np.roots(row[3:]) for row in sos]) < 1.0)  # stable poles
        assert np.max(np.abs(_digital_error_db(float(fs), f))) < 0.13


@pytest.mark.parametrize("fs", [400.0, 1000.0])
@pytest.mark.parametrize("f_hz", [1.0, 5.0, 10.0, 30.0])
def test_weighted_rms_of_sine(fs: float, f_hz: float) -> None:
    amplitude = 1.7
    t = np.arange(int(20 * fs)) / fs
    acc = amplitude * np.sin(2 * np.pi * f_hz * t)
    # 10 s settling: the 0.4 Hz high-pass transient decays as exp(-1.78 t).
    expected = amplitude / math.sqrt(2.0) * abs(wk_analog(f_hz))
    assert weighted_rms(acc, fs, skip_s=10.0) == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("fs", [400.0, 1000.0])
@pytest.mark.parametrize("method", ["fit", "bilinear"])
def test_streaming_filter_equals_batch(fs: float, method: str) -> None:
    rng = np.random.default_rng(2631)
    acc = 9.81 + rng.standard_normal(3000)  # offset like gravity exercises the high-pass
    batch = wk_filter(acc, fs, method)
    filt = WkFilter(fs, method)
    stream = np.array([filt.step(a) for a in acc])
    np.testing.assert_allclose(stream, batch, rtol=0.0, atol=1e-12)
    filt.reset()
    again = np.array([filt.step(a) for a in acc[:100]])
    np.testing.assert_allclose(again, batch[:100], rtol=0.0, atol=1e-12)


def test_vdv_and_crest_factor_of_sine() -> None:
    fs, f_hz, amplitude, duration = 1000.0, 3.0, 2.0, 10.0
    t = np.arange(int(duration * fs)) / fs
    a = amplitude * np.sin(2 * np.pi * f_hz * t)
    # integral of A^4 sin^4 over whole periods = (3/8) A^4 T.
    assert vdv(a, fs) == pytest.approx((3.0 / 8.0 * amplitude**4 * duration) ** 0.25, rel=1e-9)
    b = np.sin(2 * np.pi * 5.0 * t)  # 200 samples per period: the peak is sampled exactly
    assert crest_factor(b) == pytest.approx(math.sqrt(2.0), rel=1e-9)
    assert math.isnan(crest_factor(np.zeros(10)))


@pytest.mark.parametrize(
    ("a_w", "label"),
    [
        (0.0, "not uncomfortable"),
        (0.314, "not uncomfortable"),
        (0.315, "a little uncomfortable"),
        (0.45, "a little uncomfortable"),
        (0.55, "fairly uncomfortable"),  # overlap 0.5-0.63: the more severe reaction
        (0.9, "uncomfortable"),
        (1.3, "very uncomfortable"),
        (2.0, "extremely uncomfortable"),
        (5.0, "extremely uncomfortable"),
    ],
)
def test_comfort_category(a_w: float, label: str) -> None:
    assert comfort_category(a_w) == label
    assert label in {name for _, name in COMFORT_CATEGORIES}


# --------------------------------------------------------------------------------------------
# Ride metrics
# --------------------------------------------------------------------------------------------


def test_unweighted_rms() -> None:
    assert rms([3.0, -4.0]) == pytest.approx(math.sqrt(12.5))


def test_tyre_load_and_lift_off() -> None:
    f_static = 3000.0
    t = np.arange(10000) / 1000.0
    force = f_static * (1.0 + 0.2 * np.sin(2 * np.pi * 2.0 * t))
    assert tyre_load_rms(force, f_static) == pytest.approx(0.2 / math.sqrt(2.0), rel=1e-9)
    assert tyre_load_peak(force, f_static) == pytest.approx(0.2, rel=1e-9)
    assert lift_off_fraction(force) == 0.0

    assert lift_off_fraction([3000.0, 0.0, 0.0, 100.0, 0.0, 2000.0]) == pytest.approx(0.5)
    assert tyre_load_peak([3000.0, 0.0, 4500.0], f_static) == pytest.approx(1.0)

    # Clamped contact F = max(0, Fs (1 + 1.5 sin)): off the road while sin < -2/3,
    # i.e. a fraction 1/2 - asin(2/3)/pi of the time.
    n = 100_000
    theta = 2 * np.pi * np.arange(n) / n * 10
    clamped = np.maximum(0.0, f_static * (1.0 + 1.5 * np.sin(theta)))
    expected = 0.5 - math.asin(2.0 / 3.0) / math.pi
    assert lift_off_fraction(clamped) == pytest.approx(expected, abs=1e-3)


def test_travel_about_static() -> None:
    t = np.arange(5000) / 1000.0
    x_static, amp = 0.12, 0.03
    x = x_static + amp * np.sin(2 * np.pi * 1.0 * t)
    assert travel_rms(x, x_static) == pytest.approx(amp / math.sqrt(2.0), rel=1e-9)
    assert travel_peak(x, x_static) == pytest.approx(amp, rel=1e-9)


def test_episode_counting() -> None:
    assert count_episodes([False, True, True, False, True, False, False, True, True]) == 3
    assert count_episodes([True, False, True]) == 2  # a contact under way at t = 0 counts
    assert count_episodes([True, True, True]) == 1
    assert count_episodes([False] * 5) == 0
    assert count_episodes([0, 1, 1, 0, 1]) == 2
    # Bump stop engaged when a sinusoidal travel passes 80 % of its compression amplitude:
    # one contact per cycle, 7 cycles.
    t = np.arange(7000) / 1000.0
    x = 0.05 * np.sin(2 * np.pi * t)
    assert bump_stop_contacts(x < -0.04) == 7


def test_linear_damper_energy_over_whole_cycles() -> None:
    fs, f_hz, amp, c, cycles = 1000.0, 2.0, 0.02, 1500.0, 5
    w = 2 * np.pi * f_hz
    t = np.arange(int(cycles / f_hz * fs)) / fs
    v = amp * w * np.cos(w * t)
    expected = cycles * math.pi * c * w * amp**2  # pi c w X^2 per cycle
    assert damper_energy(c * v, v, fs) == pytest.approx(expected, rel=1e-9)
    # The car convention (force on the sprung mass, up) is the negative of tension.
    car = damper_energy(-c * v, v, fs, force_sign="upward_on_sprung")
    assert car == pytest.approx(expected, rel=1e-9)
    # A constant gas force does no net work over whole cycles.
    assert damper_energy(c * v - 197.0, v, fs) == pytest.approx(expected, rel=1e-9)


def test_pressure_cavitation_and_valve_activity() -> None:
    assert pressure_peak([1.0e5, 3.0e6, 2.0e5]) == 3.0e6
    flags = [False, True, True, False, False, False, True, False]
    assert cavitation_fraction(flags) == pytest.approx(3 / 8)
    fs = 1000.0
    t = np.arange(3001) / fs
    triangle = 1.0 - np.abs((2.0 * t) % 2.0 - 1.0)  # 0 -> 1 -> 0 once per second
    assert valve_activity(triangle, fs) == pytest.approx(2.0, rel=1e-6)
    assert valve_activity(np.full(10, 0.3), fs) == 0.0


def test_summarize_agrees_with_the_parts() -> None:
    fs = 500.0
    n = 6000
    rng = np.random.default_rng(1)
    t = np.arange(n) / fs
    acc = np.sin(2 * np.pi * 1.2 * t) + 0.3 * rng.standard_normal(n)
    tyre = np.maximum(0.0, 3500.0 * (1.0 + 0.4 * np.sin(2 * np.pi * 9.0 * t)))
    travel = 0.1 + 0.03 * np.sin(2 * np.pi * 1.2 * t)
    v = 0.03 * 2 * np.pi * 1.2 * np.cos(2 * np.pi * 1.2 * t)
    cmd = 0.5 + 0.5 * np.sin(2 * np.pi * 0.5 * t)
    m = summarize(
        fs,
        body_acc_mps2=acc,
        tyre_force_n=tyre,
        tyre_static_force_n=3500.0,
        travel_m=travel,
        travel_static_m=0.1,
        bump_stop_contact=travel < 0.075,
        damper_force_n=1200.0 * v,
        damper_velocity_mps=v,
        pressure_pa=2e6 + 1e5 * np.sin(t),
        cavitating=np.zeros(n, dtype=bool),
        valve_command=cmd,
        wk_skip_s=2.0,
    )
    a_w = wk_filter(acc, fs)[int(2.0 * fs) :]
    assert m.duration_s == pytest.approx(12.0)
    assert m.wk_rms_mps2 == pytest.approx(weighted_rms(acc, fs, skip_s=2.0))
    assert m.vdv_mps175 == pytest.approx(vdv(a_w, fs))
    assert m.wk_crest_factor_ratio == pytest.approx(crest_factor(a_w))
    assert m.acc_rms_mps2 == pytest.approx(rms(acc))
    assert m.tyre_load_rms_rel == pytest.approx(tyre_load_rms(tyre, 3500.0))
    assert m.lift_off_time_frac == pytest.approx(lift_off_fraction(tyre))
    assert m.travel_peak_m == pytest.approx(0.03, rel=1e-4)
    assert m.bump_stop_contacts_count == count_episodes(travel < 0.075) == 14
    assert m.damper_energy_j == pytest.approx(damper_energy(1200.0 * v, v, fs))
    assert m.damper_power_mean_w == pytest.approx(m.damper_energy_j / 12.0)
    assert m.cavitation_time_frac == 0.0
    assert m.valve_activity_per_s == pytest.approx(valve_activity(cmd, fs))

    d = m.as_dict()
    assert list(d) == [f.name for f in dataclasses.fields(RideMetrics)]
    assert None not in d.values()
    units = ("_s", "_mps2", "_mps175", "_ratio", "_rel", "_frac", "_m", "_count", "_j", "_w", "_pa")
    assert all(name.endswith(units) for name in d)

    only_acc = summarize(fs, body_acc_mps2=acc)
    assert only_acc.tyre_load_rms_rel is None and only_acc.damper_energy_j is None
    assert only_acc.wk_rms_mps2 == pytest.approx(weighted_rms(acc, fs))


# --------------------------------------------------------------------------------------------
# Bad input: ValueError naming the argument
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("fs", [200.0, 249.0, 2e5, 0.0, -1000.0, math.nan, math.inf])
def test_bad_sample_rate(fs: float) -> None:
    with pytest.raises(ValueError, match=r"^fs_hz"):
        wk_sos(fs)
    with pytest.raises(ValueError, match=r"^fs_hz"):
        WkFilter(fs)
    with pytest.raises(ValueError, match=r"^fs_hz"):
        weighted_rms(np.ones(1000), fs)


def test_bad_inputs_name_the_argument() -> None:
    ones = np.ones(10)
    cases = [
        (lambda: wk_sos(1000.0, method="impulse"), r"^method"),
        (lambda: wk_filter([], 1000.0), r"^acc is empty"),
        (lambda: weighted_rms([0.0, math.nan], 1000.0), r"^acc contains"),
        (lambda: weighted_rms(np.ones((3, 3)), 1000.0), r"^acc must be 1-D"),
        (lambda: weighted_rms(ones, 1000.0, skip_s=1.0), r"^skip_s"),
        (lambda: WkFilter(1000.0).step(math.nan), r"^a must be finite"),
        (lambda: vdv([], 1000.0), r"^acc_weighted is empty"),
        (lambda: crest_factor([1.0, math.inf]), r"^acc_weighted contains"),
        (lambda: comfort_category(-0.1), r"^a_w_rms"),
        (lambda: tyre_load_rms([], 3000.0), r"^tyre_force_n is empty"),
        (lambda: tyre_load_rms(ones, 0.0), r"^static_force_n"),
        (lambda: lift_off_fraction([1.0, math.nan]), r"^tyre_force_n contains"),
        (lambda: travel_rms(ones, math.nan), r"^static_travel_m"),
        (lambda: count_episodes([]), r"^flags is empty"),
        (lambda: count_episodes([0.0, 0.5]), r"^flags must be boolean"),
        (lambda: damper_energy(ones, np.ones(9), 1000.0), r"^velocity_mps has 9 samples"),
        (lambda: damper_energy(ones, [math.nan] * 10, 1000.0), r"^velocity_mps contains"),
        (lambda: damper_energy(ones, ones, 1000.0, force_sign="compression"), r"^force_sign"),
        (lambda: pressure_peak([]), r"^pressure_pa is empty"),
        (lambda: cavitation_fraction([0.0, 2.0]), r"^cavitating must be boolean"),
        (lambda: valve_activity([0.5], 1000.0), r"^command needs at least 2"),
        (lambda: summarize(1000.0), r"no series given"),
        (
            lambda: summarize(1000.0, body_acc_mps2=np.ones(500), valve_command=ones),
            r"^valve_command has 10",
        ),
        (lambda: summarize(1000.0, tyre_force_n=ones), r"^tyre_static_force_n is required"),
        (lambda: summarize(1000.0, travel_m=ones), r"^travel_static_m is required"),
        (lambda: summarize(1000.0, damper_force_n=ones), r"^damper_velocity_mps is required"),
        (lambda: summarize(1000.0, pressure_pa=[1.0, math.nan]), r"^pressure_pa contains"),
        (lambda: summarize(100.0, body_acc_mps2=ones), r"^fs_hz"),
        (lambda: summarize(1000.0, body_acc_mps2=ones, wk_skip_s=-1.0), r"^wk_skip_s"),
    ]
    for call, pattern in cases:
        with pytest.raises(ValueError, match=pattern):
            call()


# --------------------------------------------------------------------------------------------
# One metric set: METRICS are RideMetrics' fields; env episodes and time series give the same
# --------------------------------------------------------------------------------------------


def test_the_metric_set_is_ride_metrics() -> None:
    from shockenv.metrics import METRIC_KEYS, METRICS

    fields = [f.name for f in dataclasses.fields(RideMetrics)]
    assert list(METRIC_KEYS) == [f for f in fields if f != "duration_s"]
    assert len(set(METRIC_KEYS)) == len(METRIC_KEYS) and len({m.label for m in METRICS}) == len(METRICS)
    units = ("_mps2", "_mps175", "_ratio", "_rel", "_frac", "_m", "_count", "_j", "_w", "_pa", "_per_s")
    assert all(k.endswith(units) for k in METRIC_KEYS)
    # the names the shipped policy's results and eval.json are read by
    assert {"wk_rms_mps2", "tyre_load_rms_rel"} <= set(METRIC_KEYS)


def _env_steps(n: int, fs: float, rng: np.random.Generator) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Per-step series of an env whose steps are single physics samples (one substep each)."""
    acc = rng.standard_normal(n)
    a_w = wk_filter(acc, fs)
    tyre = np.maximum(0.0, 3000.0 * (1.0 + 0.6 * rng.standard_normal(n)))
    travel = 0.02 * rng.standard_normal(n)
    force, v = 800.0 * rng.standard_normal(n), rng.standard_normal(n)
    series = {
        "wk_acc_sq_mean_m2ps4": a_w**2, "wk_acc_4th_mean_m4ps8": a_w**4, "wk_acc_peak_mps2": np.abs(a_w),
        "acc_sq_mean_m2ps4": acc**2, "acc_sprung_mps2": acc, "tyre_load_rel_sq_mean": (tyre / 3000.0 - 1.0) ** 2,
        "tyre_force_n": tyre, "lift_off": tyre <= 0.0, "travel_m": travel, "bump_stop": np.abs(travel) > 0.03,
        "damper_work_j": force * v / fs, "peak_pressure_pa": 2e6 + 1e5 * rng.standard_normal(n),
        "cavitation": rng.random(n) < 0.1,
    }
    return series, np.column_stack([rng.random(n), rng.random(n)])


def test_env_steps_and_time_series_give_the_same_metrics() -> None:
    """from_env_steps (the benchmark's and training's path) and summarize (time series) are one
    metric set: on a record whose steps are single samples they agree metric by metric."""
    from shockenv.metrics import METRIC_KEYS, from_env_steps

    fs, n = 500.0, 3000
    series, valves = _env_steps(n, fs, np.random.default_rng(3))
    env = from_env_steps(series, 1.0 / fs, 3000.0, valves[:, :1])
    ts = summarize(fs, body_acc_mps2=series["acc_sprung_mps2"], tyre_force_n=series["tyre_force_n"],
                   tyre_static_force_n=3000.0, travel_m=series["travel_m"], travel_static_m=0.0,
                   bump_stop_contact=series["bump_stop"], damper_force_n=series["damper_work_j"] * fs,
                   damper_velocity_mps=np.ones(n), pressure_pa=series["peak_pressure_pa"],
                   cavitating=series["cavitation"], valve_command=valves[:, 0])
    for key in METRIC_KEYS:
        assert getattr(env, key) == pytest.approx(getattr(ts, key), rel=1e-9, abs=1e-12), key
    assert env.duration_s == pytest.approx(ts.duration_s)
    # several valve entries: the mean of each entry's activity
    both = from_env_steps(series, 1.0 / fs, 3000.0, valves)
    assert both.valve_activity_per_s == pytest.approx(np.mean([valve_activity(valves[:, j], fs) for j in (0, 1)]))


def test_from_env_steps_names_bad_series() -> None:
    from shockenv.metrics import from_env_steps

    series, _ = _env_steps(10, 500.0, np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"missing per-step series \['lift_off'\]"):
        from_env_steps({k: v for k, v in series.items() if k != "lift_off"}, 0.002, 3000.0)
    with pytest.raises(ValueError, match=r"^travel_m has 9 samples"):
        from_env_steps({**series, "travel_m": series["travel_m"][:9]}, 0.002, 3000.0)
    with pytest.raises(ValueError, match=r"^wk_acc_sq_mean_m2ps4 is empty"):
        from_env_steps({k: v[:0] for k, v in series.items()}, 0.002, 3000.0)
    with pytest.raises(ValueError, match=r"^dt_s"):
        from_env_steps(series, 0.0, 3000.0)
