"""Random road profiles with the ISO 8608 displacement spectrum.

ISO 8608 (Mechanical vibration -- Road surface profiles -- Reporting of measured data)
describes road roughness by the one-sided displacement power spectral density in spatial
frequency ``n`` (cycles/m),

    Gd(n) = Gd(n0) * (n / n0) ** -w,   n0 = 0.1 cycles/m,   w = 2,

with roughness classes A (very good) to H (very poor) whose class value ``Gd(n0)`` is the
geometric mean of the class limits (each limit a factor 2 either side; the classes are a factor 4
apart). Using the upper limit as the class value, a common slip, doubles the variance.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np
import scipy.fft
from numpy.typing import ArrayLike, NDArray

from shockenv import _checks
from shockenv.road.profile import RoadProfile

#: ISO 8608 class letter -> geometric-mean displacement PSD ``Gd(n0)`` in m^3 at ``n0``.
ISO8608_GD_N0: Mapping[str, float] = MappingProxyType(
    {
        "A": 16e-6,
        "B": 64e-6,
        "C": 256e-6,
        "D": 1024e-6,
        "E": 4096e-6,
        "F": 16384e-6,
        "G": 65536e-6,
        "H": 262144e-6,
    }
)

#: ISO 8608 reference spatial frequency ``n0`` in cycles/m.
N0: float = 0.1

#: ISO 8608 waviness ``w`` (PSD slope exponent, dimensionless) used for the classes.
WAVINESS: float = 2.0

#: Default upper spatial frequency in cycles/m (~tyre enveloping limit, ISO 8608).
DEFAULT_N_MAX: float = 10.0

#: Grid spacing in m of the roads the env and the benchmark draw (:func:`iso8608_road`).
ROAD_DX_M: float = 0.05

# The harmonic grid is at least this many lines per n_min, so the long waves that carry most of
# the variance for w = 2 are represented by many harmonics even for short profiles.
_LINES_PER_N_MIN = 10


def gd_n0(road_class: str | float) -> float:
    """``Gd(n0)`` in m^3 from a class letter (case-insensitive) or a positive value in m^3."""
    if isinstance(road_class, str):
        key = road_class.strip().upper()
        if key not in ISO8608_GD_N0:
            raise ValueError(
                f"road_class must be one of {sorted(ISO8608_GD_N0)} or Gd(n0) in m^3, "
                f"got {road_class!r}"
            )
        return ISO8608_GD_N0[key]
    return _checks.positive("road_class", road_class)


def psd_displacement(
    n: ArrayLike, road_class: str | float, waviness: float = WAVINESS
) -> NDArray[np.float64] | np.float64:
    """One-sided spatial displacement PSD ``Gd(n)`` of ISO 8608 in m^3.

    Parameters
    ----------
    n : array_like
        Spatial frequency in cycles/m, > 0.
    road_class : str or float
        ISO 8608 class letter ``"A"``..``"H"`` (geometric-mean ``Gd(n0)`` of the class, see
        :data:`ISO8608_GD_N0`), or ``Gd(n0)`` itself in m^3.
    waviness : float, optional
        Exponent ``w`` (dimensionless), 2 in ISO 8608.

    Returns
    -------
    numpy.ndarray or numpy.float64
        ``Gd(n0) * (n / n0) ** -w`` in m^3, same shape as ``n``.

    Raises
    ------
    ValueError
        If ``road_class`` is unknown or not positive, or any ``n`` is not finite and > 0.
    """
    gd0 = gd_n0(road_class)
    w = _checks.finite("waviness", waviness)
    freq = np.asarray(n, dtype=np.float64)
    bad = np.flatnonzero(~(np.isfinite(freq) & (freq > 0.0)))
    if bad.size:
        raise ValueError(f"n must be finite and > 0 cycles/m, got {freq.flat[bad[0]]!r}")
    return (gd0 * (freq / N0) ** -w)[()]


def _psd_integral(
    gd0: float, w: float, lo: NDArray[np.float64], hi: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Exact ``integral Gd(n) dn`` over ``[lo, hi]`` (cycles/m), in m^2."""
    if w == 1.0:
        return gd0 * N0 * np.log(hi / lo)
    return gd0 * N0**w * (hi ** (1.0 - w) - lo ** (1.0 - w)) / (1.0 - w)


