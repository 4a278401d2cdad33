"""Physics and API tests of shockenv.road: ISO 8608 spectra, events, composition, time view."""

from __future__ import annotations

import pickle
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from shockenv import road

# ISO 8608 values written out here, independently of the library, so a wrong table entry, the
# class upper limit (x2) or an off-by-one class (x4) in the library fails the tests.
GD_N0_M3 = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6, "E": 4096e-6, "F": 16384e-6,
            "G": 65536e-6, "H": 262144e-6}
N0_CPM = 0.1
DX_M = 0.05
LENGTH_M = 5000.0
N_MIN_CPM = 0.011
N_MAX_CPM = 10.0  # library default at DX_M = 0.05 (= Nyquist)
SEEDS = {"A": 11, "C": 12, "E": 13}


def theory_gd(n_cpm: np.ndarray, road_class: str) -> np.ndarray:
    """ISO 8608 Gd(n) in m^3 for w = 2."""
    return GD_N0_M3[road_class] * (n_cpm / N0_CPM) ** -2


def theory_rms(road_class: str, n_min: float, n_max: float) -> float:
    """sqrt(integral Gd dn): for w = 2 the integral is Gd(n0) n0^2 (1/n_min - 1/n_max)."""
    return float(np.sqrt(GD_N0_M3[road_class] * N0_CPM**2 * (1.0 / n_min - 1.0 / n_max)))


@pytest.fixture(scope="module")
def long_profiles() -> dict[str, road.RoadProfile]:
    """One 5 km profile per tested class, generated once for the module."""
    return {
        cls: road.generate_iso8608(np.random.default_rng(seed), cls, LENGTH_M, DX_M)
        for cls, seed in SEEDS.items()
    }


# --- ISO 8608 spectrum -------------------------------------------------------------------------


def test_class_table_and_psd() -> None:
    assert dict(road.ISO8608_GD_N0) == GD_N0_M3
    assert road.N0 == N0_CPM and road.WAVINESS == 2.0
    for cls, gd0 in GD_N0_M3.items():
        assert road.psd_displacement(N0_CPM, cls) == pytest.approx(gd0, rel=1e-12)
    n = np.array([0.02, 0.1, 0.5, 3.0])
    np.testing.assert_allclose(road.psd_displacement(n, "C"), theory_gd(n, "C"), rtol=1e-12)
    # Gd(n0) given directly, lower-case letters, other waviness.
    np.testing.assert_allclose(road.psd_displacement(n, 256e-6), theory_gd(n, "C"), rtol=1e-12)
    assert road.psd_displacement(0.2, "c") == pytest.approx(64e-6)
    assert road.psd_displacement(0.2, "C", waviness=3.0) == pytest.approx(256e-6 / 8)
    # Consecutive classes are a factor 4 apart in PSD (a factor 2 in RMS).
    letters = sorted(GD_N0_M3)
    for low, high in zip(letters[:-1], letters[1:]):
        ratio = road.psd_displacement(1.0, high) / road.psd_displacement(1.0, low)
        assert ratio == pytest.approx(4.0)
    assert road.displacement_rms("C", 0.011, 10.0) == pytest.approx(
        theory_rms("C", 0.011, 10.0), rel=1e-12
    )


@pytest.mark.parametrize("road_class", ["A", "C", "E"])
def test_welch_psd_matches_iso8608(
    long_profiles: dict[str, road.RoadProfile], road_class: str
) -> None:
    z = long_profiles[road_class].z_m
    # One-sided density (the default for real input): integrates to the variance over n.
    n, psd = signal.welch(z, fs=1.0 / DX_M, window="hann", nperseg=4096, scaling="density")
    # Tolerance: with N = 100001 samples, nperseg 4096 and 50 % overlap there are K ~ 47 segments;
    # for a Hann window at 50 % overlap the per-bin variance is ~1.06/K, a relative standard
    # deviation of ~0.15. The narrowest octave (1/16..1/8 cycles/m) averages 13 bins, ~9
    # independent (adjacent Hann bins are correlated), so its band mean has sigma ~0.05 and wider
    # bands less: +-25 % is ~5 sigma, yet a factor 2 (class limit, one- vs two-sided PSD) fails.
    # That is the Gaussian-process figure; these fixed-amplitude random-phase roads scatter less
    # (over 200 seeds the narrowest band's ratio had an r.m.s. deviation of 0.02, max 0.05).
    edges = [1 / 16, 1 / 8, 1 / 4, 1 / 2, 1.0, 2.0]
    ratios = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        band = (n >= lo) & (n < hi)
        ratios.append(float(np.mean(psd[band] / theory_gd(n[band], road_class))))
    np.testing.assert_allclose(ratios, 1.0, atol=0.25, err_msg=f"band ratios {ratios}")


