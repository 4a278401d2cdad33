"""Road profiles in the spatial domain, their time-domain view, CSV I/O and concatenation.

A road is a sampled height ``z_m`` over increasing distance ``x_m`` (both in m). Between samples the
road is the piecewise-linear interpolant; beyond either end it is extended at the end height
(flat). :meth:`RoadProfile.height` and :meth:`RoadProfile.slope` describe that same function, so
road velocity ``V * slope`` integrates exactly to the height the tyre sees.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from shockenv import _checks
from shockenv._jit import NJIT

FloatArray = NDArray[np.float64]

_CSV_HEADER = "distance_m,height_m"


def _checked_copy(name: str, values: ArrayLike) -> FloatArray:
    """Return a 1-D float64 copy of ``values``, checking that it is finite."""
    array = np.array(values, dtype=np.float64)
    if array.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {array.shape}")
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        raise ValueError(f"{name} must be finite; {name}[{bad[0]}]={array[bad[0]]!r}")
    return array


@njit(**NJIT)
def _search_right(x: FloatArray, q: FloatArray) -> NDArray[np.int64]:
    """``np.searchsorted(x, q, side="right")`` for increasing ``x`` and 1-D ``q``: a walk along
    ``x`` while ``q`` ascends (O(len(x) + len(q)); the env samples its whole road at increasing
    distances at each reset, 2-3x faster than numpy's binary searches), a binary search at each
    step back. NaN goes to the end, as numpy sorts it."""
    n = x.shape[0]
    out = np.empty(q.shape[0], dtype=np.int64)
    j = 0
    previous = -np.inf
    for k in range(q.shape[0]):
        v = q[k]
        if v != v:
            out[k] = n
            continue
        if v < previous:
            j = np.searchsorted(x, v, side="right")
        while j < n and x[j] <= v:
            j += 1
        out[k] = j
        previous = v
    return out


def _read_only(array: FloatArray) -> FloatArray:
    """Return a read-only view of ``array``."""
    view = array.view()
    view.flags.writeable = False
    return view


@dataclass(frozen=True, eq=False, repr=False)
class RoadProfile:
    """A road height profile sampled over distance.

    The road between samples is the piecewise-linear interpolant of ``(x_m, z_m)``. Outside
    ``[x_m[0], x_m[-1]]`` it is extended at constant height (``z_m[0]`` before, ``z_m[-1]``
    after) with zero slope; use :attr:`length_m` to make a profile long enough for an episode.

    Parameters
    ----------
    x_m : array_like
        Distance along the road in m, 1-D, finite and strictly increasing, at least 2 samples.
    z_m : array_like
        Road height in m at each ``x_m``, same shape, finite.

    Raises
    ------
    ValueError
        If the arrays are not 1-D, differ in length, have fewer than 2 samples, contain
        non-finite values, or ``x_m`` is not strictly increasing (the message names the index).

    Notes
    -----
    ``x_m`` and ``z_m`` are read-only views of private float64 copies, so a profile cannot change
    under a simulation that holds it. Query it with :meth:`height` rather than ``np.interp`` on
    ``x_m``/``z_m``: NumPy copies read-only arrays passed to ``np.interp``.
    """

    x_m: FloatArray
    z_m: FloatArray
    # Private writeable copies behind the public read-only views: np.interp copies read-only
    # inputs on every call (~0.1 ms for 40k samples), too slow for a per-step query.
    _x: FloatArray = field(init=False)
    _z: FloatArray = field(init=False)
    # Slope in m/m indexed by searchsorted(x, ., "right"): 0 before the start, segment i - 1's
    # slope for i = 1..n-1, 0 from the end on. Cached because the env queries it every step.
    _dzdx: FloatArray = field(init=False)

    def __post_init__(self) -> None:
        x = _checked_copy("x_m", self.x_m)
        z = _checked_copy("z_m", self.z_m)
        if x.shape != z.shape:
            raise ValueError(f"x_m and z_m must have the same length, got {x.size} and {z.size}")
        if x.size < 2:
            raise ValueError(f"x_m must have at least 2 samples, got {x.size}")
        dx = np.diff(x)
        bad = np.flatnonzero(dx <= 0.0)
        if bad.size:
            i = int(bad[0])
            raise ValueError(
                f"x_m must be strictly increasing; x_m[{i + 1}]={x[i + 1]!r} <= x_m[{i}]={x[i]!r}"
            )
        object.__setattr__(self, "_x", x)
        object.__setattr__(self, "_z", z)
        object.__setattr__(self, "_dzdx", np.concatenate([[0.0], np.diff(z) / dx, [0.0]]))
        object.__setattr__(self, "x_m", _read_only(x))
        object.__setattr__(self, "z_m", _read_only(z))

    def __reduce__(self) -> tuple[type[RoadProfile], tuple[FloatArray, FloatArray]]:
        # Rebuild through __init__ so an unpickled copy (e.g. in a subprocess vector env) is
        # validated and read-only again.
        return (RoadProfile, (self._x, self._z))

    def __repr__(self) -> str:
        return (
            f"RoadProfile({self.x_m.size} samples, x {self.x_m[0]:g}..{self.x_m[-1]:g} m, "
            f"z {self.z_m.min():g}..{self.z_m.max():g} m)"
        )

    @property
    def length_m(self) -> float:
        """Distance covered by the samples, ``x_m[-1] - x_m[0]``, in m."""
        return float(self.x_m[-1] - self.x_m[0])

    def height(self, x_m: ArrayLike) -> FloatArray | np.float64:
        """Road height at distance(s) ``x_m``.

        Parameters
        ----------
        x_m : array_like
            Distance(s) along the road in m, any shape.

        Returns
        -------
        numpy.ndarray or numpy.float64
            Height in m, same shape as ``x_m``; linear between samples, constant beyond the ends.
        """
        return np.interp(x_m, self._x, self._z)

    def slope(self, x_m: ArrayLike) -> FloatArray | np.float64:
        """Road slope ``dz/dx`` (m/m) at distance(s) ``x_m``; road velocity is ``V * slope``.

        This is the exact derivative of :meth:`height`: constant on each segment and taken from
        the segment to the right at a sample point (right-continuous), and zero beyond the ends
        (including exactly at ``x_m[-1]``), matching the constant-height extension.

        Parameters
        ----------
        x_m : array_like
            Distance(s) along the road in m, any shape.

        Returns
        -------
        numpy.ndarray or numpy.float64
            Slope in m/m, same shape as ``x_m``.
        """
        q = np.asarray(x_m)
        # the compiled walk for the env's queries; only for the one array type it is compiled for
        # (a strided or read-only query would compile and cache another copy: numpy's search then)
        if q.ndim == 1 and q.dtype == np.float64 and q.flags.c_contiguous and q.flags.writeable:
            return self._dzdx[_search_right(self._x, q)]
        return self._dzdx[np.searchsorted(self._x, q, side="right")]

    def preview(self, x_m: ArrayLike, distances_m: ArrayLike) -> FloatArray:
        """Road heights ahead of ``x_m``: ``height(x_m + d)`` for each look-ahead distance ``d``.

        Parameters
        ----------
        x_m : array_like
            Current distance(s) along the road in m, any shape (e.g. one per vector env).
        distances_m : array_like
            1-D look-ahead distances in m (negative values look behind).

        Returns
        -------
        numpy.ndarray
            Heights in m with shape ``np.shape(x_m) + (len(distances_m),)``.

        Raises
        ------
        ValueError
            If ``distances_m`` is not 1-D.
        """
        d = np.asarray(distances_m, dtype=np.float64)
        if d.ndim != 1:
            raise ValueError(f"distances_m must be 1-D, got shape {d.shape}")
        return self.height(np.asarray(x_m, dtype=np.float64)[..., np.newaxis] + d)

    def translated(self, distance_m: float = 0.0, height_m: float = 0.0) -> RoadProfile:
        """Return a copy moved by ``distance_m`` along the road and ``height_m`` vertically.

        Parameters
        ----------
        distance_m : float, optional
            Shift added to ``x_m``, in m.
        height_m : float, optional
            Shift added to ``z_m``, in m (e.g. ``-road.z_m[0]`` to start at zero height).

        Returns
        -------
        RoadProfile
            The shifted profile.
        """
        dx = _checks.finite("distance_m", distance_m)
        dz = _checks.finite("height_m", height_m)
        return RoadProfile(self.x_m + dx, self.z_m + dz)

    def at_speed(self, speed_mps: float, dt_s: float | None = None) -> TimeProfile:
        """Time-domain view of the road driven at constant speed, ``x = x_m[0] + V t``.

        Parameters
        ----------
        speed_mps : float
            Forward speed ``V`` in m/s, > 0.
        dt_s : float, optional
            Sample period in s of the returned arrays. ``None`` (default) samples at the
            profile's own points, ``t = (x_m - x_m[0]) / V``.

        Returns
        -------
        TimeProfile
            ``t_s``, ``z_m`` and ``zdot_mps = V * slope`` (right-continuous, see :meth:`slope`),
            plus exact ``height(t)`` / ``velocity(t)`` methods for an ODE right-hand side. It
            unpacks as ``t_s, z_m, zdot_mps = road.at_speed(V)``.
        """
        speed = _checks.positive("speed_mps", speed_mps)
        if dt_s is None:
            x = self.x_m  # the sample points themselves: no round-off in x -> t -> x
            t = (x - self.x_m[0]) / speed
        else:
            dt = _checks.positive("dt_s", dt_s)
            duration = self.length_m / speed
            # 1e-9 keeps the last sample when duration is an integer multiple of dt up to round-off
            t = dt * np.arange(int(np.floor(duration / dt + 1e-9)) + 1)
            x = self.x_m[0] + speed * t
        return TimeProfile(
            t_s=t,
            z_m=np.asarray(self.height(x)),
            zdot_mps=speed * np.asarray(self.slope(x)),
            speed_mps=speed,
            road=self,
        )

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write the profile as a two-column CSV with header ``distance_m,height_m``.

        Values are written with 17 significant digits so :func:`from_csv` restores them exactly.

        Parameters
        ----------
        path : str or os.PathLike
            Output file.
        """
        np.savetxt(
            path,
            np.column_stack([self.x_m, self.z_m]),
            delimiter=",",
            header=_CSV_HEADER,
            comments="",
            fmt="%.17g",
        )


@dataclass(frozen=True, eq=False, repr=False)
class TimeProfile:
    """A road driven at constant speed: road height and road velocity over time.

    Made by :meth:`RoadProfile.at_speed`. Time ``t = 0`` is the start of the road, ``x_m[0]``.

    Parameters
    ----------
    t_s : numpy.ndarray
        Sample times in s.
    z_m : numpy.ndarray
        Road height in m at ``t_s``.
    zdot_mps : numpy.ndarray
        Road vertical velocity in m/s at ``t_s`` (``V * slope``).
    speed_mps : float
        Forward speed in m/s.
    road : RoadProfile
        The spatial profile, used by :meth:`height` and :meth:`velocity` at arbitrary times.
    """

    t_s: FloatArray
    z_m: FloatArray
    zdot_mps: FloatArray
    speed_mps: float
    road: RoadProfile

    def __post_init__(self) -> None:
        for name in ("t_s", "z_m", "zdot_mps"):
            object.__setattr__(self, name, _read_only(_checked_copy(name, getattr(self, name))))

    def __reduce__(self) -> tuple[type[TimeProfile], tuple]:
        # As RoadProfile.__reduce__: unpickled arrays are read-only again.
        return (TimeProfile, (self.t_s, self.z_m, self.zdot_mps, self.speed_mps, self.road))

    def __repr__(self) -> str:
        return (
            f"TimeProfile({self.t_s.size} samples, {self.duration_s:g} s at "
            f"{self.speed_mps:g} m/s)"
        )

    def __iter__(self) -> Iterator[FloatArray]:
        # Allows ``t, z, zdot = road.at_speed(V)``.
        return iter((self.t_s, self.z_m, self.zdot_mps))

    @property
    def duration_s(self) -> float:
        """Time to drive the whole profile, ``length_m / speed_mps``, in s."""
        return self.road.length_m / self.speed_mps

    def height(self, t_s: ArrayLike) -> FloatArray | np.float64:
        """Road height ``z_r(t)`` in m at time(s) ``t_s`` (s), exact for any ``t_s``."""
        return self.road.height(self.road.x_m[0] + self.speed_mps * np.asarray(t_s))

    def velocity(self, t_s: ArrayLike) -> FloatArray | np.float64:
        """Road vertical velocity ``dz_r/dt`` in m/s at time(s) ``t_s`` (s), exact derivative of
        :meth:`height`."""
        return self.speed_mps * self.road.slope(self.road.x_m[0] + self.speed_mps * np.asarray(t_s))


def from_csv(path: str | os.PathLike[str], *, delimiter: str = ",") -> RoadProfile:
    """Load a road profile from a two-column CSV file: distance in m, height in m.

    The first line must be a header (e.g. ``distance_m,height_m``); it is skipped, and a first
    line that parses as numbers is rejected rather than silently dropped.

    Parameters
    ----------
    path : str or os.PathLike
        CSV file.
    delimiter : str, optional
        Column separator, ``","`` by default.

    Returns
    -------
    RoadProfile
        The loaded profile.

    Raises
    ------
    ValueError
        If the header is missing, a row does not have exactly two numbers, a value is not finite,
        or the distance is not strictly increasing. The message names ``path``; index ``i`` of
        ``x_m``/``z_m`` is on line ``i + 2`` of the file.
    """
    with open(path, encoding="utf-8") as handle:
        header = handle.readline()
    try:
        [float(cell) for cell in header.split(delimiter)]
    except ValueError:
        pass  # not numbers: a real header
    else:
        raise ValueError(
            f"path {os.fspath(path)!r}: first line {header.strip()!r} looks like data; "
            f"expected a header row such as {_CSV_HEADER!r}"
        )
    try:
        data = np.loadtxt(path, delimiter=delimiter, skiprows=1, ndmin=2, dtype=np.float64)
    except ValueError as error:
        raise ValueError(f"path {os.fspath(path)!r}: cannot parse: {error}") from error
    if data.shape[1] != 2:
        raise ValueError(
            f"path {os.fspath(path)!r}: expected 2 columns (distance_m, height_m), "
            f"got {data.shape[1]}"
        )
    try:
        return RoadProfile(data[:, 0], data[:, 1])
    except ValueError as error:
        raise ValueError(
            f"path {os.fspath(path)!r}: {error} (index i is on line i + 2 of the file)"
        ) from error


def concatenate(profiles: Sequence[RoadProfile]) -> RoadProfile:
    """Chain profiles end to end with continuous height.

    The first profile is kept as is. Each following profile is shifted along the road so that it
    starts where the previous one ended, and vertically so that its first height equals the
    previous last height; its (now duplicate) first sample is dropped.

    Parameters
    ----------
    profiles : Sequence[RoadProfile]
        One or more profiles, in driving order.

    Returns
    -------
    RoadProfile
        The combined profile, of length ``sum(p.length_m for p in profiles)``.

    Raises
    ------
    ValueError
        If ``profiles`` is empty.
    TypeError
        If an element is not a :class:`RoadProfile`.
    """
    if len(profiles) == 0:
        raise ValueError("profiles must contain at least one RoadProfile, got none")
    for i, profile in enumerate(profiles):
        if not isinstance(profile, RoadProfile):
            raise TypeError(f"profiles[{i}] must be a RoadProfile, got {type(profile).__name__}")
    xs = [profiles[0].x_m]
    zs = [profiles[0].z_m]
    for profile in profiles[1:]:
        end_x, end_z = xs[-1][-1], zs[-1][-1]
        xs.append(profile.x_m[1:] - profile.x_m[0] + end_x)
        zs.append(profile.z_m[1:] - profile.z_m[0] + end_z)
    return RoadProfile(np.concatenate(xs), np.concatenate(zs))
