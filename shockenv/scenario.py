"""``Scenario``: one road at one speed, the single scenario description of shockenv.

The environment's reset (``reset(options={"scenario": sc})``), the controller benchmark's
suites (``configs/benchmark/*.yaml``) and the evaluation roads of a training run
(``training.eval_scenarios``) all describe an episode with this frozen dataclass:

>>> from shockenv.scenario import Scenario
>>> Scenario(speed_mps=20.0, road_class="C", road_seed=1, name="iso_C_20mps_s1").kind
'iso8608'
>>> hump = Scenario(name="hump", kind="speed_hump", speed_mps=8.333, duration_s=2.5)
>>> round(hump.event_start_s, 3)  # behind a flat lead-in of 1 s
1.0

``kind`` says where the road comes from: ``iso8608`` (an ISO 8608 random road of
``road_class``, drawn from ``road_seed``, or from the env's generator when ``road_seed`` is
None), ``profile`` (the given ``profile``, a :class:`shockenv.road.RoadProfile`) or an event
behind a flat lead-in (``speed_hump``, ``pothole``, ``step``, ``swept_sine``, with their
parameters). Left unset, it is ``profile`` when a profile is given, else ``iso8608``. A
scenario of any kind may carry its road already built in ``profile`` (the benchmark builds each
road once and reuses it); the road is then that profile.

Units end every field name (SI). A field that does not belong to the kind, or a missing
required one, is a ``ValueError`` naming the scenario, the field and its value.

A scenario may also pin the car: ``car`` (a :class:`CarVariant`, factors on the env's
configured car and damper) makes the reset drive that car instead of the configured one or a
randomised draw (``EnvConfig.randomisation``), so a suite can hold fixed held-out cars:

>>> Scenario(speed_mps=20.0, road_class="C", road_seed=1, car=CarVariant(sprung_mass=1.3)).car.describe()
'sprung mass x1.3'
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from shockenv.road import RoadProfile

__all__ = ["CAR_BOUNDS", "CarVariant", "EVENT_KINDS", "KINDS", "SPLITS", "Scenario"]

#: benchmark splits: ``tuning`` (fit gains, train), ``validation`` (every choice: configs, seeds,
#: law structure), ``test`` (reported, never used for a choice); their roads share no seed
SPLITS = ("tuning", "validation", "test")
#: split names of earlier versions, refused with a pointer to the new ones
_OLD_SPLITS = {"heldout": "'validation' (for choices) or 'test' (for reporting)"}
#: deterministic events behind a flat lead-in
EVENT_KINDS = ("speed_hump", "pothole", "step", "swept_sine")
KINDS = ("iso8608", "profile", *EVENT_KINDS)

#: per kind: (required fields, optional fields); every other road field must be unset
_KIND_FIELDS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "iso8608": (("road_class",), ("road_seed",)),
    "profile": ((), ("road_class", "road_seed")),  # informational with a given road
    "speed_hump": ((), ("lead_in_m", "height_m", "length_m", "shape")),
    "pothole": (("depth_m", "length_m"), ("lead_in_m", "edge", "edge_length_m")),
    "step": (("height_m",), ("lead_in_m", "ramp_length_m", "edge")),
    "swept_sine": (("amplitude_m", "f_start_hz", "f_end_hz", "sweep_duration_s"),
                   ("lead_in_m", "sweep", "amplitude_mode")),
}
_ROAD_FIELDS = ("road_class", "road_seed", "lead_in_m", "height_m", "length_m", "shape", "depth_m", "edge",
                "edge_length_m", "ramp_length_m", "amplitude_m", "f_start_hz", "f_end_hz", "sweep_duration_s",
                "sweep", "amplitude_mode")
_NAME = re.compile(r"^[A-Za-z0-9_.\-]+$")
#: default flat lead-in before an event [s at the scenario speed]
_DEFAULT_LEAD_IN_S = 1.0


def _is_int(value: Any) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def _is_real(value: Any) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


#: bounds of each car factor (:class:`CarVariant`) and of each randomisation range
#: (``EnvConfig.randomisation``): relative factors on the configured car, except
#: ``entrained_air_fraction``, an absolute volume fraction (FluidParams allows [0, 0.5); the
#: thesis studies 0.05 and 0.10). Within them a factor must still make a valid car of the
#: configured one (``shockenv.envs.cars.car_config`` checks, naming the factor).
CAR_BOUNDS: dict[str, tuple[float, float]] = {
    "sprung_mass": (0.25, 4.0),
    "tyre_stiffness": (0.25, 4.0),
    "gas_charge": (0.1, 4.0),
    "valve_wear": (0.25, 4.0),
    "entrained_air_fraction": (0.0, 0.2),
}


@dataclass(frozen=True)
class CarVariant:
    """One car and damper relative to the env's configured ones (``shockenv.envs.cars``).

    Parameters
    ----------
    sprung_mass : float
        Factor on the sprung mass (a payload; the spring preload follows so the car rests at ride
        height, as ``shockenv.vehicle.quarter_car.pack`` sets it). Default 1.
    tyre_stiffness : float
        Factor on the tyre's vertical stiffness (inflation pressure). Default 1.
    gas_charge : float
        Factor on the gas charge pressure (a charge that has leaked: < 1). Default 1.
    valve_wear : float
        ``w``: both directions' blow-off pressures times ``w`` and bleed areas times ``1 / w``, at
        every valve command (the action drives the same actuator, the worn valve answers softer):
        ``w < 1`` a worn valve (relaxed shim preload, eroded bleed), ``w > 1`` one on the firm side
        of its tolerance. Default 1.
    entrained_air_fraction : float, optional
        Absolute volume fraction of air in the oil (a factor would leave the shipped dampers'
        zero at zero); None: the damper's own. Default None.

    Every value must lie in :data:`CAR_BOUNDS`; a ``ValueError`` names the field and value.
    """

    sprung_mass: float = 1.0
    tyre_stiffness: float = 1.0
    gas_charge: float = 1.0
    valve_wear: float = 1.0
    entrained_air_fraction: float | None = None

    def __post_init__(self) -> None:
        for name, (lo, hi) in CAR_BOUNDS.items():
            value = getattr(self, name)
            if value is None and name == "entrained_air_fraction":
                continue
            if not (_is_real(value) and math.isfinite(value) and lo <= value <= hi):
                raise ValueError(f"CarVariant.{name} = {value!r}: must be a number in [{lo:g}, {hi:g}]")
            object.__setattr__(self, name, float(value))

    @property
    def is_nominal(self) -> bool:
        """The configured car itself (every factor 1, the damper's own air)."""
        return self == CarVariant()

    def describe(self) -> str:
        """One line, e.g. ``sprung mass x1.3, valve wear x0.8``; ``configured car`` if nominal."""
        parts = [f"{name.replace('_', ' ')} x{getattr(self, name):.4g}"
                 for name in ("sprung_mass", "tyre_stiffness", "gas_charge", "valve_wear") if getattr(self, name) != 1.0]
        if self.entrained_air_fraction is not None:
            parts.append(f"air {100 * self.entrained_air_fraction:.4g} %")
        return ", ".join(parts) or "configured car"

    def to_mapping(self) -> dict[str, float]:
        """The fields that differ from the configured car."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if getattr(self, f.name) != f.default}


@dataclass(frozen=True)
class Scenario:
    """One episode's road at one speed (see the module docstring for the kinds).

    Parameters
    ----------
    speed_mps : float
        Driving speed, m/s (finite, > 0).
    road_class : str, optional
        ISO 8608 class ``A`` .. ``H`` (kind ``iso8608``).
    road_seed : int, optional
        Seed of the ISO 8608 road (>= 0); None: drawn from the env's generator (a random road).
    profile : shockenv.road.RoadProfile, optional
        The road itself (kind ``profile``, or any kind's road already built).
    name : str
        Letters, digits, ``_``, ``-`` and ``.``; required in suites and evaluation lists.
    kind : str, optional
        One of :data:`KINDS`; default ``profile`` if a profile is given, else ``iso8608``.
    split : {"tuning", "validation", "test"}, optional
        The benchmark split (required in a suite).
    duration_s : float, optional
        Episode length, s; None: the env's ``episode_duration_s`` (a suite uses 10 s).
    seed : int
        Seed of the env's reset (sensor noise, if configured); default 0.
    description : str
        One line for tables; default built by :meth:`describe`.
    car : CarVariant, optional
        The car of the episode, as factors on the env's configured car and damper; None: the
        configured car (or the env's randomised draw, ``EnvConfig.randomisation``).
    lead_in_m, height_m, length_m, shape, depth_m, edge, edge_length_m, ramp_length_m, amplitude_m, f_start_hz, f_end_hz, sweep_duration_s, sweep, amplitude_mode
        Event parameters: ``speed_hump`` (``height_m``, ``length_m``, ``shape``; defaults of
        :func:`shockenv.road.speed_hump`), ``pothole`` (``depth_m``, ``length_m``, ``edge``,
        ``edge_length_m``), ``step`` (``height_m``, ``ramp_length_m``, ``edge``),
        ``swept_sine`` (``amplitude_m``, ``f_start_hz``, ``f_end_hz``, ``sweep_duration_s``,
        ``sweep``, ``amplitude_mode``; laid out for ``speed_mps``). Every event sits behind a
        flat ``lead_in_m`` (default 1 s of driving), so the car starts at rest on a level road.
    """

    speed_mps: float
    road_class: str | None = None
    road_seed: int | None = None
    profile: RoadProfile | None = None
    name: str = ""
    kind: Literal["iso8608", "profile", "speed_hump", "pothole", "step", "swept_sine"] | None = None
    split: Literal["tuning", "validation", "test"] | None = None
    duration_s: float | None = None
    seed: int = 0
    description: str = ""
    lead_in_m: float | None = None
    height_m: float | None = None
    length_m: float | None = None
    shape: Literal["circular", "cosine"] | None = None
    depth_m: float | None = None
    edge: Literal["smooth", "sharp"] | None = None
    edge_length_m: float | None = None
    ramp_length_m: float | None = None
    amplitude_m: float | None = None
    f_start_hz: float | None = None
    f_end_hz: float | None = None
    sweep_duration_s: float | None = None
    sweep: Literal["log", "linear"] | None = None
    amplitude_mode: Literal["displacement", "velocity"] | None = None
    car: CarVariant | None = None

    def __post_init__(self) -> None:
        from shockenv.road import ISO8608_GD_N0

        label = f"scenario {self.name!r}" if self.name else "Scenario"

        def bad(name: str, what: str) -> None:
            raise ValueError(f"{label}: {name} = {getattr(self, name)!r}: {what}")

        if self.kind is None:
            object.__setattr__(self, "kind", "profile" if self.profile is not None else "iso8608")
        if not isinstance(self.name, str) or (self.name and not _NAME.match(self.name)):
            bad("name", "must be a string of letters, digits, '_', '-' or '.'")
        if self.kind not in _KIND_FIELDS:
            bad("kind", f"must be one of {KINDS}")
        if self.split in _OLD_SPLITS:
            bad("split", f"was split in three: use {_OLD_SPLITS[self.split]}")
        if self.split is not None and self.split not in SPLITS:
            bad("split", f"must be one of {SPLITS} or None")
        if not (_is_real(self.speed_mps) and math.isfinite(self.speed_mps) and self.speed_mps > 0):
            bad("speed_mps", "must be a finite number > 0")
        object.__setattr__(self, "speed_mps", float(self.speed_mps))
        if self.duration_s is not None:
            if not (_is_real(self.duration_s) and math.isfinite(self.duration_s) and self.duration_s > 0):
                bad("duration_s", "must be a finite number > 0 or None")
            object.__setattr__(self, "duration_s", float(self.duration_s))
        if not (_is_int(self.seed) and self.seed >= 0):
            bad("seed", "must be an integer >= 0")
        object.__setattr__(self, "seed", int(self.seed))
        if not isinstance(self.description, str):
            bad("description", "must be a string")
        if self.car is not None and not isinstance(self.car, CarVariant):
            bad("car", "must be a CarVariant or None")
        if self.profile is not None and not isinstance(self.profile, RoadProfile):
            raise TypeError(f"{label}: profile must be a shockenv.road.RoadProfile, got {type(self.profile).__name__}")
        if self.kind == "profile" and self.profile is None:
            bad("profile", "is required for kind 'profile'")
        required, optional = _KIND_FIELDS[self.kind]
        for name in _ROAD_FIELDS:
            value = getattr(self, name)
            if name in required and value is None:
                bad(name, f"is required for kind {self.kind!r}")
            if name not in required and name not in optional and value is not None:
                bad(name, f"does not apply to kind {self.kind!r} (its parameters: "
                          f"{', '.join(required + optional) or 'none'})")
        if self.road_class is not None and self.road_class not in ISO8608_GD_N0:
            bad("road_class", f"must be one of {tuple(ISO8608_GD_N0)}")
        if self.road_seed is not None:
            if not (_is_int(self.road_seed) and self.road_seed >= 0):
                bad("road_seed", "must be an integer >= 0 or None")
            object.__setattr__(self, "road_seed", int(self.road_seed))
        if self.lead_in_m is not None and not (_is_real(self.lead_in_m) and math.isfinite(self.lead_in_m)
                                               and self.lead_in_m >= 0):
            bad("lead_in_m", "must be a finite number >= 0")
        if self.kind in EVENT_KINDS:
            self._event()  # the event functions check their own parameters
            if self.duration_s is not None and self.event_end_s > self.duration_s + 1e-9:
                bad("duration_s", f"is too short: the event ends at {self.event_end_s:.3g} s (lead-in included)")

    # ---- what kind of road
    @property
    def is_fixed(self) -> bool:
        """Is the road fully determined by the scenario (not drawn from the env's generator)?"""
        return self.profile is not None or self.kind != "iso8608" or self.road_seed is not None

    def require(self, *, fixed: bool = False, split: bool = False, named: bool = False,
                duration: bool | None = None, where: str = "") -> Scenario:
        """Check what a use needs (a suite: fixed, split and named; a training evaluation: fixed,
        named, no duration); return the scenario. ``where`` prefixes the message."""
        prefix = f"{where}: " if where else ""
        label = f"scenario {self.name!r}" if self.name else "Scenario"
        if named and not self.name:
            raise ValueError(f"{prefix}{label}: name = '': a name is required here")
        if split and self.split is None:
            raise ValueError(f"{prefix}{label}: split = None: must be one of {SPLITS} here")
        if fixed and not self.is_fixed:
            raise ValueError(f"{prefix}{label}: road_seed = None: required here (a fixed, repeatable road)")
        if duration is True and self.duration_s is None:
            raise ValueError(f"{prefix}{label}: duration_s = None: required here")
        if duration is False and self.duration_s is not None:
            raise ValueError(f"{prefix}{label}: duration_s = {self.duration_s!r}: not used here (the episode is "
                             f"the env's episode_duration_s); leave it unset")
        return self

    # ---- geometry
    @property
    def lead_in(self) -> float:
        """Flat road before the event [m] (0 for an ISO road or a given profile)."""
        if self.kind not in EVENT_KINDS:
            return 0.0
        return self.speed_mps * _DEFAULT_LEAD_IN_S if self.lead_in_m is None else float(self.lead_in_m)

    @property
    def event_start_s(self) -> float:
        """Time the tyre reaches the event [s] (0 for an ISO road or a given profile)."""
        return self.lead_in / self.speed_mps

    @property
    def event_end_s(self) -> float:
        """Time the tyre leaves the event [s] (the duration for an ISO road or a given profile)."""
        if self.kind not in EVENT_KINDS:
            return math.inf if self.duration_s is None else self.duration_s
        return self.event_start_s + self._event().length_m / self.speed_mps

    def n_steps(self, control_rate_hz: float) -> int:
        """Control steps of the episode (needs ``duration_s``)."""
        if self.duration_s is None:
            raise ValueError(f"scenario {self.name!r}: duration_s = None: the number of steps is the env's")
        return int(round(self.duration_s * control_rate_hz))

    def _event(self):
        from shockenv import road

        k = self.kind
        opt = {n: getattr(self, n) for n in _KIND_FIELDS[k][1] if n != "lead_in_m" and getattr(self, n) is not None}
        if k == "speed_hump":
            return road.speed_hump(**{n: opt[n] for n in ("height_m", "length_m") if n in opt},
                                   **({"shape": opt["shape"]} if "shape" in opt else {}))
        if k == "pothole":
            return road.pothole(self.depth_m, self.length_m, **opt)
        if k == "step":
            return road.step(self.height_m, **opt)
        if k == "swept_sine":
            return road.swept_sine(self.amplitude_m, self.f_start_hz, self.f_end_hz, self.sweep_duration_s,
                                   self.speed_mps, **opt)
        raise ValueError(f"scenario {self.name!r}: kind {k!r} is not an event")

    def road_profile(self, *, n_min_cycles_per_m: float = 0.011, n_max_cycles_per_m: float = 10.0,
                     length_m: float | None = None) -> RoadProfile:
        """The scenario's road, a :class:`shockenv.road.RoadProfile` covering the episode.

        The given ``profile`` if there is one; an event behind its lead-in; or an ISO 8608 road
        drawn from ``numpy.random.default_rng(road_seed)`` on a 5 cm grid, the way the env draws
        its own roads, ``length_m`` long (default: the duration's distance plus 1 m).
        """
        from shockenv import road

        if self.profile is not None:
            return self.profile
        if self.kind == "iso8608":
            if self.road_seed is None:
                raise ValueError(f"scenario {self.name!r}: road_seed = None: a random road is drawn by the env")
            if length_m is None:
                if self.duration_s is None:
                    raise ValueError(f"scenario {self.name!r}: give duration_s or length_m for its ISO 8608 road")
                length_m = self.speed_mps * self.duration_s + 1.0
            return road.iso8608_road(np.random.default_rng(self.road_seed), self.road_class, length_m,
                                     n_min=n_min_cycles_per_m, n_max=n_max_cycles_per_m)
        lead = self.lead_in
        return road.sequence([self._event()], lead_in_m=lead) if lead > 0 else self._event()

    def with_profile(self, profile: RoadProfile) -> Scenario:
        """This scenario with its road built (``profile``), e.g. to reuse it over episodes."""
        return dataclasses.replace(self, profile=profile)

    @property
    def options(self) -> dict[str, Any]:
        """The env's ``reset(options=...)`` for this scenario's road and speed: ``road_profile``
        and ``speed_mps`` when the road is given or an event (built here), else ``road_class``,
        ``road_seed`` and ``speed_mps`` (the env builds the ISO 8608 road, with its own road
        events if configured), and ``car`` when the scenario pins one.
        ``reset(options={"scenario": sc})`` takes the scenario itself."""
        car = {} if self.car is None else {"car": self.car}
        if self.profile is not None or self.kind in EVENT_KINDS:
            return {"road_profile": self.road_profile(), "speed_mps": self.speed_mps, **car}
        return {"road_class": self.road_class, "road_seed": self.road_seed, "speed_mps": self.speed_mps, **car}

    def describe(self) -> str:
        """One line, e.g. ``ISO 8608 class C, 20 m/s (72 km/h), road seed 1, 10 s``."""
        if self.description:
            return self.description
        v = f"{self.speed_mps:g} m/s ({self.speed_mps * 3.6:.0f} km/h)"
        d = "" if self.duration_s is None else f", {self.duration_s:g} s"
        car = "" if self.car is None else f"; car: {self.car.describe()}"
        if self.kind == "iso8608":
            seed = "random road" if self.road_seed is None else f"road seed {self.road_seed}"
            return f"ISO 8608 class {self.road_class}, {v}, {seed}{d}{car}"
        return f"{self.kind.replace('_', ' ')}, {v}{d}{car}"

    def to_mapping(self) -> dict[str, Any]:
        """The fields that are set (not None, not the default), YAML-safe; a profile cannot be
        written and raises ``ValueError``."""
        if self.profile is not None and self.kind == "profile":
            raise ValueError(f"scenario {self.name!r}: a given road profile cannot be written as a mapping")
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            if f.name == "profile":
                continue
            value = getattr(self, f.name)
            if value is None or (f.name in ("seed", "description") and value == f.default) \
                    or (f.name == "name" and not value):
                continue
            out[f.name] = value.to_mapping() if f.name == "car" else value
        return out
