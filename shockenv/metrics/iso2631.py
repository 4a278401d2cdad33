"""ISO 2631-1 whole-body vibration: the vertical frequency weighting Wk and its evaluation values.

The weighting is defined, as in ISO 2631-1:1997 Annex A and ISO 8041, by the product of four
analog factors (``s = j 2 pi f``; ``w_i = 2 pi f_i``):

* band-limiting high-pass ``s^2 / (s^2 + s w1/Q1 + w1^2)``, f1 = 0.4 Hz;
* band-limiting low-pass ``w2^2 / (s^2 + s w2/Q2 + w2^2)``, f2 = 100 Hz;
* acceleration-velocity transition ``Ht = (1 + s/w3) / (1 + s/(Q4 w4) + (s/w4)^2)``,
  f3 = f4 = 12.5 Hz, Q4 = 0.63;
* upward step ``Hs = (1 + s/(Q5 w5) + (s/w5)^2) / (1 + s/(Q6 w6) + (s/w6)^2) * (w5/w6)^2``,
  f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91.

Q1 = Q2 = 1/sqrt(2) (2nd-order Butterworth); overall gain 1. |Wk| peaks at 1.0545 (+0.461 dB)
near 6.17 Hz and equals the ISO 2631-1 Table 3 weighting factors (e.g. 0.482 at 1 Hz, 1.054 at
6.3 Hz, 0.132 at 80 Hz) to their three significant figures.

Digital realisation
-------------------
:func:`wk_sos` returns four second-order sections (high-pass, low-pass, transition, step), one
per analog factor, for ``FS_MIN_HZ <= fs <= FS_MAX_HZ``:

* ``method="fit"`` (default). The high-pass and the step are bilinear transforms prewarped at
  their own characteristic frequencies (0.4 Hz and sqrt(f5 f6) = 2.82 Hz): their responses are
  flat where the bilinear frequency warping is large, so warping costs < 0.002 dB. The two
  sections that keep falling towards Nyquist (transition, -20 dB/decade above 12.5 Hz, and the
  100 Hz low-pass) are *magnitude-matched*: their poles are mapped exactly, ``z = exp(s/fs)``,
  and their numerator is chosen so that ``|H(e^{jw})|^2`` equals the analog ``|H(j 2 pi f)|^2``
  at DC exactly and in the least-squares relative sense on 200 log-spaced frequencies from
  ``fc/20`` to ``min(100 Hz, 0.45 fs)``. ``|B|^2`` is linear in three parameters in Vicanek's
  basis (M. Vicanek, "Matched second order digital filters", 2016): ``|B|^2 = B0 phi0 +
  B1 phi1 + B2 phi2``, ``phi1 = sin^2(w/2)``, ``phi0 = 1 - phi1``, ``phi2 = 4 phi0 phi1``, so the
  fit is one linear solve followed by an explicit minimum-phase factorisation. Measured error
  against :func:`wk_analog`: at 400 Hz <= 0.005 dB (0.5-40 Hz) and <= 0.013 dB (40-80 Hz);
  at 1 kHz <= 0.0004 dB to 80 Hz; at 250 Hz <= 0.044 dB / 0.12 dB. The price is phase: the
  fitted sections are minimum phase with about one sample less group delay than the analog
  filter (a near-pure time lead; the non-linear phase residual is < 0.15 deg to 40 Hz at 400 Hz),
  which leaves the r.m.s. unchanged and VDV and crest factor practically so. From 100 Hz to
  Nyquist the response lies 0 to +5.5 dB above the (by then < 0.09) analog weighting.
* ``method="bilinear"``. All four sections bilinear with prewarping at 0.4, 100, 12.5 and
  2.82 Hz: the textbook realisation, phase-accurate, but its warping costs 0.21 dB at 40 Hz and
  0.82 dB at 80 Hz when fs = 400 Hz (0.03 dB / 0.12 dB at 1 kHz, 0.0003 dB at 10 kHz).

The input is acceleration in m/s^2 (any unit works: the weighting is dimensionless).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import signal

from shockenv import _checks

__all__ = [
    "COMFORT_CATEGORIES",
    "FS_MAX_HZ",
    "FS_MIN_HZ",
    "WkFilter",
    "WkMethod",
    "comfort_category",
    "crest_factor",
    "vdv",
    "weighted_rms",
    "wk_analog",
    "wk_analog_factors",
    "wk_filter",
    "wk_sos",
    "wk_state_space",
    "wk_state_space_zoh",
]

WkMethod = Literal["fit", "bilinear"]
_METHODS = ("fit", "bilinear")

# Wk parameters, ISO 2631-1:1997 Annex A / ISO 8041.
_F1_HZ = 0.4
_F2_HZ = 100.0
_Q12 = 1.0 / math.sqrt(2.0)
_F3_HZ = 12.5
_F4_HZ = 12.5
_Q4 = 0.63
_F5_HZ = 2.37
_Q5 = 0.91
_F6_HZ = 3.35
_Q6 = 0.91

#: Lowest accepted sample rate. At 250 Hz the 100 Hz band-limiting corner sits at 0.8 of
#: Nyquist, the last point where it is still represented with the fitted design within
#: 0.05 dB to 40 Hz and 0.13 dB to 80 Hz; at or below 200 Hz the corner is not representable.
FS_MIN_HZ = 250.0
#: Highest accepted sample rate. Beyond it the 0.4 Hz poles lie within 2.5e-5 of z = 1, so
#: float64 sections lose accuracy and the magnitude fit becomes ill-conditioned; decimate first.
FS_MAX_HZ = 1.0e5

# Coefficients (c0, c1, c2) of c0 + c1 s + c2 s^2 for each factor: (name, num, den, warp_hz).
_Poly = tuple[float, float, float]


def _analog_sections() -> tuple[tuple[str, _Poly, _Poly, float], ...]:
    freqs_hz = (_F1_HZ, _F2_HZ, _F3_HZ, _F4_HZ, _F5_HZ, _F6_HZ)
    w1, w2, w3, w4, w5, w6 = (2.0 * math.pi * f for f in freqs_hz)
    g = (w5 / w6) ** 2
    return (
        ("high_pass", (0.0, 0.0, 1.0), (w1 * w1, w1 / _Q12, 1.0), _F1_HZ),
        ("low_pass", (w2 * w2, 0.0, 0.0), (w2 * w2, w2 / _Q12, 1.0), _F2_HZ),
        ("transition", (1.0, 1.0 / w3, 0.0), (1.0, 1.0 / (_Q4 * w4), 1.0 / (w4 * w4)), _F4_HZ),
        (
            "step",
            (g, g / (_Q5 * w5), g / (w5 * w5)),
            (1.0, 1.0 / (_Q6 * w6), 1.0 / (w6 * w6)),
            math.sqrt(_F5_HZ * _F6_HZ),
        ),
    )


def _eval(poly: _Poly, s: NDArray[np.complex128]) -> NDArray[np.complex128]:
    return poly[0] + s * (poly[1] + s * poly[2])


def wk_analog_factors(f_hz: ArrayLike) -> dict[str, NDArray[np.complex128]]:
    """Analog frequency responses of the four factors of Wk (ISO 2631-1 Annex A, ISO 8041).

    Parameters
    ----------
    f_hz : array_like
        Frequencies in Hz (>= 0).

    Returns
    -------
    dict of str to numpy.ndarray
        Complex responses, same shape as ``f_hz``, keyed ``"high_pass"`` (0.4 Hz band limit),
        ``"low_pass"`` (100 Hz band limit), ``"transition"`` (``Ht``) and ``"step"`` (``Hs``).
    """
    s = 2j * math.pi * np.asarray(f_hz, dtype=np.float64)
    return {name: _eval(num, s) / _eval(den, s) for name, num, den, _ in _analog_sections()}


def wk_analog(f_hz: ArrayLike) -> NDArray[np.complex128]:
    """Analog Wk weighting ``H(j 2 pi f)``, the product of the four ISO 2631-1 / ISO 8041 factors.

    Parameters
    ----------
    f_hz : array_like
        Frequencies in Hz (>= 0).

    Returns
    -------
    numpy.ndarray
        Complex response, same shape as ``f_hz``; ``abs()`` gives the weighting factor
        (0.482 at 1 Hz, ISO 2631-1 Table 3).
    """
    factors = wk_analog_factors(f_hz)
    return factors["high_pass"] * factors["low_pass"] * factors["transition"] * factors["step"]


def _bilinear_row(num: _Poly, den: _Poly, warp_hz: float, fs_hz: float) -> NDArray[np.float64]:
    # s = K (1 - z^-1)/(1 + z^-1), K chosen so that warp_hz maps onto itself (prewarping).
    w = 2.0 * math.pi * warp_hz
    k = w / math.tan(w / (2.0 * fs_hz))

    def z_coeffs(c: _Poly) -> NDArray[np.float64]:
        c0, c1k, c2k2 = c[0], c[1] * k, c[2] * k * k
        return np.array([c0 + c1k + c2k2, 2.0 * (c0 - c2k2), c0 - c1k + c2k2])

    b, a = z_coeffs(num), z_coeffs(den)
    return np.concatenate([b / a[0], a / a[0]])


def _fit_row(num: _Poly, den: _Poly, fc_hz: float, fs_hz: float) -> NDArray[np.float64]:
    """Exact poles plus least-squares magnitude-matched numerator (see module docstring)."""
    d0, d1, d2 = den
    w0 = math.sqrt(d0 / d2)
    zeta = d1 / (2.0 * d2 * w0)
    if not zeta < 1.0:  # both fitted factors are under-damped (Q = 0.63 and 0.707)
        raise RuntimeError("fit design expects complex poles")
    t = 1.0 / fs_hz
    r = math.exp(-zeta * w0 * t)
    half_theta = 0.5 * w0 * math.sqrt(1.0 - zeta * zeta) * t
    a1 = -2.0 * r * math.cos(2.0 * half_theta)
    a2 = r * r
    # |A(e^jw)|^2 = A0 phi0 + A1 phi1 + A2 phi2; A0 = A(1)^2 written without cancellation
    # (A(1) ~ (w0 T)^2 is tiny at high fs).
    a_dc = math.expm1(-zeta * w0 * t) ** 2 + 4.0 * r * math.sin(half_theta) ** 2
    a_ny = 1.0 - a1 + a2

    f = np.geomspace(fc_hz / 20.0, min(_F2_HZ, 0.45 * fs_hz), 200)
    phi1 = np.sin(math.pi * f / fs_hz) ** 2
    phi0 = 1.0 - phi1
    phi2 = 4.0 * phi0 * phi1
    h2 = np.abs(_eval(num, 2j * math.pi * f) / _eval(den, 2j * math.pi * f)) ** 2
    target = h2 * (a_dc**2 * phi0 + a_ny**2 * phi1 - 4.0 * a2 * phi2)
    big_b0 = (num[0] / den[0]) ** 2 * a_dc**2  # DC gain kept exact
    # Relative least squares: (B0 phi0 + B1 phi1 + B2 phi2) / target = 1, columns scaled to 1.
    m = np.column_stack([phi1, phi2]) / target[:, None]
    scale = np.linalg.norm(m, axis=0)
    rhs = 1.0 - big_b0 * phi0 / target
    sol, *_ = np.linalg.lstsq(m / scale, rhs, rcond=None)
    big_b1, big_b2 = sol / scale
    w_sum = 0.5 * (math.sqrt(big_b0) + math.sqrt(max(big_b1, 0.0)))  # b0 + b2
    disc = w_sum * w_sum + big_b2  # (b0 - b2)^2
    if big_b1 < 0.0 or disc < 0.0:
        raise RuntimeError(f"magnitude fit not factorisable at fs = {fs_hz} Hz")
    b1 = 0.5 * (math.sqrt(big_b0) - math.sqrt(big_b1))
    b0 = 0.5 * (w_sum + math.sqrt(disc))  # larger root: minimum phase
    b2 = -big_b2 / (4.0 * b0)
    return np.array([b0, b1, b2, 1.0, a1, a2])


@lru_cache(maxsize=32)
def _design(fs_hz: float, method: str) -> tuple[tuple[float, ...], ...]:
    rows = []
    for name, num, den, warp_hz in _analog_sections():
        if method == "fit" and name in ("low_pass", "transition"):
            rows.append(_fit_row(num, den, warp_hz, fs_hz))
        else:
            rows.append(_bilinear_row(num, den, warp_hz, fs_hz))
    return tuple(tuple(float(c) for c in row) for row in rows)


def _check_fs(fs_hz: float) -> float:
    fs = _checks.positive("fs_hz", fs_hz)
    if not FS_MIN_HZ <= fs <= FS_MAX_HZ:
        raise ValueError(
            f"fs_hz must be in [{FS_MIN_HZ:g}, {FS_MAX_HZ:g}] Hz for the Wk weighting, "
            f"got {fs_hz!r}: "
            "below 250 Hz the 100 Hz band-limiting corner (ISO 2631-1) is too close to Nyquist "
            "to be represented; above 100 kHz the 0.4 Hz sections lose float64 accuracy "
            "(resample the signal)"
        )
    return fs


def wk_sos(fs_hz: float, method: WkMethod = "fit") -> NDArray[np.float64]:
    """Digital Wk weighting filter as second-order sections for ``scipy.signal.sosfilt``.

    Parameters
    ----------
    fs_hz : float
        Sample rate in Hz, ``FS_MIN_HZ`` (250) to ``FS_MAX_HZ`` (1e5).
    method : {"fit", "bilinear"}, optional
        Design method (module docstring). ``"fit"`` (default) is magnitude-accurate at low
        sample rates (<= 0.013 dB to 80 Hz at 400 Hz); ``"bilinear"`` is the prewarped
        bilinear transform of every section, phase-accurate but only magnitude-accurate to
        0.1 dB at 40 Hz for fs of about 500 Hz and above.

    Returns
    -------
    numpy.ndarray
        Shape (4, 6): rows ``[b0, b1, b2, 1, a1, a2]`` for the high-pass, low-pass, transition
        and step factors, in that order (the high-pass first so that an offset such as gravity
        is removed before the other sections).

    Raises
    ------
    ValueError
        If ``fs_hz`` is outside [250, 1e5] Hz or ``method`` is unknown.
    """
    fs = _check_fs(fs_hz)
    _checks.one_of("method", method, _METHODS)
    return np.array(_design(fs, method))


def wk_filter(acc: ArrayLike, fs_hz: float, method: WkMethod = "fit") -> NDArray[np.float64]:
    """Apply the Wk weighting to an acceleration record (causal, zero initial state).

    Parameters
    ----------
    acc : array_like
        Uniformly sampled acceleration, 1-D, finite, m/s^2.
    fs_hz : float
        Sample rate in Hz (see :func:`wk_sos`).
    method : {"fit", "bilinear"}, optional
        Filter design, see :func:`wk_sos`.

    Returns
    -------
    numpy.ndarray
        Weighted acceleration ``a_w`` in m/s^2, same length. The filter starts at rest, so a
        record that starts away from zero (or with an offset such as gravity) shows a
        high-pass transient of a few seconds (0.4 Hz corner; it decays as exp(-1.78 t/s)).

    Raises
    ------
    ValueError
        If ``acc`` is empty, not 1-D or not finite, or ``fs_hz`` / ``method`` is invalid.
    """
    sos = wk_sos(fs_hz, method)
    return signal.sosfilt(sos, _checks.series("acc", acc))


class WkFilter:
    """Streaming Wk weighting: one sample in, one weighted sample out, O(1) per sample.

    Direct-form-II-transposed biquads in plain Python floats (cheaper than numpy for scalars),
    with the same arithmetic order as ``scipy.signal.sosfilt``: the output equals
    :func:`wk_filter` on the same samples (to rounding; typically bit for bit).

    Parameters
    ----------
    fs_hz : float
        Sample rate in Hz (see :func:`wk_sos`).
    method : {"fit", "bilinear"}, optional
        Filter design, see :func:`wk_sos`.

    Examples
    --------
    >>> filt = WkFilter(1000.0)
    >>> a_w = [filt.step(a) for a in (0.0, 1.0, 0.5)]
    """

    __slots__ = ("_coef", "_fs_hz", "_z")

    def __init__(self, fs_hz: float, method: WkMethod = "fit") -> None:
        sos = wk_sos(fs_hz, method)
        self._fs_hz = float(fs_hz)
        self._coef: tuple[tuple[float, float, float, float, float], ...] = tuple(
            (float(r[0]), float(r[1]), float(r[2]), float(r[4]), float(r[5])) for r in sos
        )
        self._z: list[float] = [0.0] * (2 * len(self._coef))

    @property
    def fs_hz(self) -> float:
        """float: Sample rate in Hz."""
        return self._fs_hz

    def reset(self) -> None:
        """Return the filter to rest (zero state), as at construction."""
        for i in range(len(self._z)):
            self._z[i] = 0.0

    def step(self, a: float) -> float:
        """Filter one acceleration sample.

        Parameters
        ----------
        a : float
            Acceleration sample, m/s^2.

        Returns
        -------
        float
            Weighted acceleration sample, m/s^2.

        Raises
        ------
        ValueError
            If ``a`` is NaN or infinite (it would poison the filter state for good).
        """
        x = float(a)
        if not math.isfinite(x):
            raise ValueError(f"a must be finite, got {a!r}")
        z = self._z
        i = 0
        for b0, b1, b2, a1, a2 in self._coef:
            y = b0 * x + z[i]
            z[i] = b1 * x - a1 * y + z[i + 1]
            z[i + 1] = b2 * x - a2 * y
            x = y
            i += 2
        return x


def weighted_rms(
    acc: ArrayLike, fs_hz: float, *, skip_s: float = 0.0, method: WkMethod = "fit"
) -> float:
    """Frequency-weighted r.m.s. acceleration ``a_w`` (ISO 2631-1, Wk weighting).

    Parameters
    ----------
    acc : array_like
        Unweighted acceleration, 1-D, finite, m/s^2.
    fs_hz : float
        Sample rate in Hz (see :func:`wk_sos`).
    skip_s : float, optional
        Initial duration excluded from the average (filter settling), s. Default 0.
    method : {"fit", "bilinear"}, optional
        Filter design, see :func:`wk_sos`.

    Returns
    -------
    float
        ``sqrt(mean(a_w^2))`` over the samples after ``skip_s``, m/s^2.

    Raises
    ------
    ValueError
        If ``acc`` is invalid, or ``skip_s`` is negative or leaves no sample.
    """
    a_w = wk_filter(acc, fs_hz, method)
    return _rms(a_w[_checks.skip_samples(skip_s, fs_hz, a_w.size) :])


def _rms(x: NDArray[np.float64]) -> float:
    return math.sqrt(float(np.mean(x * x)))


def vdv(acc_weighted: ArrayLike, fs_hz: float) -> float:
    """Fourth-power vibration dose value, ISO 2631-1: ``VDV = (integral a_w^4 dt)^(1/4)``.

    Parameters
    ----------
    acc_weighted : array_like
        Frequency-weighted acceleration (e.g. from :func:`wk_filter`), 1-D, finite, m/s^2.
    fs_hz : float
        Sample rate in Hz (> 0; not restricted, the integral needs only the time step).

    Returns
    -------
    float
        VDV in m/s^1.75. Each sample stands for one interval ``1/fs`` (rectangle rule, as an
        env accumulating per step), so the record lasts ``n / fs``.
    """
    fs = _checks.positive("fs_hz", fs_hz)
    a = _checks.series("acc_weighted", acc_weighted)
    a2 = a * a
    return float(np.sum(a2 * a2) / fs) ** 0.25


def crest_factor(acc_weighted: ArrayLike) -> float:
    """Crest factor ``max|a_w| / a_w,rms`` (ISO 2631-1).

    ISO 2631-1 considers the basic r.m.s. evaluation sufficient for crest factors <= 9; above
    that, use VDV as well.

    Parameters
    ----------
    acc_weighted : array_like
        Frequency-weighted acceleration, 1-D, finite, m/s^2.

    Returns
    -------
    float
        Dimensionless crest factor (sqrt(2) for a sine); NaN for an all-zero record.
    """
    a = _checks.series("acc_weighted", acc_weighted)
    rms = _rms(a)
    if rms == 0.0:
        return math.nan  # undefined, not an error: a still car is a valid episode
    return float(np.max(np.abs(a))) / rms


#: ISO 2631-1 Annex C comfort reactions: (lower limit of a_w in m/s^2, verbal category).
#: The standard's ranges overlap; :func:`comfort_category` lets each category start at its own
#: lower limit, i.e. an overlap is given the more severe reaction.
COMFORT_CATEGORIES: tuple[tuple[float, str], ...] = (
    (0.0, "not uncomfortable"),
    (0.315, "a little uncomfortable"),
    (0.5, "fairly uncomfortable"),
    (0.8, "uncomfortable"),
    (1.25, "very uncomfortable"),
    (2.0, "extremely uncomfortable"),
)


def comfort_category(a_w_rms: float) -> str:
    """Likely comfort reaction to a weighted r.m.s. acceleration (ISO 2631-1 Annex C).

    Annex C: < 0.315 m/s^2 not uncomfortable; 0.315-0.63 a little uncomfortable; 0.5-1 fairly
    uncomfortable; 0.8-1.6 uncomfortable; 1.25-2.5 very uncomfortable; > 2 extremely
    uncomfortable. Where two ranges overlap the more severe category is returned (each starts
    at its lower limit), so e.g. 0.55 m/s^2 is "fairly uncomfortable".

    Parameters
    ----------
    a_w_rms : float
        Weighted r.m.s. acceleration (total or vertical), m/s^2, >= 0.

    Returns
    -------
    str
        One of the labels in :data:`COMFORT_CATEGORIES`.

    Raises
    ------
    ValueError
        If ``a_w_rms`` is negative, NaN or infinite.
    """
    value = _checks.non_negative("a_w_rms", a_w_rms)
    label = COMFORT_CATEGORIES[0][1]
    for lower, name in COMFORT_CATEGORIES:
        if value >= lower:
            label = name
    return label


WkOrder = Literal[4, 6, 8]
#: which Wk factors (``_analog_sections``) each order of :func:`wk_state_space` keeps
WK_FACTORS: dict[int, tuple[str, ...]] = {8: ("high_pass", "low_pass", "transition", "step"),
                                          6: ("high_pass", "transition", "step"),
                                          4: ("transition", "step")}


def wk_state_space(order: int = 8) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of the analog Wk weighting (ISO 2631-1 Annex A) with the factors of ``order``.

    The factors are connected in series, each its own controllable canonical realisation, so
    the states stay well scaled (no product polynomial of degree 8)."""
    if order not in WK_FACTORS:
        raise ValueError(f"wk_order = {order!r}: must be one of {sorted(WK_FACTORS)}")
    sections = {name: (num, den) for name, num, den, _ in _analog_sections()}
    a = np.zeros((0, 0))
    b = np.zeros((0, 1))
    c = np.zeros((1, 0))
    d = np.ones((1, 1))
    for name in WK_FACTORS[order]:
        num, den = sections[name]
        # iso2631 stores c0 + c1 s + c2 s^2; scipy wants the highest power first, monic, and
        # the numerator without leading zeros (else scipy warns of bad conditioning)
        den_hi = np.asarray(den[::-1], dtype=float)
        num_hi = np.trim_zeros(np.asarray(num[::-1], dtype=float), "f") / den_hi[0]
        ai, bi, ci, di = signal.tf2ss(num_hi, den_hi / den_hi[0])
        n, m = a.shape[0], ai.shape[0]
        # series: previous output y feeds section i: x_i' = A_i x_i + B_i (C x + D u)
        a = np.block([[a, np.zeros((n, m))], [bi @ c, ai]])
        b = np.vstack([b, bi @ d])
        c = np.hstack([di @ c, ci])
        d = di @ d
    return a, b, c, d


def wk_state_space_zoh(order: int, dt_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of :func:`wk_state_space` sampled every ``dt_s`` [s] with a zero-order hold on
    the input: exact for an acceleration held over each step (a sensor row that is the step's
    mean). ``x <- A x + B a``, ``a_w = C x + D a``; B is ``(n, 1)``, C ``(1, n)``, D ``(1, 1)``."""
    _checks.positive("dt_s", dt_s)
    a, b, c, d, _ = signal.cont2discrete(wk_state_space(order), float(dt_s), method="zoh")
    return a, b, c, d