@pytest.mark.parametrize("road_class", ["A", "C", "E"])
def test_rms_matches_band_integral(
    long_profiles: dict[str, road.RoadProfile], road_class: str
) -> None:
    z = long_profiles[road_class].z_m
    rms = float(np.sqrt(np.mean(z**2)))
    assert rms == pytest.approx(theory_rms(road_class, N_MIN_CPM, N_MAX_CPM), rel=0.03)


def test_band_limits_respected() -> None:
    # Default n_max is capped at the Nyquist frequency of a coarse grid: 1/(2*0.2) = 2.5 cycles/m.
    coarse = road.generate_iso8608(np.random.default_rng(3), "C", 5000.0, 0.2)
    rms = float(np.sqrt(np.mean(coarse.z_m**2)))
    assert rms == pytest.approx(theory_rms("C", N_MIN_CPM, 2.5), rel=0.03)
    # Explicit band: RMS of the band, and (almost) no power above n_max.
    banded = road.generate_iso8608(
        np.random.default_rng(4), "C", 2000.0, DX_M, n_min=0.05, n_max=1.0
    )
    rms = float(np.sqrt(np.mean(banded.z_m**2)))
    assert rms == pytest.approx(theory_rms("C", 0.05, 1.0), rel=0.03)
    n, psd = signal.welch(banded.z_m, fs=1.0 / DX_M, nperseg=2048)
    above = n > 1.3
    assert np.max(psd[above] / theory_gd(n[above], "C")) < 1e-3


def test_class_doubling_quadruples_variance() -> None:
    # Different seeds, so this is a statistical check and not just z_B = 2 z_A.
    a = road.generate_iso8608(np.random.default_rng(21), "A", LENGTH_M, DX_M)
    b = road.generate_iso8608(np.random.default_rng(22), "B", LENGTH_M, DX_M)
    assert np.var(b.z_m) / np.var(a.z_m) == pytest.approx(4.0, rel=0.05)


def test_seeding_uses_only_the_given_generator() -> None:
    before = np.random.get_state()
    first = road.generate_iso8608(np.random.default_rng(7), "C", 300.0, DX_M)
    after = np.random.get_state()
    assert before[0] == after[0] and np.array_equal(before[1], after[1]) and before[2:] == after[2:]
    again = road.generate_iso8608(np.random.default_rng(7), "C", 300.0, DX_M)
    other = road.generate_iso8608(np.random.default_rng(8), "C", 300.0, DX_M)
    np.testing.assert_array_equal(first.z_m, again.z_m)
    np.testing.assert_array_equal(first.x_m, np.arange(first.x_m.size) * DX_M)
    assert first.x_m[-1] >= 300.0
    assert not np.allclose(first.z_m, other.z_m)
    # The generator is consumed: a second call on the same generator gives a new road.
    rng = np.random.default_rng(7)
    road.generate_iso8608(rng, "C", 300.0, DX_M)
    assert not np.allclose(road.generate_iso8608(rng, "C", 300.0, DX_M).z_m, first.z_m)
    for bad_rng in (7, np.random.RandomState(7), None):
        with pytest.raises(TypeError, match="rng"):
            road.generate_iso8608(bad_rng, "C", 300.0, DX_M)  # type: ignore[arg-type]


def test_simulation_road_is_the_clipped_iso8608_road() -> None:
    """``iso8608_road`` is the one builder of the env's and the benchmark's roads."""
    a = road.iso8608_road(np.random.default_rng(4), "C", 300.0, n_min=0.02, n_max=50.0)
    b = road.generate_iso8608(np.random.default_rng(4), "C", 300.0, road.ROAD_DX_M, n_min=0.02,
                              n_max=0.5 / road.ROAD_DX_M)
    assert np.array_equal(a.x_m, b.x_m) and np.array_equal(a.z_m, b.z_m)
    c = road.iso8608_road(np.random.default_rng(4), "C", 300.0, n_max=5.0)
    d = road.generate_iso8608(np.random.default_rng(4), "C", 300.0, 0.05, n_max=5.0)
    assert np.array_equal(c.z_m, d.z_m)
    with pytest.raises(ValueError, match="dx_m"):
        road.iso8608_road(np.random.default_rng(4), "C", 300.0, dx_m=0.0)


