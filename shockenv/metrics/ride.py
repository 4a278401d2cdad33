"""Ride and road-holding metrics over uniformly sampled time series (SI units).

Conventions (as in the rest of shockenv, see docs/model.md):

* every series is 1-D, finite, uniformly sampled, and all series of one record share one time
  base; the sample rate ``fs_hz`` is passed explicitly where time enters;
* each sample stands for one interval ``1/fs`` (rectangle rule), so a record of ``n`` samples
  lasts ``n/fs`` and integrals are ``sum(...)/fs``, the same as an env accumulating per step;
* "fraction" metrics are fractions of samples, i.e. of time;
* the tyre contact force is positive in compression (road pushing the wheel up) and is
  clamped at 0 by the tyre model when the wheel leaves the road;
* suspension travel is the damper (rod) displacement ``x``, positive in extension; the damper
  velocity ``v = dx/dt`` is positive in extension.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from shockenv import _checks
from shockenv.metrics.iso2631 import WkMethod, _rms, crest_factor, vdv, wk_filter

__all__ = [
    "ENV_STEP_SERIES",
    "METRICS",
    "METRIC_KEYS",
    "DamperForceSign",
    "Metric",
    "RideMetrics",
    "bump_stop_contacts",
    "cavitation_fraction",
    "count_episodes",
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
]

DamperForceSign = Literal["tension", "upward_on_sprung"]
_FORCE_SIGNS: dict[str, float] = {"tension": 1.0, "upward_on_sprung": -1.0}


def rms(x: ArrayLike) -> float:
    """Unweighted root mean square ``sqrt(mean(x^2))``.

    Parameters
    ----------
    x : array_like
        Series, 1-D, finite (any unit).

    Returns
    -------
    float
        r.m.s. in the unit of ``x``.
    """
    return _rms(_checks.series("x", x))


def peak_abs(x: ArrayLike) -> float:
    """Largest magnitude ``max|x|``.

    Parameters
    ----------
    x : array_like
        Series, 1-D, finite (any unit).

    Returns
    -------
    float
        Peak magnitude in the unit of ``x``.
    """
    return float(np.max(np.abs(_checks.series("x", x))))


def dynamic_tyre_load(tyre_force_n: ArrayLike, static_force_n: float) -> NDArray[np.float64]:
    """Dynamic tyre load relative to the static load, ``(F_tyre - F_static) / F_static``.

    Parameters
    ----------
    tyre_force_n : array_like
        Tyre contact force, N, positive in compression.
    static_force_n : float
        Static wheel load, N (> 0), e.g. ``(m_s + m_u) g`` for a quarter car.

    Returns
    -------
    numpy.ndarray
        Dimensionless series; -1 while the wheel is off the ground.
    """
    f_static = _checks.positive("static_force_n", static_force_n)
    return (_checks.series("tyre_force_n", tyre_force_n) - f_static) / f_static


def tyre_load_rms(tyre_force_n: ArrayLike, static_force_n: float) -> float:
    """r.m.s. of the relative dynamic tyre load (road-holding; lower is better).

    Parameters
    ----------
    tyre_force_n : array_like
        Tyre contact force, N, positive in compression.
    static_force_n : float
        Static wheel load, N (> 0).

    Returns
    -------
    float
        ``rms((F - F_static)/F_static)``, dimensionless.
    """
    return _rms(dynamic_tyre_load(tyre_force_n, static_force_n))


def tyre_load_peak(tyre_force_n: ArrayLike, static_force_n: float) -> float:
    """Peak magnitude of the relative dynamic tyre load.

    Parameters
    ----------
    tyre_force_n : array_like
        Tyre contact force, N, positive in compression.
    static_force_n : float
        Static wheel load, N (> 0).

    Returns
    -------
    float
        ``max|F - F_static| / F_static``, dimensionless (>= 1 once the wheel lifts off).
    """
    return float(np.max(np.abs(dynamic_tyre_load(tyre_force_n, static_force_n))))


def lift_off_fraction(tyre_force_n: ArrayLike, *, threshold_n: float = 0.0) -> float:
    """Fraction of time the wheel is off the road (contact force <= ``threshold_n``).

    Parameters
    ----------
    tyre_force_n : array_like
        Tyre contact force, N, positive in compression (clamped at 0 by the tyre model).
    threshold_n : float, optional
        Force at or below which the tyre counts as lifted, N. Default 0 (exact zero from the
        clamp; negative values, should a model not clamp, count too).

    Returns
    -------
    float
        Fraction of samples in lift-off, 0 to 1.
    """
    threshold = _checks.finite("threshold_n", threshold_n)
    force = _checks.series("tyre_force_n", tyre_force_n)
    return float(np.mean(force <= threshold))


def travel_rms(travel_m: ArrayLike, static_travel_m: float) -> float:
    """r.m.s. suspension travel about its static value (rattle space use).

    Parameters
    ----------
    travel_m : array_like
        Suspension (damper rod) displacement, m, positive in extension.
    static_travel_m : float
        Its value at static equilibrium, m.

    Returns
    -------
    float
        ``rms(x - x_static)``, m.
    """
    dev = _checks.series("travel_m", travel_m) - _checks.finite("static_travel_m", static_travel_m)
    return _rms(dev)


def travel_peak(travel_m: ArrayLike, static_travel_m: float) -> float:
    """Peak suspension travel magnitude about its static value.

    Parameters
    ----------
    travel_m : array_like
        Suspension (damper rod) displacement, m, positive in extension.
    static_travel_m : float
        Its value at static equilibrium, m.

    Returns
    -------
    float
        ``max|x - x_static|``, m.
    """
    dev = _checks.series("travel_m", travel_m) - _checks.finite("static_travel_m", static_travel_m)
    return float(np.max(np.abs(dev)))


def count_episodes(flags: ArrayLike) -> int:
    """Number of separate runs of ``True`` in a boolean series.

    A run that is already under way at the first sample counts as one episode.

    Parameters
    ----------
    flags : array_like of bool
        Boolean series (or 0/1).

    Returns
    -------
    int
        Number of False-to-True transitions, plus one if the series starts True.
    """
    f = _checks.flags("flags", flags)
    return int(f[0]) + int(np.count_nonzero(f[1:] & ~f[:-1]))


def bump_stop_contacts(contact: ArrayLike) -> int:
    """Number of separate bump-stop (or rebound-stop) contact episodes.

    Parameters
    ----------
    contact : array_like of bool
        True while a stop is engaged.

    Returns
    -------
    int
        Count of contact episodes; one long contact counts once.
    """
    return count_episodes(_checks.flags("contact", contact))


def damper_energy(
    force_n: ArrayLike,
    velocity_mps: ArrayLike,
    fs_hz: float,
    *,
    force_sign: DamperForceSign = "tension",
) -> float:
    """Mechanical energy absorbed by the damper, ``E = integral F v dt``, positive = dissipated.

    Parameters
    ----------
    force_n : array_like
        Damper force, N. With ``force_sign="tension"`` (default) positive in tension, the rig
        convention of the thesis (Eq. 2.173): a damper resisting extension (``v > 0``) pulls,
        so ``F v > 0`` is power absorbed. With ``"upward_on_sprung"``, ``force_n`` is the force
        of the damper on the sprung mass, positive upward (the car convention of docs/model.md,
        ``F_d = -F_tension``), and the sign is flipped internally.
    velocity_mps : array_like
        Damper (rod relative to tube) velocity, m/s, positive in extension.
    fs_hz : float
        Sample rate, Hz.
    force_sign : {"tension", "upward_on_sprung"}, optional
        Sign convention of ``force_n``, see above.

    Returns
    -------
    float
        Energy, J. Over whole cycles this is the energy dissipated (``pi c w X^2`` per cycle
        for a linear damper ``F = c v`` at ``x = X sin(w t)``); over a part cycle it also
        holds any change of the gas-spring energy (the gas force is conservative).
    """
    fs = _checks.positive("fs_hz", fs_hz)
    sign = _FORCE_SIGNS[_checks.one_of("force_sign", force_sign, _FORCE_SIGNS)]
    force = _checks.series("force_n", force_n)
    velocity = _checks.series("velocity_mps", velocity_mps)
    _checks.same_length(force_n=force, velocity_mps=velocity)
    return sign * float(np.dot(force, velocity)) / fs


def pressure_peak(pressure_pa: ArrayLike) -> float:
    """Peak (maximum) of a pressure series.

    Parameters
    ----------
    pressure_pa : array_like
        Absolute pressure, Pa (for both chambers, pass ``np.maximum(p_rod, p_head)``).

    Returns
    -------
    float
        ``max(p)``, Pa.
    """
    return float(np.max(_checks.series("pressure_pa", pressure_pa)))


def cavitation_fraction(cavitating: ArrayLike) -> float:
    """Fraction of time with the cavitation flag set (a chamber clamped at vapour pressure).

    Parameters
    ----------
    cavitating : array_like of bool
        True while cavitating.

    Returns
    -------
    float
        Fraction of samples flagged, 0 to 1.
    """
    return float(np.mean(_checks.flags("cavitating", cavitating)))


def valve_activity(command: ArrayLike, fs_hz: float) -> float:
    """Valve activity: mean absolute rate of change of the valve command, ``mean|du/dt|``.

    Parameters
    ----------
    command : array_like
        Valve command series (e.g. normalised 0..1), at least 2 samples.
    fs_hz : float
        Sample rate, Hz.

    Returns
    -------
    float
        ``mean(|diff(u)|) * fs`` in command units per second (1/s for a normalised command):
        a command swept 0 -> 1 -> 0 once per second scores 2.
    """
    fs = _checks.positive("fs_hz", fs_hz)
    u = _checks.series("command", command)
    if u.size < 2:
        raise ValueError("command needs at least 2 samples to have a rate")
    return float(np.mean(np.abs(np.diff(u)))) * fs


@dataclass(frozen=True)
class RideMetrics:
    """Ride-comfort, road-holding and damper metrics of one record; units in every name.

    A metric whose input series was not given is ``None``.

    Attributes
    ----------
    duration_s : float
        Record length ``n / fs``, s.
    wk_rms_mps2 : float or None
        Wk-weighted r.m.s. body acceleration ``a_w`` (ISO 2631-1), m/s^2.
    vdv_mps175 : float or None
        Vibration dose value of the Wk-weighted acceleration, m/s^1.75.
    wk_crest_factor_ratio : float or None
        Crest factor of the Wk-weighted acceleration, dimensionless.
    acc_rms_mps2 : float or None
        Unweighted r.m.s. body acceleration, m/s^2.
    acc_peak_mps2 : float or None
        Unweighted peak body acceleration magnitude, m/s^2.
    tyre_load_rms_rel : float or None
        r.m.s. of ``(F_tyre - F_static)/F_static``.
    tyre_load_peak_rel : float or None
        Peak of ``|F_tyre - F_static|/F_static``.
    lift_off_time_frac : float or None
        Fraction of time with zero tyre contact force.
    travel_rms_m : float or None
        r.m.s. suspension travel about static, m.
    travel_peak_m : float or None
        Peak suspension travel magnitude about static, m.
    bump_stop_contacts_count : int or None
        Number of separate bump-stop contact episodes.
    damper_energy_j : float or None
        Energy absorbed by the damper, J (positive = dissipated).
    damper_power_mean_w : float or None
        ``damper_energy_j / duration_s``, W.
    pressure_peak_pa : float or None
        Peak chamber pressure, Pa (absolute).
    cavitation_time_frac : float or None
        Fraction of time cavitating.
    valve_activity_per_s : float or None
        Mean absolute valve-command rate, 1/s.
    """

    duration_s: float
    wk_rms_mps2: float | None = None
    vdv_mps175: float | None = None
    wk_crest_factor_ratio: float | None = None
    acc_rms_mps2: float | None = None
    acc_peak_mps2: float | None = None
    tyre_load_rms_rel: float | None = None
    tyre_load_peak_rel: float | None = None
    lift_off_time_frac: float | None = None
    travel_rms_m: float | None = None
    travel_peak_m: float | None = None
    bump_stop_contacts_count: int | None = None
    damper_energy_j: float | None = None
    damper_power_mean_w: float | None = None
    pressure_peak_pa: float | None = None
    cavitation_time_frac: float | None = None
    valve_activity_per_s: float | None = None

    def as_dict(self) -> dict[str, float | int | None]:
        """Return the metrics as a flat ``{field_name: value}`` dict (e.g. for ``info`` or logs).

        Returns
        -------
        dict of str to float, int or None
            One entry per field, in declaration order.
        """
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


def summarize(
    fs_hz: float,
    *,
    body_acc_mps2: ArrayLike | None = None,
    tyre_force_n: ArrayLike | None = None,
    tyre_static_force_n: float | None = None,
    travel_m: ArrayLike | None = None,
    travel_static_m: float | None = None,
    bump_stop_contact: ArrayLike | None = None,
    damper_force_n: ArrayLike | None = None,
    damper_velocity_mps: ArrayLike | None = None,
    damper_force_sign: DamperForceSign = "tension",
    pressure_pa: ArrayLike | None = None,
    cavitating: ArrayLike | None = None,
    valve_command: ArrayLike | None = None,
    wk_skip_s: float = 0.0,
    wk_method: WkMethod = "fit",
) -> RideMetrics:
    """Compute :class:`RideMetrics` from the named series of one record.

    Every series is optional, but all given ones must have the same length.

    Parameters
    ----------
    fs_hz : float
        Sample rate of all series, Hz (>= 250 Hz when ``body_acc_mps2`` is given, for Wk).
    body_acc_mps2 : array_like, optional
        Vertical sprung-mass (body/seat) acceleration, m/s^2; gives the Wk metrics (weighted
        r.m.s., VDV, crest factor, ISO 2631-1) and unweighted r.m.s. and peak.
    tyre_force_n : array_like, optional
        Tyre contact force, N, positive in compression. Requires ``tyre_static_force_n``.
    tyre_static_force_n : float, optional
        Static wheel load, N (> 0).
    travel_m : array_like, optional
        Suspension travel, m. Requires ``travel_static_m``.
    travel_static_m : float, optional
        Static value of the travel, m.
    bump_stop_contact : array_like of bool, optional
        True while a stop is engaged.
    damper_force_n : array_like, optional
        Damper force, N, sign per ``damper_force_sign``. Requires ``damper_velocity_mps``.
    damper_velocity_mps : array_like, optional
        Damper velocity, m/s, positive in extension.
    damper_force_sign : {"tension", "upward_on_sprung"}, optional
        See :func:`damper_energy`.
    pressure_pa : array_like, optional
        Chamber pressure, Pa.
    cavitating : array_like of bool, optional
        Cavitation flag.
    valve_command : array_like, optional
        Valve command (>= 2 samples).
    wk_skip_s : float, optional
        Initial duration left out of the Wk metrics (filter settling), s. Default 0.
    wk_method : {"fit", "bilinear"}, optional
        Wk filter design, see :func:`shockenv.metrics.iso2631.wk_sos`.

    Returns
    -------
    RideMetrics
        Metrics of the given series; the others are ``None``.

    Raises
    ------
    ValueError
        Naming the argument: a bad or mismatched series, a missing static value, a series
        given without its partner, or no series at all.
    """
    fs = _checks.positive("fs_hz", fs_hz)

    def opt_series(name: str, x: ArrayLike | None) -> NDArray[np.float64] | None:
        return None if x is None else _checks.series(name, x)

    def opt_flags(name: str, x: ArrayLike | None) -> NDArray[np.bool_] | None:
        return None if x is None else _checks.flags(name, x)

    acc = opt_series("body_acc_mps2", body_acc_mps2)
    tyre = opt_series("tyre_force_n", tyre_force_n)
    travel = opt_series("travel_m", travel_m)
    stop = opt_flags("bump_stop_contact", bump_stop_contact)
    force = opt_series("damper_force_n", damper_force_n)
    velocity = opt_series("damper_velocity_mps", damper_velocity_mps)
    pressure = opt_series("pressure_pa", pressure_pa)
    cav = opt_flags("cavitating", cavitating)
    command = opt_series("valve_command", valve_command)
    n = _checks.same_length(
        body_acc_mps2=acc,
        tyre_force_n=tyre,
        travel_m=travel,
        bump_stop_contact=stop,
        damper_force_n=force,
        damper_velocity_mps=velocity,
        pressure_pa=pressure,
        cavitating=cav,
        valve_command=command,
    )
    if tyre is not None and tyre_static_force_n is None:
        raise ValueError("tyre_static_force_n is required with tyre_force_n")
    if travel is not None and travel_static_m is None:
        raise ValueError("travel_static_m is required with travel_m")
    if (force is None) != (velocity is None):
        missing = "damper_velocity_mps" if velocity is None else "damper_force_n"
        raise ValueError(
            f"{missing} is required: damper_force_n and damper_velocity_mps go together"
        )

    out: dict[str, float | int | None] = {"duration_s": n / fs}
    if acc is not None:
        start = _checks.skip_samples(wk_skip_s, fs, n, name="wk_skip_s")
        a_w = wk_filter(acc, fs, wk_method)[start:]
        out["wk_rms_mps2"] = _rms(a_w)
        out["vdv_mps175"] = vdv(a_w, fs)
        out["wk_crest_factor_ratio"] = crest_factor(a_w)
        out["acc_rms_mps2"] = rms(acc)
        out["acc_peak_mps2"] = peak_abs(acc)
    if tyre is not None:
        assert tyre_static_force_n is not None
        out["tyre_load_rms_rel"] = tyre_load_rms(tyre, tyre_static_force_n)
        out["tyre_load_peak_rel"] = tyre_load_peak(tyre, tyre_static_force_n)
        out["lift_off_time_frac"] = lift_off_fraction(tyre)
    if travel is not None:
        assert travel_static_m is not None
        out["travel_rms_m"] = travel_rms(travel, travel_static_m)
        out["travel_peak_m"] = travel_peak(travel, travel_static_m)
    if stop is not None:
        out["bump_stop_contacts_count"] = count_episodes(stop)
    if force is not None and velocity is not None:
        energy = damper_energy(force, velocity, fs, force_sign=damper_force_sign)
        out["damper_energy_j"] = energy
        out["damper_power_mean_w"] = energy / (n / fs)
    if pressure is not None:
        out["pressure_peak_pa"] = pressure_peak(pressure)
    if cav is not None:
        out["cavitation_time_frac"] = cavitation_fraction(cav)
    if command is not None:
        out["valve_activity_per_s"] = valve_activity(command, fs)
    return RideMetrics(**out)  # type: ignore[arg-type]


# --------------------------------------------------------------------------------------------
# The metric set: one name per metric, shared by the benchmark, the training evaluation and
# RideMetrics
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Metric:
    """One metric of :class:`RideMetrics`: its key (the field name, unit included), unit,
    short label for tables and plots, and meaning."""

    key: str
    unit: str
    label: str
    description: str


#: every metric of :class:`RideMetrics` (all fields but ``duration_s``), in field order
METRICS: tuple[Metric, ...] = (
    Metric("wk_rms_mps2", "m/s^2", "a_w r.m.s.", "ISO 2631-1 Wk-weighted r.m.s. body acceleration a_w"),
    Metric("vdv_mps175", "m/s^1.75", "VDV", "vibration dose value of a_w, (integral of a_w^4 dt)^(1/4)"),
    Metric("wk_crest_factor_ratio", "1", "crest factor", "peak |a_w| / a_w r.m.s."),
    Metric("acc_rms_mps2", "m/s^2", "acc r.m.s.", "unweighted r.m.s. body acceleration"),
    Metric("acc_peak_mps2", "m/s^2", "acc peak", "peak |body acceleration| (unweighted)"),
    Metric("tyre_load_rms_rel", "1", "tyre load r.m.s.", "r.m.s. dynamic tyre load over the static load"),
    Metric("tyre_load_peak_rel", "1", "tyre load peak", "peak |F_tyre - F_static| / F_static"),
    Metric("lift_off_time_frac", "1", "lift-off", "fraction of time with the tyre off the road"),
    Metric("travel_rms_m", "m", "travel r.m.s.", "r.m.s. suspension travel about its static value"),
    Metric("travel_peak_m", "m", "travel peak", "peak |suspension travel| about its static value"),
    Metric("bump_stop_contacts_count", "count", "bump-stop contacts",
           "separate episodes of bump- or rebound-stop contact"),
    Metric("damper_energy_j", "J", "damper energy", "work done on the damper (positive: absorbed)"),
    Metric("damper_power_mean_w", "W", "damper power", "damper energy over the record length"),
    Metric("pressure_peak_pa", "Pa", "peak pressure", "highest chamber pressure (absolute)"),
    Metric("cavitation_time_frac", "1", "cavitation", "fraction of time with a chamber at vapour pressure"),
    Metric("valve_activity_per_s", "1/s", "valve activity",
           "mean |d valve position / dt| (0 soft .. 1 firm), averaged over the valve entries"),
)
METRIC_KEYS: tuple[str, ...] = tuple(m.key for m in METRICS)

#: per-step series of the environment (its ``info``) that :func:`from_env_steps` reads
ENV_STEP_SERIES = (
    "wk_acc_sq_mean_m2ps4", "wk_acc_4th_mean_m4ps8", "wk_acc_peak_mps2", "acc_sq_mean_m2ps4", "acc_sprung_mps2",
    "tyre_load_rel_sq_mean", "tyre_force_n", "lift_off", "travel_m", "bump_stop", "damper_work_j",
    "peak_pressure_pa", "cavitation",
)


def from_env_steps(
    series: Mapping[str, ArrayLike],
    dt_s: float,
    static_tyre_force_n: float,
    valve_position: ArrayLike | None = None,
) -> RideMetrics:
    """:class:`RideMetrics` of an environment episode, from its per-step ``info`` series.

    The comfort metrics and the tyre-load r.m.s. come from the env's exact per-step sums over
    the physics substeps (``wk_acc_sq_mean_m2ps4``, ...); peaks, travel, lift-off, bump stops,
    pressure and cavitation from the per-step samples and flags. Travel is about the static
    ride height (the env's travel is 0 there).

    Parameters
    ----------
    series : mapping of str to array_like
        One entry per name of :data:`ENV_STEP_SERIES`, one value per control step.
    dt_s : float
        Control period, s.
    static_tyre_force_n : float
        Static wheel load, N (> 0).
    valve_position : array_like, optional
        Valve positions per step (0 soft .. 1 firm), shape ``(steps,)`` or ``(steps, entries)``;
        without it (or with fewer than 2 steps) the valve activity is 0.

    Returns
    -------
    RideMetrics
        Every metric set (none is ``None``); ``wk_crest_factor_ratio`` is NaN for a zero a_w.

    Raises
    ------
    ValueError
        Naming the series: a missing one, an empty episode, or series of different lengths.
    """
    dt = _checks.positive("dt_s", dt_s)
    missing = [k for k in ENV_STEP_SERIES if k not in series]
    if missing:
        raise ValueError(f"series: missing per-step series {missing}")
    num = {k: _checks.series(k, series[k]) for k in ENV_STEP_SERIES
           if k not in ("lift_off", "bump_stop", "cavitation")}
    flags = {k: _checks.flags(k, series[k]) for k in ("lift_off", "bump_stop", "cavitation")}
    n = _checks.same_length(**num, **flags)
    energy = float(np.sum(num["damper_work_j"]))
    wk_rms = math.sqrt(float(np.mean(num["wk_acc_sq_mean_m2ps4"])))
    activity = 0.0
    if valve_position is not None:
        valves = np.asarray(valve_position, dtype=float).reshape(n, -1)
        if n >= 2 and valves.shape[1]:
            activity = float(np.mean([valve_activity(valves[:, j], 1.0 / dt) for j in range(valves.shape[1])]))
    peak_wk = float(np.max(num["wk_acc_peak_mps2"]))
    return RideMetrics(
        duration_s=n * dt,
        wk_rms_mps2=wk_rms,
        vdv_mps175=float(np.sum(num["wk_acc_4th_mean_m4ps8"]) * dt) ** 0.25,
        wk_crest_factor_ratio=peak_wk / wk_rms if wk_rms > 0 else math.nan,
        acc_rms_mps2=math.sqrt(float(np.mean(num["acc_sq_mean_m2ps4"]))),
        acc_peak_mps2=peak_abs(num["acc_sprung_mps2"]),
        tyre_load_rms_rel=math.sqrt(float(np.mean(num["tyre_load_rel_sq_mean"]))),
        tyre_load_peak_rel=tyre_load_peak(num["tyre_force_n"], static_tyre_force_n),
        lift_off_time_frac=float(np.mean(flags["lift_off"])),
        travel_rms_m=travel_rms(num["travel_m"], 0.0),
        travel_peak_m=travel_peak(num["travel_m"], 0.0),
        bump_stop_contacts_count=count_episodes(flags["bump_stop"]),
        damper_energy_j=energy,
        damper_power_mean_w=energy / (n * dt),
        pressure_peak_pa=pressure_peak(num["peak_pressure_pa"]),
        cavitation_time_frac=cavitation_fraction(flags["cavitation"]),
        valve_activity_per_s=activity,
    )