def displacement_rms(
    road_class: str | float, n_min: float, n_max: float, waviness: float = WAVINESS
) -> float:
    """Theoretical RMS height in m of an ISO 8608 road band-limited to ``[n_min, n_max]``.

    ``sqrt(integral_{n_min}^{n_max} Gd(n) dn)``, integrated analytically; for ``w = 2`` this is
    ``sqrt(Gd(n0) n0^2 (1/n_min - 1/n_max))``.

    Parameters
    ----------
    road_class : str or float
        ISO 8608 class letter or ``Gd(n0)`` in m^3 (see :func:`psd_displacement`).
    n_min, n_max : float
        Band edges in cycles/m, ``0 < n_min < n_max``.
    waviness : float, optional
        Exponent ``w`` (dimensionless), 2 in ISO 8608.

    Returns
    -------
    float
        RMS road height in m.
    """
    gd0 = gd_n0(road_class)
    w = _checks.finite("waviness", waviness)
    lo = _checks.positive("n_min", n_min)
    hi = _checks.positive("n_max", n_max)
    if hi <= lo:
        raise ValueError(f"n_max must be > n_min, got n_max={n_max!r}, n_min={n_min!r}")
    return math.sqrt(float(_psd_integral(gd0, w, np.float64(lo), np.float64(hi))))