def test_generation_is_fast() -> None:
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    road.generate_iso8608(rng, "D", 2000.0, 0.05)
    # Takes ~5 ms; the bound leaves a wide margin for a loaded CI machine.
    assert time.perf_counter() - start < 1.0


# --- RoadProfile and the time-domain view ------------------------------------------------------


def test_profile_interpolation_slope_and_preview() -> None:
    p = road.RoadProfile([0.0, 1.0, 3.0], [0.0, 0.2, -0.2])
    assert p.length_m == 3.0
    np.testing.assert_allclose(p.height([-1.0, 0.5, 2.0, 5.0]), [0.0, 0.1, 0.0, -0.2])
    # Right-continuous segment slope, zero outside (constant extension).
    np.testing.assert_allclose(p.slope([-1.0, 0.0, 0.5, 1.0, 2.9, 3.0, 4.0]),
                               [0.0, 0.2, 0.2, -0.2, -0.2, 0.0, 0.0])
    assert np.ndim(p.height(0.5)) == 0 and np.ndim(p.slope(0.5)) == 0
    ahead = p.preview(np.array([0.0, 1.0]), [0.0, 0.5, 1.0])
    assert ahead.shape == (2, 3)
    np.testing.assert_allclose(ahead, [[0.0, 0.1, 0.2], [0.2, 0.1, 0.0]])
    assert p.preview(0.0, [1.0]).shape == (1,)
    with pytest.raises(ValueError):
        p.x_m[0] = 1.0  # read-only: a profile cannot change under a simulation
    copy = pickle.loads(pickle.dumps(p))  # subprocess vector envs pickle their roads
    np.testing.assert_array_equal(copy.z_m, p.z_m)
    assert not copy.x_m.flags.writeable
    shifted = p.translated(distance_m=10.0, height_m=-0.2)
    np.testing.assert_allclose(shifted.x_m, [10.0, 11.0, 13.0])
    np.testing.assert_allclose(shifted.z_m, [-0.2, 0.0, -0.4])


@settings(max_examples=200, deadline=None)
@given(steps=st.lists(st.floats(1e-3, 10.0), min_size=1, max_size=60),
       queries=st.lists(st.one_of(st.floats(-5.0, 400.0), st.sampled_from([0.0, 1.0, np.inf, -np.inf, np.nan])),
                        max_size=80),
       on_samples=st.lists(st.integers(0, 60), max_size=20), ascending=st.booleans())
def test_slope_indexes_exactly_as_numpy_searchsorted(steps, queries, on_samples, ascending) -> None:
    """``slope`` finds its segment with a compiled walk (``profile._search_right``) for 1-D
    float queries: it must pick exactly numpy's ``searchsorted(side="right")`` index, for
    ascending queries (the env's road samples), queries that step back, queries on the
    samples themselves, beyond the ends, infinite and NaN."""
    from shockenv.road.profile import _search_right

    x = np.cumsum(np.array(steps))
    q = np.array(queries + [x[min(i, x.size - 1)] for i in on_samples], dtype=float)
    if ascending:
        q = np.sort(q)
    assert np.array_equal(_search_right(x, q), np.searchsorted(x, q, side="right"))
    if x.size >= 2:
        p = road.RoadProfile(x, np.sin(x))
        expected = p._dzdx[np.searchsorted(p._x, q, side="right")]
        assert np.array_equal(p.slope(q), expected, equal_nan=True)
        frozen, strided = q.copy(), np.repeat(q, 2)[::2]  # the queries numpy searches instead
        frozen.flags.writeable = False
        assert np.array_equal(p.slope(frozen), expected, equal_nan=True)
        assert np.array_equal(p.slope(strided), expected, equal_nan=True)


