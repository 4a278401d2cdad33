"""Deterministic road events: flat, bump, speed hump, pothole, step, sine and swept sine.

Each function returns a :class:`~shockenv.road.profile.RoadProfile` starting at ``x = 0``. Events
start at zero height; all but :func:`step` also end at zero height, so the constant-height
extension of a profile makes them sit on a flat road. Chain them with :func:`sequence` or
:func:`~shockenv.road.profile.concatenate`.

Sample spacing is at most ``dx_m``, reduced so that every breakpoint (edge start, crest, end) is a
sample; curved parts get at least 16 intervals. The quarter car sees the profile through a point
contact: tyre enveloping of short features is not modelled here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from shockenv import _checks
from shockenv.road.profile import RoadProfile, concatenate

#: Edge shapes: ``"smooth"`` is a half-cosine (continuous slope), ``"sharp"`` a straight ramp.
EDGES = ("smooth", "sharp")

_MIN_CURVED_INTERVALS = 16
_DEFAULT_DX_M = 0.01
_SHARP_EDGE_M = 0.01  # default wall length of a sharp pothole: ~ a broken asphalt edge
_MIN_POINTS_PER_WAVELENGTH = 8


def _grid(breaks_m: Sequence[float], curved: Sequence[bool], dx_m: float) -> NDArray[np.float64]:
    """Samples over ``breaks_m`` (m) with spacing <= ``dx_m`` (m) that include every break."""
    pieces = [np.array([breaks_m[0]], dtype=np.float64)]
    for start, end, is_curved in zip(breaks_m[:-1], breaks_m[1:], curved):
        if end <= start:
            continue  # zero-length segment, e.g. no plateau
        intervals = max(math.ceil((end - start) / dx_m - 1e-9), 1)
        if is_curved:
            intervals = max(intervals, _MIN_CURVED_INTERVALS)
        pieces.append(np.linspace(start, end, intervals + 1)[1:])
    return np.concatenate(pieces)


def _edge_shape(s: NDArray[np.float64], edge: str) -> NDArray[np.float64]:
    """Rise from 0 to 1 over ``s`` in [0, 1] (clipped outside), straight or half-cosine."""
    s = np.clip(s, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * s)) if edge == "smooth" else s


def _plateau(height_m: float, length_m: float, edge_length_m: float, edge: str,
             dx_m: float) -> RoadProfile:
    """Rise over ``edge_length_m``, hold ``height_m``, fall over ``edge_length_m``; all in m."""
    breaks = [0.0, edge_length_m, length_m - edge_length_m, length_m]
    x = _grid(breaks, [edge == "smooth", False, edge == "smooth"], dx_m)
    # min(x, L - x) is the distance from the nearer end: the same edge shape both sides.
    return RoadProfile(x, height_m * _edge_shape(np.minimum(x, length_m - x) / edge_length_m, edge))


def flat(length_m: float) -> RoadProfile:
    """Level road at zero height.

    Parameters
    ----------
    length_m : float
        Length in m, > 0.

    Returns
    -------
    RoadProfile
        Two samples, ``x = [0, length_m]``, ``z = [0, 0]`` (exact under linear interpolation).
    """
    length = _checks.positive("length_m", length_m)
    return RoadProfile(np.array([0.0, length]), np.zeros(2))


def bump(height_m: float, length_m: float, *, dx_m: float = _DEFAULT_DX_M) -> RoadProfile:
    """Cosine bump ``z = height_m / 2 * (1 - cos(2 pi x / length_m))`` on ``[0, length_m]``.

    Parameters
    ----------
    height_m : float
        Crest height in m, > 0, reached at ``x = length_m / 2``.
    length_m : float
        Base length in m, > 0.
    dx_m : float, optional
        Maximum sample spacing in m.

    Returns
    -------
    RoadProfile
        The bump, zero height and zero slope at both ends.
    """
    height = _checks.positive("height_m", height_m)
    length = _checks.positive("length_m", length_m)
    dx = _checks.positive("dx_m", dx_m)
    # A smooth plateau with half-length edges and no plateau is exactly the cosine bump.
    return _plateau(height, length, 0.5 * length, "smooth", dx)


def speed_hump(
    height_m: float = 0.075,
    length_m: float = 3.7,
    *,
    shape: str = "circular",
    dx_m: float = _DEFAULT_DX_M,
) -> RoadProfile:
    """Road speed hump; defaults are a typical residential hump, 75 mm high and 3.7 m (12 ft) long.

    Parameters
    ----------
    height_m : float, optional
        Crest height in m, > 0.
    length_m : float, optional
        Length along the road in m, > 0.
    shape : {"circular", "cosine"}, optional
        ``"circular"``: circular arc through both ends and the crest (radius
        ``(length_m**2 / 4 + height_m**2) / (2 height_m)``, a slope step at the ends, like a
        built hump). ``"cosine"``: the cosine bump of :func:`bump`.
    dx_m : float, optional
        Maximum sample spacing in m.

    Returns
    -------
    RoadProfile
        The hump, zero height at both ends, crest ``height_m`` at ``length_m / 2``.
    """
    height = _checks.positive("height_m", height_m)
    length = _checks.positive("length_m", length_m)
    dx = _checks.positive("dx_m", dx_m)
    _checks.one_of("shape", shape, ("circular", "cosine"))
    if shape == "cosine":
        return bump(height, length, dx_m=dx)
    half = 0.5 * length
    radius = (half**2 + height**2) / (2.0 * height)
    x = _grid([0.0, half, length], [True, True], dx)
    u = x - half
    # sqrt(R^2 - u^2) - (R - h), rewritten with R^2 - (R - h)^2 = half^2 so it is exactly 0 at
    # the ends and h at the crest instead of a difference of nearly equal numbers.
    z = (half - u) * (half + u) / (np.sqrt(radius**2 - u**2) + (radius - height))
    return RoadProfile(x, z)


def pothole(
    depth_m: float,
    length_m: float,
    *,
    edge: str = "smooth",
    edge_length_m: float | None = None,
    dx_m: float = _DEFAULT_DX_M,
) -> RoadProfile:
    """Pothole: a fall of ``depth_m`` over ``edge_length_m``, flat bottom, and the same rise.

    Parameters
    ----------
    depth_m : float
        Depth in m, > 0; the bottom is at ``z = -depth_m``.
    length_m : float
        Length along the road in m (rim to rim), > 0.
    edge : {"smooth", "sharp"}, optional
        Wall shape: ``"smooth"`` half-cosine, ``"sharp"`` straight ramp (a slope step at the rim
        and the bottom).
    edge_length_m : float, optional
        Horizontal length of each wall in m, ``0 < edge_length_m <= length_m / 2``. Default:
        ``length_m / 2`` for ``"smooth"`` (a cosine dip, no flat bottom) and
        ``min(0.01, length_m / 2)`` for ``"sharp"`` (nearly vertical walls).
    dx_m : float, optional
        Maximum sample spacing in m.

    Returns
    -------
    RoadProfile
        The pothole, zero height at both rims.
    """
    depth = _checks.positive("depth_m", depth_m)
    length = _checks.positive("length_m", length_m)
    dx = _checks.positive("dx_m", dx_m)
    _checks.one_of("edge", edge, EDGES)
    if edge_length_m is None:
        edge_length = 0.5 * length if edge == "smooth" else min(_SHARP_EDGE_M, 0.5 * length)
    else:
        edge_length = _checks.positive("edge_length_m", edge_length_m)
        if edge_length > 0.5 * length:
            raise ValueError(
                f"edge_length_m must be <= length_m / 2 = {0.5 * length:g}, got {edge_length_m!r}"
            )
    return _plateau(-depth, length, edge_length, edge, dx)


def step(
    height_m: float,
    *,
    ramp_length_m: float = 0.02,
    edge: str = "smooth",
    dx_m: float = _DEFAULT_DX_M,
) -> RoadProfile:
    """Step of ``height_m`` (negative: step down) over a short ramp, so road velocity stays finite.

    Parameters
    ----------
    height_m : float
        Final height in m (any finite value).
    ramp_length_m : float, optional
        Horizontal ramp length in m, > 0. At speed ``V`` the road velocity peaks at
        ``pi / 2 * V * height_m / ramp_length_m`` (smooth) or ``V * height_m / ramp_length_m``
        (sharp).
    edge : {"smooth", "sharp"}, optional
        Ramp shape: half-cosine (continuous slope) or straight.
    dx_m : float, optional
        Maximum sample spacing in m.

    Returns
    -------
    RoadProfile
        The ramp from ``z = 0`` at ``x = 0`` to ``z = height_m`` at ``x = ramp_length_m``;
        the constant extension holds ``height_m`` beyond it.
    """
    height = _checks.finite("height_m", height_m)
    ramp = _checks.positive("ramp_length_m", ramp_length_m)
    dx = _checks.positive("dx_m", dx_m)
    _checks.one_of("edge", edge, EDGES)
    x = _grid([0.0, ramp], [edge == "smooth"], dx)
    return RoadProfile(x, height * _edge_shape(x / ramp, edge))


def _check_resolution(dx_m: float, wavelength_m: float, what: str) -> None:
    """Raise unless ``dx_m`` gives at least 8 samples per ``wavelength_m`` (both in m)."""
    if dx_m > wavelength_m / _MIN_POINTS_PER_WAVELENGTH:
        raise ValueError(
            f"dx_m={dx_m!r} is too coarse for the {what} wavelength {wavelength_m:g} m: "
            f"need dx_m <= wavelength / {_MIN_POINTS_PER_WAVELENGTH} = "
            f"{wavelength_m / _MIN_POINTS_PER_WAVELENGTH:g} m"
        )


def sine(
    amplitude_m: float,
    wavelength_m: float,
    length_m: float,
    *,
    phase_rad: float = 0.0,
    dx_m: float = _DEFAULT_DX_M,
) -> RoadProfile:
    """Sinusoidal road ``z = amplitude_m * sin(2 pi x / wavelength_m + phase_rad)``.

    Driven at speed ``V`` it excites the frequency ``f = V / wavelength_m`` (Hz).

    Parameters
    ----------
    amplitude_m : float
        Amplitude in m, > 0.
    wavelength_m : float
        Wavelength in m, > 0.
    length_m : float
        Length in m, > 0.
    phase_rad : float, optional
        Phase at ``x = 0`` in rad.
    dx_m : float, optional
        Maximum sample spacing in m, at most ``wavelength_m / 8``.

    Returns
    -------
    RoadProfile
        The sine; starts at zero height for ``phase_rad = 0``.
    """
    amplitude = _checks.positive("amplitude_m", amplitude_m)
    wavelength = _checks.positive("wavelength_m", wavelength_m)
    length = _checks.positive("length_m", length_m)
    phase = _checks.finite("phase_rad", phase_rad)
    dx = _checks.positive("dx_m", dx_m)
    _check_resolution(dx, wavelength, "sine")
    x = _grid([0.0, length], [True], dx)
    return RoadProfile(x, amplitude * np.sin(2.0 * np.pi * x / wavelength + phase))


def swept_sine(
    amplitude_m: float,
    f_start_hz: float,
    f_end_hz: float,
    duration_s: float,
    speed_mps: float,
    *,
    sweep: str = "log",
    amplitude_mode: str = "displacement",
    dx_m: float | None = None,
) -> RoadProfile:
    """Swept sine defined in time, laid on the road by ``x = speed_mps * t``.

    ``z(t) = a(t) sin(phi(t))`` with instantaneous frequency ``f(t) = dphi/dt / (2 pi)`` going
    from ``f_start_hz`` at ``t = 0`` to ``f_end_hz`` at ``t = duration_s``:

    - ``sweep="linear"``: ``f(t) = f0 + (f1 - f0) t / T``;
    - ``sweep="log"``: ``f(t) = f0 (f1 / f0) ** (t / T)`` (equal time per octave).

    The profile is only a frequency sweep when driven at ``speed_mps``; at another speed ``V``
    every frequency scales by ``V / speed_mps``.

    Parameters
    ----------
    amplitude_m : float
        Displacement amplitude in m, > 0 (at ``f_start_hz`` when ``amplitude_mode="velocity"``).
    f_start_hz, f_end_hz : float
        Start and end frequencies in Hz, > 0 and different (up or down sweep).
    duration_s : float
        Sweep duration in s, > 0; the road is ``speed_mps * duration_s`` m long.
    speed_mps : float
        Speed in m/s, > 0, at which the sweep is meant to be driven.
    sweep : {"log", "linear"}, optional
        Frequency law.
    amplitude_mode : {"displacement", "velocity"}, optional
        ``"displacement"``: constant displacement amplitude ``a = amplitude_m``.
        ``"velocity"``: constant road-velocity amplitude ``2 pi f_start_hz amplitude_m`` m/s,
        i.e. ``a(t) = amplitude_m f_start_hz / f(t)``; constant up to the slow-sweep term
        ``a'(t) sin(phi)``, which is small when many cycles are spent per octave.
    dx_m : float, optional
        Maximum sample spacing in m. Default ``min(0.01, lambda_min / 32)`` with the shortest
        wavelength ``lambda_min = speed_mps / max(f_start_hz, f_end_hz)``; an explicit value must
        be at most ``lambda_min / 8``.

    Returns
    -------
    RoadProfile
        The sweep, starting at zero height.
    """
    amplitude = _checks.positive("amplitude_m", amplitude_m)
    f0 = _checks.positive("f_start_hz", f_start_hz)
    f1 = _checks.positive("f_end_hz", f_end_hz)
    duration = _checks.positive("duration_s", duration_s)
    speed = _checks.positive("speed_mps", speed_mps)
    _checks.one_of("sweep", sweep, ("log", "linear"))
    _checks.one_of("amplitude_mode", amplitude_mode, ("displacement", "velocity"))
    if f1 == f0:
        raise ValueError(f"f_end_hz must differ from f_start_hz={f_start_hz!r}; use sine()")
    shortest_wavelength = speed / max(f0, f1)
    if dx_m is None:
        dx = min(_DEFAULT_DX_M, shortest_wavelength / 32.0)
    else:
        dx = _checks.positive("dx_m", dx_m)
        _check_resolution(dx, shortest_wavelength, "shortest swept")
    x = _grid([0.0, speed * duration], [True], dx)
    t = x / speed
    if sweep == "linear":
        freq = f0 + (f1 - f0) * t / duration
        phase = 2.0 * np.pi * (f0 * t + 0.5 * (f1 - f0) * t**2 / duration)
    else:
        rate = math.log(f1 / f0) / duration  # 1/s
        freq = f0 * np.exp(rate * t)
        phase = 2.0 * np.pi * f0 * np.expm1(rate * t) / rate
    envelope = amplitude if amplitude_mode == "displacement" else amplitude * f0 / freq
    return RoadProfile(x, envelope * np.sin(phase))


def sequence(
    profiles: Sequence[RoadProfile],
    *,
    gap_m: float = 0.0,
    lead_in_m: float = 0.0,
    lead_out_m: float = 0.0,
) -> RoadProfile:
    """Chain profiles with flat stretches: lead-in, profiles separated by gaps, lead-out.

    Heights are continuous (see :func:`~shockenv.road.profile.concatenate`): after a step the
    following flat stretches and events sit at the new height.

    Parameters
    ----------
    profiles : Sequence[RoadProfile]
        One or more profiles, in driving order.
    gap_m : float, optional
        Flat length in m between consecutive profiles, >= 0.
    lead_in_m, lead_out_m : float, optional
        Flat length in m before the first and after the last profile, >= 0.

    Returns
    -------
    RoadProfile
        The combined profile, starting at ``x = 0`` if ``lead_in_m > 0``.
    """
    gap = _checks.non_negative("gap_m", gap_m)
    lead_in = _checks.non_negative("lead_in_m", lead_in_m)
    lead_out = _checks.non_negative("lead_out_m", lead_out_m)
    if len(profiles) == 0:
        raise ValueError("profiles must contain at least one RoadProfile, got none")
    parts: list[RoadProfile] = [flat(lead_in)] if lead_in > 0.0 else []
    for i, profile in enumerate(profiles):
        if i > 0 and gap > 0.0:
            parts.append(flat(gap))
        parts.append(profile)
    if lead_out > 0.0:
        parts.append(flat(lead_out))
    return concatenate(parts)


#: Ranges of the random events of :func:`scatter_events` (uniform draws; SI units). They span
#: the benchmark's events and beyond: residential humps, potholes, kerb-like steps.
RANDOM_EVENT_RANGES = {
    "speed_hump": {"height_m": (0.03, 0.09), "length_m": (3.0, 4.5)},
    "pothole": {"depth_m": (0.02, 0.06), "length_m": (0.4, 1.2), "edge_fraction": (0.15, 0.5)},
    "step": {"height_m": (0.015, 0.06), "ramp_length_m": (0.15, 0.3)},  # up or down, equally likely
}


def random_event(rng: np.random.Generator) -> RoadProfile:
    """One speed hump, pothole or step (equally likely), sized from :data:`RANDOM_EVENT_RANGES`."""
    kind = ("speed_hump", "pothole", "step")[int(rng.integers(3))]
    r = RANDOM_EVENT_RANGES[kind]

    def draw(name: str) -> float:
        return float(rng.uniform(*r[name]))

    if kind == "speed_hump":
        return speed_hump(draw("height_m"), draw("length_m"))
    if kind == "pothole":
        length = draw("length_m")
        return pothole(draw("depth_m"), length, edge="smooth", edge_length_m=draw("edge_fraction") * length)
    sign = 1.0 if rng.random() < 0.5 else -1.0
    return step(sign * draw("height_m"), ramp_length_m=draw("ramp_length_m"))


def scatter_events(rng: np.random.Generator, base: RoadProfile, events_per_km: float, *,
                   margin_m: float = 5.0) -> RoadProfile:
    """``base`` with a Poisson number of :func:`random_event` added on top at uniform positions.

    The mean count is ``events_per_km * base.length_m / 1000``; events start between ``margin_m``
    from the start and ``margin_m`` plus an event's length from the end, and may overlap. A step
    shifts the rest of the road by its height. The result keeps every base sample and adds
    each event's own samples, so the events are as finely resolved as when driven alone.
    """
    rate = _checks.non_negative("events_per_km", events_per_km)
    margin = _checks.non_negative("margin_m", margin_m)
    x0, length = float(base.x_m[0]), base.length_m
    n = int(rng.poisson(rate * length / 1000.0))
    if n == 0:
        return base
    xs, placed = [base.x_m], []
    for _ in range(n):
        ev = random_event(rng)
        room = length - 2.0 * margin - ev.length_m
        if room <= 0:
            continue
        start = x0 + margin + float(rng.uniform(0.0, room))
        placed.append((start, ev))
        xs.append(ev.x_m + start)
    x = np.unique(np.concatenate(xs))
    z = base.height(x).astype(float)
    for start, ev in placed:
        z += ev.height(x - start)
    return RoadProfile(x, z)