def generate_iso8608(
    rng: np.random.Generator,
    road_class: str | float,
    length_m: float,
    dx_m: float = 0.05,
    *,
    n_min: float = 0.011,
    n_max: float | None = None,
    waviness: float = WAVINESS,
) -> RoadProfile:
    """Random ISO 8608 road profile by the sum of harmonics, evaluated with one IFFT.

    ``z(x) = sum_i A_i cos(2 pi n_i x - phi_i)`` on the grid ``x = 0, dx_m, 2 dx_m, ...``, with
    harmonics ``n_i`` spaced ``dn`` apart in ``[n_min, n_max]``, phases ``phi_i`` uniform on
    ``[0, 2 pi)`` drawn from ``rng`` and amplitudes ``A_i = sqrt(2 Gd(n_i) dn)``, the usual way
    to realise an ISO 8608 spectrum. ``Gd(n_i) dn`` is taken as the exact integral of ``Gd``
    over the line's bin ``[n_i - dn/2, n_i + dn/2]`` clipped to the band, so the expected profile
    variance is ``integral Gd dn`` over exactly ``[n_min, n_max]`` however coarse ``dn`` is or
    wherever the edges fall.

    The harmonic sum is periodic with period ``M dx_m >= length_m``; it is computed exactly on the
    grid with an FFT of length ``M`` and truncated to the requested length. ``dn = 1 / (M dx_m)``
    is at most ``n_min / 10`` (short profiles are cut from a longer period).

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of all randomness (e.g. the env's ``np_random``). Nothing else is drawn from.
    road_class : str or float
        ISO 8608 class letter ``"A"``..``"H"`` or ``Gd(n0)`` in m^3.
    length_m : float
        Road length in m, > 0. The grid covers at least this: ``x_m[-1] = ceil(length_m / dx_m)
        * dx_m``.
    dx_m : float, optional
        Grid spacing in m, default 0.05 (Nyquist 10 cycles/m).
    n_min : float, optional
        Lowest spatial frequency in cycles/m, default 0.011 (wavelength ~90 m).
    n_max : float, optional
        Highest spatial frequency in cycles/m. Default ``min(10, 1 / (2 dx_m))``: 10 cycles/m is
        about where the tyre contact patch envelops shorter waves (ISO 8608). An explicit value
        above the Nyquist frequency ``1 / (2 dx_m)`` raises rather than being clipped.
    waviness : float, optional
        Exponent ``w`` (dimensionless), 2 in ISO 8608.

    Returns
    -------
    RoadProfile
        The profile, starting at ``x = 0``; its mean is close to, but not exactly, zero and
        ``z_m[0]`` is generally not zero (use ``profile.translated(height_m=-profile.z_m[0])``).

    Raises
    ------
    TypeError
        If ``rng`` is not a ``numpy.random.Generator``.
    ValueError
        If an argument is out of range; the message names it and its value.
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    gd0 = gd_n0(road_class)
    length = _checks.positive("length_m", length_m)
    dx = _checks.positive("dx_m", dx_m)
    w = _checks.finite("waviness", waviness)
    lo = _checks.positive("n_min", n_min)
    nyquist = 0.5 / dx
    if n_max is None:
        hi = min(DEFAULT_N_MAX, nyquist)
        if hi <= lo:
            raise ValueError(
                f"dx_m={dx_m!r} is too coarse: its Nyquist frequency 1/(2 dx_m) = {nyquist:g} "
                f"cycles/m is not above n_min={n_min!r}"
            )
    else:
        hi = _checks.positive("n_max", n_max)
        if hi <= lo:
            raise ValueError(f"n_max must be > n_min, got n_max={n_max!r}, n_min={n_min!r}")
        if hi > nyquist * (1.0 + 1e-12):
            raise ValueError(
                f"dx_m={dx_m!r} is too coarse for n_max={n_max!r} cycles/m: "
                f"need dx_m <= 1/(2 n_max) = {0.5 / hi:g} m"
            )
    if dx > length:
        raise ValueError(f"dx_m={dx_m!r} must not exceed length_m={length_m!r}")

    n_points = math.ceil(length / dx - 1e-9) + 1  # 1e-9: length an exact multiple of dx
    fft_len = scipy.fft.next_fast_len(max(n_points, math.ceil(_LINES_PER_N_MIN / (lo * dx))))
    dn = 1.0 / (fft_len * dx)
    # Lines whose bins [k - 1/2, k + 1/2] dn overlap the band; at most the Nyquist line.
    k_first = max(1, math.ceil(lo / dn - 0.5))
    k_last = min(fft_len // 2, math.floor(hi / dn + 0.5))
    k = np.arange(k_first, k_last + 1)
    bin_lo = np.maximum((k - 0.5) * dn, lo)
    bin_hi = np.minimum((k + 0.5) * dn, hi)
    variance = np.maximum(_psd_integral(gd0, w, bin_lo, bin_hi), 0.0)
    phase = rng.uniform(0.0, 2.0 * np.pi, size=k.size)
    spectrum = np.zeros(fft_len, dtype=np.complex128)
    spectrum[k] = np.sqrt(2.0 * variance) * np.exp(-1j * phase)
    # norm="forward" makes ifft a plain sum: z_j = Re sum_k c_k exp(2 pi i k j / M), i.e. the
    # harmonic sum sampled exactly at x_j = j dx.
    z = scipy.fft.ifft(spectrum, norm="forward").real[:n_points]
    return RoadProfile(np.arange(n_points) * dx, z)


def iso8608_road(
    rng: np.random.Generator,
    road_class: str | float,
    length_m: float,
    *,
    n_min: float = 0.011,
    n_max: float = DEFAULT_N_MAX,
    dx_m: float = ROAD_DX_M,
) -> RoadProfile:
    """The ISO 8608 road of a simulation: :func:`generate_iso8608` on the ``dx_m`` grid with the
    band's upper edge clipped at the grid's Nyquist frequency ``1 / (2 dx_m)``.

    The env's reset and the benchmark's scenarios both draw their random roads here, so one
    ``(road_class, seed, band)`` gives one road wherever it is drawn. Arguments as for
    :func:`generate_iso8608` (``n_max`` in cycles/m, clipped rather than rejected).
    """
    dx = _checks.positive("dx_m", dx_m)
    return generate_iso8608(rng, road_class, length_m, dx, n_min=n_min, n_max=min(n_max, 0.5 / dx))