@pytest.mark.parametrize(
    ("x", "z", "match"),
    [
        ([0.0, 1.0, 1.0], [0.0, 0.0, 0.0], r"x_m must be strictly increasing; x_m\[2\]"),
        ([0.0, 1.0], [0.0, 0.0, 0.0], "same length"),
        ([0.0], [0.0], "at least 2"),
        ([0.0, 1.0], [0.0, np.nan], r"z_m must be finite; z_m\[1\]"),
        ([[0.0, 1.0]], [[0.0, 1.0]], "x_m must be 1-D"),
    ],
)
def test_profile_rejects_bad_samples(x: list, z: list, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        road.RoadProfile(x, z)


def test_at_speed_derivative_matches_finite_differences() -> None:
    speed = 12.0
    bump = road.bump(0.04, 0.6, dx_m=0.005)
    t, z, zdot = bump.at_speed(speed)  # at the profile's own samples
    np.testing.assert_allclose(t, bump.x_m / speed)
    # zdot is the exact derivative of the interpolated road: forward differences on the samples.
    np.testing.assert_allclose(zdot[:-1], np.diff(z) / np.diff(t), rtol=1e-12, atol=1e-12)
    assert zdot[-1] == 0.0  # flat beyond the end
    # Resampled view, against the analytic derivative of the cosine bump, and the exact methods.
    view = bump.at_speed(speed, dt_s=1e-4)
    assert view.t_s[-1] == pytest.approx(0.6 / speed) and view.duration_s == pytest.approx(0.05)
    x = speed * view.t_s
    exact = speed * 0.02 * (2 * np.pi / 0.6) * np.sin(2 * np.pi * x / 0.6)
    # A segment's chord slope equals dz/dx somewhere inside it (mean value theorem), so the
    # piecewise-constant slope is within max|z''| * dx of the true one.
    bound = speed * 0.02 * (2 * np.pi / 0.6) ** 2 * 0.005
    np.testing.assert_allclose(view.zdot_mps[:-1], exact[:-1], atol=bound)
    np.testing.assert_allclose(view.height(view.t_s), view.z_m)
    np.testing.assert_allclose(view.velocity(view.t_s), view.zdot_mps)
    # Integrating the road velocity gives back the road height.
    fine = np.linspace(0.0, 0.05, 200001)
    rebuilt = np.concatenate([[0.0], np.cumsum(view.velocity(fine[:-1]) * np.diff(fine))])
    np.testing.assert_allclose(rebuilt, view.height(fine), atol=1e-4 * 0.04)


def test_at_speed_frequency_of_spatial_sine() -> None:
    speed, wavelength, amplitude = 10.0, 2.0, 0.01
    # 10 wavelengths, sampled at 1 kHz: 2 s, a whole number of periods of f = V / wavelength = 5 Hz.
    t, z, zdot = road.sine(amplitude, wavelength, 10 * wavelength).at_speed(speed, dt_s=1e-3)
    t, z, zdot = t[:-1], z[:-1], zdot[:-1]  # drop the repeated end point: exactly periodic
    freqs = np.fft.rfftfreq(t.size, d=1e-3)
    for series, expected_amplitude in ((z, amplitude), (zdot, 2 * np.pi * 5.0 * amplitude)):
        spectrum = np.abs(np.fft.rfft(series)) * 2 / t.size
        assert freqs[np.argmax(spectrum)] == pytest.approx(speed / wavelength)
        assert spectrum.max() == pytest.approx(expected_amplitude, rel=0.01)


# --- Events ------------------------------------------------------------------------------------


def test_bump_and_speed_hump_geometry() -> None:
    b = road.bump(0.05, 0.5)
    assert b.length_m == pytest.approx(0.5) and b.x_m[0] == 0.0
    assert b.z_m.max() == pytest.approx(0.05, rel=1e-12)
    assert b.x_m[np.argmax(b.z_m)] == pytest.approx(0.25)
    assert b.z_m[0] == 0.0 and b.z_m[-1] == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_allclose(b.z_m, 0.025 * (1 - np.cos(2 * np.pi * b.x_m / 0.5)), atol=1e-15)
    assert np.max(np.diff(b.x_m)) <= 0.01 + 1e-12

    hump = road.speed_hump()  # residential defaults
    assert hump.length_m == pytest.approx(3.7)
    assert hump.z_m.max() == pytest.approx(0.075, rel=1e-12)
    assert hump.x_m[np.argmax(hump.z_m)] == pytest.approx(1.85)
    assert abs(hump.z_m[0]) < 1e-15 and abs(hump.z_m[-1]) < 1e-15
    # Every sample lies on the circle through both ends and the crest.
    radius = (1.85**2 + 0.075**2) / (2 * 0.075)
    np.testing.assert_allclose(
        np.hypot(hump.x_m - 1.85, hump.z_m - (0.075 - radius)), radius, rtol=1e-12
    )
    cosine = road.speed_hump(shape="cosine")
    assert cosine.z_m.max() == pytest.approx(0.075) and cosine.length_m == pytest.approx(3.7)


def test_pothole_and_step_geometry() -> None:
    smooth = road.pothole(0.06, 0.8)
    assert smooth.z_m.min() == pytest.approx(-0.06, rel=1e-12)
    assert smooth.x_m[np.argmin(smooth.z_m)] == pytest.approx(0.4)
    assert smooth.length_m == pytest.approx(0.8) and smooth.z_m[-1] == pytest.approx(0.0, abs=1e-15)

    sharp = road.pothole(0.05, 0.5, edge="sharp")
    bottom = (sharp.x_m >= 0.01) & (sharp.x_m <= 0.49)
    np.testing.assert_allclose(sharp.z_m[bottom], -0.05)
    assert sharp.slope(0.005) == pytest.approx(-0.05 / 0.01)
    assert sharp.slope(0.495) == pytest.approx(0.05 / 0.01)
    flat_bottom = road.pothole(0.05, 0.5, edge="smooth", edge_length_m=0.1)
    assert flat_bottom.height(0.25) == pytest.approx(-0.05)
    assert flat_bottom.height(0.05) == pytest.approx(-0.025)  # half-way down the cosine wall

    up = road.step(0.03)
    assert up.length_m == pytest.approx(0.02) and up.z_m[-1] == pytest.approx(0.03)
    assert up.height(5.0) == pytest.approx(0.03)  # stays up beyond the ramp
    # Half-cosine ramp: peak slope pi/2 * h / ramp in the middle, slope -> 0 at the ends (the
    # first chord slope is ~peak * pi / (2 * intervals) = 4 % of the peak with 40 intervals).
    peak = np.pi / 2 * 0.03 / 0.02
    assert np.max(up.slope(up.x_m)) == pytest.approx(peak, rel=0.01)
    fine = road.step(0.03, dx_m=0.0005)
    assert fine.slope(0.0) < 0.05 * peak and fine.slope(0.02 - 1e-6) < 0.05 * peak
    down = road.step(-0.03, edge="sharp", ramp_length_m=0.01)
    assert down.z_m[-1] == pytest.approx(-0.03) and down.slope(0.005) == pytest.approx(-3.0)


def test_swept_sine_frequency_law_and_amplitude_modes() -> None:
    speed, duration = 20.0, 20.0
    for sweep in ("log", "linear"):
        p = road.swept_sine(0.005, 1.0, 16.0, duration, speed, sweep=sweep)
        assert p.length_m == pytest.approx(speed * duration)
        t, z, _ = p.at_speed(speed, dt_s=1e-3)
        # Upward zero crossings, interpolated between samples: one per period.
        i = np.flatnonzero((z[:-1] < 0) & (z[1:] >= 0))
        crossings = t[i] - z[i] * (t[i + 1] - t[i]) / (z[i + 1] - z[i])
        measured = 1.0 / np.diff(crossings)  # mean frequency over each period
        middle = 0.5 * (crossings[:-1] + crossings[1:])
        if sweep == "log":
            law = 1.0 * 16.0 ** (middle / duration)
        else:
            law = 1.0 + 15.0 * middle / duration
        np.testing.assert_allclose(measured, law, rtol=0.01)
        assert middle[0] < 2.0 and middle[-1] > duration - 0.1  # checked over the whole sweep
    # Constant displacement vs constant road-velocity amplitude.
    disp = road.swept_sine(0.005, 1.0, 16.0, duration, speed, amplitude_mode="displacement")
    vel = road.swept_sine(0.005, 1.0, 16.0, duration, speed, amplitude_mode="velocity")
    for p, kind in ((disp, "displacement"), (vel, "velocity")):
        _, z, zdot = p.at_speed(speed, dt_s=1e-3)
        head, tail = slice(0, 3000), slice(-3000, None)  # first / last 3 s
        series = z if kind == "displacement" else zdot
        assert np.max(np.abs(series[tail])) == pytest.approx(np.max(np.abs(series[head])), rel=0.05)
    assert np.max(np.abs(vel.z_m[-100:])) < 0.005 / 10  # displacement falls as 1/f


def test_concatenate_and_sequence_are_continuous() -> None:
    parts = [road.step(0.05), road.bump(0.02, 0.4), road.sine(0.01, 1.0, 3.0, phase_rad=1.0)]
    track = road.concatenate(parts)
    assert track.length_m == pytest.approx(sum(p.length_m for p in parts))
    assert np.all(np.diff(track.x_m) > 0)
    # Each segment keeps its shape, offset to start where the previous one ended.
    start_x, start_z = 0.0, 0.0
    for p in parts:
        local = np.linspace(p.x_m[0], p.x_m[-1], 101)
        np.testing.assert_allclose(
            track.height(start_x + local - p.x_m[0]), start_z + p.height(local) - p.z_m[0],
            atol=1e-12,
        )
        start_x += p.length_m
        start_z += p.z_m[-1] - p.z_m[0]
    # No jumps at the joins: height changes between samples stay within the segments' own.
    assert np.max(np.abs(np.diff(track.z_m))) <= max(np.max(np.abs(np.diff(p.z_m))) for p in parts)

    seq = road.sequence([road.bump(0.02, 0.4), road.pothole(0.03, 0.5)], gap_m=5.0,
                        lead_in_m=10.0, lead_out_m=2.0)
    assert seq.length_m == pytest.approx(10.0 + 0.4 + 5.0 + 0.5 + 2.0)
    assert seq.height(5.0) == 0.0 and seq.height(10.2) == pytest.approx(0.02)
    assert seq.height(15.4 + 0.25) == pytest.approx(-0.03)
    with pytest.raises(ValueError, match="profiles"):
        road.concatenate([])
    with pytest.raises(TypeError, match=r"profiles\[1\]"):
        road.concatenate([road.flat(1.0), "bump"])  # type: ignore[list-item]


def test_csv_round_trip_and_validation(tmp_path: Path) -> None:
    original = road.generate_iso8608(np.random.default_rng(5), "D", 50.0, 0.1)
    path = tmp_path / "road.csv"
    original.to_csv(path)
    assert path.read_text().splitlines()[0] == "distance_m,height_m"
    loaded = road.from_csv(path)
    np.testing.assert_array_equal(loaded.x_m, original.x_m)
    np.testing.assert_array_equal(loaded.z_m, original.z_m)

    hand = tmp_path / "hand.csv"
    hand.write_text("x [m], z [m]\n0, 0\n1.5, 0.01\n3, 0\n")
    np.testing.assert_allclose(road.from_csv(hand).z_m, [0.0, 0.01, 0.0])

    cases = {
        "back.csv": ("distance_m,height_m\n0,0\n2,0\n1,0\n", r"strictly increasing; x_m\[2\]"),
        "nan.csv": ("distance_m,height_m\n0,0\n1,nan\n", "finite"),
        "noheader.csv": ("0,0\n1,0\n2,0\n", "header"),
        "three.csv": ("a,b,c\n0,0,0\n1,0,0\n", "2 columns"),
    }
    for name, (text, match) in cases.items():
        bad = tmp_path / name
        bad.write_text(text)
        with pytest.raises(ValueError, match=match) as info:
            road.from_csv(bad)
        assert "path" in str(info.value) and name in str(info.value)


# --- Argument validation -----------------------------------------------------------------------


def _rng() -> np.random.Generator:
    return np.random.default_rng(0)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: road.generate_iso8608(_rng(), "C", 0.0, 0.05), "length_m"),
        (lambda: road.generate_iso8608(_rng(), "C", -5.0, 0.05), "length_m"),
        (lambda: road.generate_iso8608(_rng(), "C", 100.0, 0.0), "dx_m"),
        (lambda: road.generate_iso8608(_rng(), "C", 100.0, 0.05, n_max=20.0), "dx_m"),
        (lambda: road.generate_iso8608(_rng(), "C", 100.0, 0.05, n_min=2.0, n_max=1.0), "n_max"),
        (lambda: road.generate_iso8608(_rng(), "C", 100.0, 0.05, n_min=-0.1), "n_min"),
        (lambda: road.generate_iso8608(_rng(), "C", 1000.0, 60.0), "dx_m"),
        (lambda: road.generate_iso8608(_rng(), "I", 100.0), "road_class"),
        (lambda: road.generate_iso8608(_rng(), -1e-6, 100.0), "road_class"),
        (lambda: road.generate_iso8608(_rng(), "C", float("nan")), "length_m"),
        (lambda: road.psd_displacement(0.0, "C"), "n"),
        (lambda: road.displacement_rms("C", 1.0, 0.5), "n_max"),
        (lambda: road.bump(0.0, 0.5), "height_m"),
        (lambda: road.bump(0.05, -0.5), "length_m"),
        (lambda: road.speed_hump(shape="square"), "shape"),
        (lambda: road.pothole(-0.05, 0.5), "depth_m"),
        (lambda: road.pothole(0.05, 0.5, edge="jagged"), "edge"),
        (lambda: road.pothole(0.05, 0.5, edge_length_m=0.3), "edge_length_m"),
        (lambda: road.step(0.05, ramp_length_m=0.0), "ramp_length_m"),
        (lambda: road.sine(0.01, 0.05, 1.0), "dx_m"),
        (lambda: road.sine(0.01, 0.0, 1.0), "wavelength_m"),
        (lambda: road.swept_sine(0.01, 0.0, 10.0, 5.0, 10.0), "f_start_hz"),
        (lambda: road.swept_sine(0.01, 2.0, 2.0, 5.0, 10.0), "f_end_hz"),
        (lambda: road.swept_sine(0.01, 1.0, 10.0, 5.0, 10.0, sweep="cubic"), "sweep"),
        (lambda: road.swept_sine(0.01, 1.0, 10.0, 5.0, 10.0, amplitude_mode="force"),
         "amplitude_mode"),
        (lambda: road.swept_sine(0.01, 1.0, 100.0, 5.0, 10.0, dx_m=0.05), "dx_m"),
        (lambda: road.swept_sine(0.01, 1.0, 10.0, 5.0, 0.0), "speed_mps"),
        (lambda: road.flat(0.0).at_speed(10.0), "length_m"),
        (lambda: road.flat(1.0).at_speed(0.0), "speed_mps"),
        (lambda: road.flat(1.0).at_speed(10.0, dt_s=-1.0), "dt_s"),
        (lambda: road.flat(1.0).preview(0.0, [[1.0]]), "distances_m"),
        (lambda: road.sequence([road.flat(1.0)], gap_m=-1.0), "gap_m"),
    ],
)
def test_bad_arguments_name_the_argument(call, name: str) -> None:
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()


# --- random events on a road ---------------------------------------------------------------
def test_scatter_events_zero_rate_returns_the_base_road():
    rng = np.random.default_rng(0)
    base = road.generate_iso8608(rng, "B", 200.0, 0.05)
    assert road.scatter_events(rng, base, 0.0) is base


def test_scatter_events_adds_each_event_on_top_of_the_base_road():
    """Replaying the draws gives the events; the result is the base plus their sum, on a grid that
    holds every base and event sample; the mean count follows the rate."""
    base = road.generate_iso8608(np.random.default_rng(1), "C", 400.0, 0.05)
    profile = road.scatter_events(np.random.default_rng(7), base, 20.0)
    replay = np.random.default_rng(7)
    n = int(replay.poisson(20.0 * base.length_m / 1000.0))
    assert n > 0
    expected = base.height(profile.x_m).astype(float)
    for _ in range(n):
        ev = road.random_event(replay)
        start = base.x_m[0] + 5.0 + float(replay.uniform(0.0, base.length_m - 10.0 - ev.length_m))
        expected += ev.height(profile.x_m - start)
        assert np.isin(np.round(ev.x_m + start, 9), np.round(profile.x_m, 9)).all()
    np.testing.assert_allclose(profile.z_m, expected, rtol=0, atol=1e-12)
    assert np.isin(base.x_m, profile.x_m).all()
    counts = [int(np.random.default_rng(s).poisson(20.0 * 0.4)) for s in range(200)]
    assert abs(np.mean(counts) - 8.0) < 1.0


def test_random_events_stay_in_their_ranges():
    rng = np.random.default_rng(3)
    for _ in range(60):
        ev = road.random_event(rng)
        peak = float(np.abs(ev.z_m).max())
        assert 0.015 <= peak <= 0.09 + 1e-12 and ev.length_m <= 4.5 + 1e-9


def test_scatter_events_rejects_a_negative_rate():
    base = road.flat(100.0)
    with pytest.raises(ValueError, match="events_per_km"):
        road.scatter_events(np.random.default_rng(0), base, -1.0)
