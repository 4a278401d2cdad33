"""Configuration of MonoShock-v0: typed, frozen dataclasses mapped strictly from YAML.

Every value is checked when the configuration is built, before any physics runs: a bad value
raises ``ValueError`` reading ``Class.field = value: must be ...``. Besides signs and types,
the bounds below keep every accepted configuration a finite, tractable run (values are
rejected, never clipped). NumPy scalars are accepted wherever a Python scalar is and stored as
the Python scalar. :func:`make_config` resolves the env's keyword arguments into an
``EnvConfig``, and :func:`check_reset_options` checks ``env.reset(options=...)`` the same way.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

from pathlib import Path

import numpy as np

from .. import _checks
from .._checks import fields_in_range, fields_non_negative, fields_positive, plain, plain_fields, require
from ..config import ConfigError, apply_overrides, from_mapping, load_config, load_yaml_file
from ..damper.params import DamperParams
from ..road.iso8608 import ISO8608_GD_N0
from ..solvers import DEFAULT_RTOL, MAX_FIXED_STEP_S
from ..solvers.fast import check_jacobian_reuse
from ..vehicle.params import VehicleParams
from ..vehicle.quarter_car import check_compatible


def _fail(owner: object, name: str, what: str) -> None:
    require(owner, name, False, what)


# --- bounds (documented physical or numerical limits; a value outside raises, none is clipped)
#: vehicle speed, m/s (360 km/h): above any road car
MAX_SPEED_MPS = 100.0
#: mean density of random road events, 1/km: one per 10 m, more than twice the longest event
#: (a 4.5 m speed hump) and ten times a dense street of speed humps
MAX_EVENTS_PER_KM = 100.0
#: expected random events per episode (events_per_km x top speed x duration); placing them
#: costs (events x road samples), so this bounds the work of one reset
MAX_EVENTS_PER_EPISODE = 2000.0
#: ISO 8608 band: the generated road grid is 0.05 m, Nyquist 10 cycles/m; a lower band edge below
#: 1e-3 cycles/m (1 km waves) would need an FFT grid of more than 2e5 lines per 10 s
MIN_N_CYCLES_PER_M = 1e-3
MAX_N_CYCLES_PER_M = 10.0
#: control rate, Hz, and physics step, s
CONTROL_RATE_RANGE_HZ = (1.0, 10_000.0)
PHYSICS_STEP_RANGE_S = (1e-5, 1e-3)
#: relative tolerance of the error-controlled solver; the default 1e-2 meets the accuracy bar of
#: issue 11 (scripts/bench_accuracy.py), looser ones are refused
SOLVER_RTOL_RANGE = (1e-6, 2e-2)
#: episode length, s (the road and sensor-noise arrays are held for the whole episode)
MAX_EPISODE_DURATION_S = 600.0
#: physics substeps per episode (two road samples of 8 bytes each: 160 MB per car)
MAX_PHYSICS_STEPS_PER_EPISODE = 10_000_000
#: reward weights and scales: rewards stay finite for any finite physics
MAX_REWARD_WEIGHT = 1e6
COMFORT_SCALE_RANGE_MPS2 = (1e-3, 1e3)
TRAVEL_SCALE_RANGE_M = (1e-4, 1.0)
#: sensor noise standard deviations
MAX_ACCEL_NOISE_MPS2 = 1e3
MAX_HEIGHT_NOISE_M = 1.0
MAX_PRESSURE_NOISE_PA = 1e8
#: valve command ranges and actuator
MAX_BLOW_OFF_PRESSURE_PA = 1e8
MAX_TIME_CONSTANT_S = 10.0
MAX_RATE_LIMIT_PER_S = 1e6
#: weight of one road class in the draw
MAX_CLASS_WEIGHT = 1e6


@dataclass(frozen=True)
class RoadConfig:
    """How each reset draws its road: ISO 8608 class and vehicle speed, and optionally
    discrete events (speed humps, potholes, steps; ``shockenv.road.scatter_events``) at a mean
    rate of ``events_per_km`` on top of the random road."""

    classes: tuple[str, ...] = ("A", "B", "C", "D")
    class_weights: tuple[float, ...] = (0.15, 0.35, 0.35, 0.15)
    speed_range_mps: tuple[float, float] = (10.0, 30.0)  # uniform
    n_min_cycles_per_m: float = 0.011  # ISO 8608 band
    n_max_cycles_per_m: float = 10.0  # tyre enveloping limit
    events_per_km: float = 0.0  # Poisson mean; 0: ISO 8608 roads only

    def __post_init__(self) -> None:
        plain_fields(self)
        if not _is_tuple(self.classes, str) or not self.classes or any(c not in ISO8608_GD_N0 for c in self.classes):
            _fail(self, "classes", f"a non-empty tuple of ISO 8608 classes {tuple(ISO8608_GD_N0)}")
        if not _is_tuple(self.class_weights, _REAL) or len(self.class_weights) != len(self.classes) or any(
                not (math.isfinite(w) and 0 <= w <= MAX_CLASS_WEIGHT) for w in self.class_weights) \
                or sum(self.class_weights) <= 0:
            _fail(self, "class_weights", f"one weight in [0, {MAX_CLASS_WEIGHT:g}] per class, not all zero")
        if not (_is_tuple(self.speed_range_mps, _REAL) and len(self.speed_range_mps) == 2
                and all(math.isfinite(v) for v in self.speed_range_mps)
                and 0 < self.speed_range_mps[0] <= self.speed_range_mps[1] <= MAX_SPEED_MPS):
            _fail(self, "speed_range_mps", f"(low, high) with 0 < low <= high <= {MAX_SPEED_MPS:g} m/s")
        fields_in_range(self, MIN_N_CYCLES_PER_M, MAX_N_CYCLES_PER_M, "n_min_cycles_per_m", "n_max_cycles_per_m",
                        unit="cycles/m")
        if self.n_max_cycles_per_m <= self.n_min_cycles_per_m:
            _fail(self, "n_max_cycles_per_m", "greater than n_min_cycles_per_m")
        fields_in_range(self, 0.0, MAX_EVENTS_PER_KM, "events_per_km", unit="per km")


@dataclass(frozen=True)
class ActionConfig:
    """How the action in [-1, 1] drives the valves (-1 soft, +1 firm), and the actuator.

    ``mode``: ``preload`` drives the blow-off pressure, ``bleed`` the bleed area, ``both``
    one of each per channel. ``channels``: ``shared`` (one command for rebound and
    compression, like a single proportional valve) or ``separate``. The blow-off pressure is
    interpolated linearly, the bleed area geometrically (the force scales with 1/area^2).

    ``ranges``: ``absolute`` uses ``blow_off_range_pa`` and ``bleed_area_range_m2`` for both
    directions (the thesis set's valving is symmetric); ``relative`` scales each direction's
    own blow-off pressure and bleed area by ``blow_off_scale_range`` and
    ``bleed_scale_range``, so an asymmetric damper keeps its rebound/compression asymmetry
    at every action; ``auto`` (default) is ``absolute`` for a damper whose rebound and
    compression valves are identical and ``relative`` otherwise
    (``EnvConfig.resolved_action_ranges``).
    """

    mode: Literal["preload", "bleed", "both"] = "both"
    channels: Literal["shared", "separate"] = "shared"
    blow_off_range_pa: tuple[float, float] = (0.02e6, 0.4e6)  # (soft, firm); nominal 0.2e6
    bleed_area_range_m2: tuple[float, float] = (3.0e-5, 3.0e-6)  # (soft, firm): ~5x and ~0.5x nominal
    ranges: Literal["auto", "absolute", "relative"] = "auto"
    blow_off_scale_range: tuple[float, float] = (0.1, 2.0)  # (soft, firm) x each direction's own P_bo
    bleed_scale_range: tuple[float, float] = (5.0, 0.5)  # (soft, firm) x each direction's own bleed area
    time_constant_firming_s: float = 0.010  # first-order lag, command rising
    time_constant_softening_s: float = 0.010  # command falling
    rate_limit_per_s: float = 200.0  # normalised command units (0..1) per second

    def __post_init__(self) -> None:
        plain_fields(self)
        if self.mode not in ("preload", "bleed", "both"):
            _fail(self, "mode", "'preload', 'bleed' or 'both'")
        if self.channels not in ("shared", "separate"):
            _fail(self, "channels", "'shared' or 'separate'")
        if not (_is_pair(self.blow_off_range_pa)
                and 0 <= self.blow_off_range_pa[0] < self.blow_off_range_pa[1] <= MAX_BLOW_OFF_PRESSURE_PA):
            _fail(self, "blow_off_range_pa", f"(soft, firm) with 0 <= soft < firm <= {MAX_BLOW_OFF_PRESSURE_PA:g} Pa")
        if not (_is_pair(self.bleed_area_range_m2) and self.bleed_area_range_m2[0] > self.bleed_area_range_m2[1] > 0):
            _fail(self, "bleed_area_range_m2", "(soft, firm) with soft > firm > 0 (the damper's piston area "
                  "bounds soft, see EnvConfig)")
        if self.ranges not in ("auto", "absolute", "relative"):
            _fail(self, "ranges", "'auto', 'absolute' or 'relative'")
        if not (_is_pair(self.blow_off_scale_range)
                and 0 <= self.blow_off_scale_range[0] < self.blow_off_scale_range[1]):
            _fail(self, "blow_off_scale_range", "(soft, firm) with 0 <= soft < firm")
        if not (_is_pair(self.bleed_scale_range) and self.bleed_scale_range[0] > self.bleed_scale_range[1] > 0):
            _fail(self, "bleed_scale_range", "(soft, firm) with soft > firm > 0")
        fields_in_range(self, 0.0, MAX_TIME_CONSTANT_S, "time_constant_firming_s", "time_constant_softening_s",
                        unit="s", low_open=True)
        fields_in_range(self, 0.0, MAX_RATE_LIMIT_PER_S, "rate_limit_per_s", unit="per s", low_open=True)

    @property
    def dims_per_channel(self) -> int:
        return 2 if self.mode == "both" else 1

    @property
    def n_channels(self) -> int:
        return 1 if self.channels == "shared" else 2

    @property
    def size(self) -> int:
        return self.dims_per_channel * self.n_channels

    @property
    def labels(self) -> tuple[str, ...]:
        kinds = {"preload": ("blow_off",), "bleed": ("bleed",), "both": ("blow_off", "bleed")}[self.mode]
        if self.channels == "shared":
            return kinds
        return tuple(f"{k}_{d}" for d in ("rebound", "compression") for k in kinds)


@dataclass(frozen=True)
class ObservationConfig:
    """What the agent sees. ``full``: chamber pressures and the car's states;
    ``sensors``: what production cars measure, with optional noise and delay.

    ``preview_distances_m`` adds the road height at each distance ahead of the tyre, relative to
    the road under it (a camera or lidar scanning the road), in either mode; each of those rows
    carries white noise of ``preview_noise_std_m`` (one independent draw per row and control
    step, from the env's ``np_random``; the sensor-noise fields above apply in ``sensors``
    mode only, the preview noise in both, since the preview is a sensor whatever the mode)."""

    mode: Literal["full", "sensors"] = "full"
    sensor_pressures: bool = False  # add rod/head pressure sensors in "sensors" mode
    # "sensors" mode: add the valves' actual positions (a CDC valve's spool or current feedback)
    sensor_valves: bool = False
    # "sensors" mode: add velocity estimates from what the agent sees (the classic laws' leaky
    # integrator of the accelerometers and filtered derivative of the ride height; observation.py)
    sensor_estimates: bool = False
    # "sensors" mode: add the car's speed (its speedometer; every controller may read it)
    sensor_speed: bool = False
    # "sensors" mode: add the states of the ISO 2631-1 Wk weighting filter run on the body
    # accelerometer row the agent sees (the comfort metric's own filter; observation.py)
    sensor_wk: bool = False
    # "sensors" mode: add the previous control step's observation (every row before these): the
    # trend of each signal, which a policy without memory cannot otherwise see
    sensor_previous: bool = False
    accel_noise_std_mps2: float = 0.0
    height_noise_std_m: float = 0.0
    pressure_noise_std_pa: float = 0.0
    delay_steps: int = 0  # sensor delay in control steps ("sensors" mode)
    preview_distances_m: tuple[float, ...] = ()  # road heights ahead of the tyre
    preview_noise_std_m: float = 0.0  # white noise on each preview row (see the docstring)

    def __post_init__(self) -> None:
        plain_fields(self)
        if self.mode not in ("full", "sensors"):
            _fail(self, "mode", "'full' or 'sensors'")
        for name in ("sensor_pressures", "sensor_valves", "sensor_estimates", "sensor_speed", "sensor_wk",
                     "sensor_previous"):
            if not isinstance(getattr(self, name), bool):
                _fail(self, name, "true or false")
            if getattr(self, name) and self.mode != "sensors":
                _fail(self, name, "false unless mode = 'sensors' (the full mode holds the true states)")
        fields_in_range(self, 0.0, MAX_ACCEL_NOISE_MPS2, "accel_noise_std_mps2", unit="m/s^2")
        fields_in_range(self, 0.0, MAX_HEIGHT_NOISE_M, "height_noise_std_m", "preview_noise_std_m", unit="m")
        fields_in_range(self, 0.0, MAX_PRESSURE_NOISE_PA, "pressure_noise_std_pa", unit="Pa")
        if not (isinstance(self.delay_steps, int) and not isinstance(self.delay_steps, bool)
                and 0 <= self.delay_steps <= 100):
            _fail(self, "delay_steps", "an integer in [0, 100]")
        if not _is_tuple(self.preview_distances_m, _REAL) or any(
                not (math.isfinite(d) and 0 <= d <= 50) for d in self.preview_distances_m):
            _fail(self, "preview_distances_m", "distances in [0, 50] m")


@dataclass(frozen=True)
class RewardConfig:
    """Reward = -(sum of weighted terms); each term is returned in ``info["reward_<term>"]``.

    ``comfort``: mean squared sprung acceleration over the control step (ISO 2631-1 Wk
    weighted if ``comfort_weighting = "wk"``) over ``comfort_scale_mps2^2``; ``road_holding``:
    mean squared dynamic tyre load over static; ``travel``: mean squared bump-stop
    compression over ``travel_scale_m^2``; ``action_rate``: squared change of the action.

    ``normalise_by`` puts every road on the same footing, as a benchmark of per-road ratios does
    (otherwise a class D road at 30 m/s counts ~200 times a class A road at 10 m/s):

    - ``road_intensity``: comfort and road holding divided by the road's Gd(n0) v relative to
      class C at 20 m/s; for ISO 8608 roads (waviness 2, white road velocity) both mean squares of
      a linear quarter car scale with it. Roads given as a profile keep factor 1.
    - ``passive``: comfort and road holding divided by their episode means for the passive
      damper (the damper's own valve setting) on the same road, simulated at reset (the cost of
      one more episode of physics per reset). The terms are then ratios to passive, as in the
      benchmark, whatever the road (events included); ``comfort_scale_mps2`` drops out. Means
      are floored at (1e-3 m/s^2)^2 and 1e-6 so that a flat road cannot divide by zero.

    ``relative_to_passive``: the comfort and road-holding terms of each step become the
    difference to those of the passive damper at the same step on the same road (simulated at
    reset, as for ``normalise_by = passive``), after the same gain. The subtracted series is
    fixed by the road alone, not by the actions, so the best policy is unchanged; what goes is
    the road's own share of the return's variance (a control variate): a pothole the policy
    cannot see coming costs the passive car nearly as much, and cancels.
    """

    comfort: float = 1.0
    road_holding: float = 0.5
    travel: float = 1.0
    action_rate: float = 0.01
    comfort_weighting: Literal["wk", "none"] = "wk"
    comfort_scale_mps2: float = 1.0
    travel_scale_m: float = 0.01
    normalise_by: Literal["none", "road_intensity", "passive"] = "none"
    relative_to_passive: bool = False

    def __post_init__(self) -> None:
        plain_fields(self)
        fields_in_range(self, 0.0, MAX_REWARD_WEIGHT, "comfort", "road_holding", "travel", "action_rate")
        if not isinstance(self.relative_to_passive, bool):
            _fail(self, "relative_to_passive", "true or false")
        if self.normalise_by not in ("none", "road_intensity", "passive"):
            _fail(self, "normalise_by", "'none', 'road_intensity' or 'passive'")
        if self.comfort_weighting not in ("wk", "none"):
            _fail(self, "comfort_weighting", "'wk' or 'none'")
        fields_in_range(self, *COMFORT_SCALE_RANGE_MPS2, "comfort_scale_mps2", unit="m/s^2")
        fields_in_range(self, *TRAVEL_SCALE_RANGE_M, "travel_scale_m", unit="m")

    @property
    def weights(self) -> dict[str, float]:
        return {"comfort": self.comfort, "road_holding": self.road_holding, "travel": self.travel,
                "action_rate": self.action_rate}


@dataclass(frozen=True)
class RandomisationConfig:
    """Domain randomisation: each reset draws its car and damper around the configured ones.

    Each field is a ``(low, high)`` range, or None (default: that quantity stays as configured,
    nothing is drawn; all None is MonoShock-v0 itself). The four relative ones are factors on the
    configured car, as :class:`shockenv.scenario.CarVariant` applies them:

    - ``sprung_mass``: uniform factor on the sprung mass (a payload; the spring preload follows,
      so every car rests at ride height with the damper at mid-stroke);
    - ``tyre_stiffness``: uniform factor on the tyre's vertical stiffness (inflation pressure);
    - ``gas_charge``: uniform factor on the gas charge pressure (a leaking charge below 1);
    - ``valve_wear``: log-uniform factor ``w`` (a wear ratio: 0.8 and 1.25 are equally far from
      new): both directions' blow-off pressures times ``w``, bleed areas times ``1 / w``, at every
      valve command, so the command map's soft and firm ends scale with the valve whether the
      action ranges are absolute or relative (``shockenv.envs.cars``);

    and ``entrained_air_fraction`` is an absolute uniform range of the oil's air fraction (the
    shipped dampers carry none, which no factor would change).

    Every range must lie inside :data:`shockenv.scenario.CAR_BOUNDS`; with the configured car,
    ``EnvConfig`` also builds the cars at every corner of the ranges and refuses ranges whose
    corner makes an invalid car (each check involves one quantity at a time, monotonically, so the
    corners bound the whole box: no draw can make an invalid car). The draw uses the env's
    ``np_random`` after the road and the sensor noise (five uniforms per reset, one per field,
    whichever are set), so switching randomisation on leaves each seed's roads and noise as
    they were. A scenario that pins a car (``Scenario.car``, or ``reset(options={"car": ...})``)
    draws nothing.
    """

    sprung_mass: tuple[float, float] | None = None
    tyre_stiffness: tuple[float, float] | None = None
    gas_charge: tuple[float, float] | None = None
    valve_wear: tuple[float, float] | None = None
    entrained_air_fraction: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        from ..scenario import CAR_BOUNDS

        plain_fields(self)
        for name, (lo, hi) in CAR_BOUNDS.items():
            value = getattr(self, name)
            if value is None:
                continue
            if not (_is_pair(value) and lo <= value[0] <= value[1] <= hi):
                what = "an absolute fraction" if name == "entrained_air_fraction" else "a factor on the configured car"
                _fail(self, name, f"None or (low, high) with {lo:g} <= low <= high <= {hi:g} ({what})")

    @property
    def enabled(self) -> bool:
        """Is anything drawn at reset?"""
        return any(getattr(self, f) is not None for f in RANDOMISED)


#: the fields of RandomisationConfig (and of CarVariant), in the order of the draw
RANDOMISED = ("sprung_mass", "tyre_stiffness", "gas_charge", "valve_wear", "entrained_air_fraction")


@dataclass(frozen=True)
class EnvConfig:
    """Everything that defines a MonoShock-v0 environment."""

    fidelity: Literal["full", "reduced"] = "full"
    vehicle: VehicleParams = field(default_factory=VehicleParams)
    damper: DamperParams = field(default_factory=DamperParams)
    road: RoadConfig = field(default_factory=RoadConfig)
    action: ActionConfig = field(default_factory=ActionConfig)
    observation: ObservationConfig = field(default_factory=ObservationConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    randomisation: RandomisationConfig = field(default_factory=RandomisationConfig)
    control_rate_hz: float = 200.0
    physics_step_s: float = 2.5e-4
    solver_mode: Literal["adaptive", "fixed"] = "adaptive"
    solver_rtol: float = DEFAULT_RTOL
    #: how many error-controlled steps may reuse one factorised iteration matrix (its Jacobian
    #: taken at an earlier step of the same size, on the same side of every valve switch; cars
    #: with entrained air take a fresh one every step): 0, a fresh Jacobian every step, as every
    #: shipped result was computed; 16 ran the env step 1.16x faster within the same accuracy
    #: bars (README, "Solvers")
    solver_jacobian_reuse: int = 0
    episode_duration_s: float = 10.0

    def __post_init__(self) -> None:
        plain_fields(self)
        if self.fidelity not in ("full", "reduced"):
            _fail(self, "fidelity", "'full' or 'reduced'")
        for name, cls in (("vehicle", VehicleParams), ("damper", DamperParams), ("road", RoadConfig),
                          ("action", ActionConfig), ("observation", ObservationConfig), ("reward", RewardConfig),
                          ("randomisation", RandomisationConfig)):
            if not isinstance(getattr(self, name), cls):
                _fail(self, name, f"a {cls.__name__}")
        fields_in_range(self, *CONTROL_RATE_RANGE_HZ, "control_rate_hz", unit="Hz")
        fields_positive(self, "physics_step_s", "episode_duration_s")
        if self.physics_step_s > PHYSICS_STEP_RANGE_S[1]:
            _fail(self, "physics_step_s", "at most 1e-3 s (the damper's accuracy is validated up to 4e-4 s)")
        if self.physics_step_s < PHYSICS_STEP_RANGE_S[0]:
            _fail(self, "physics_step_s", f"at least {PHYSICS_STEP_RANGE_S[0]:g} s")
        # the ROS2 stepping (issue 11): error-controlled within each physics step, or one fixed
        # step per physics step, refused above the largest step measured to stay accurate
        if self.solver_mode not in ("adaptive", "fixed"):
            _fail(self, "solver_mode", "'adaptive' or 'fixed'")
        fields_in_range(self, *SOLVER_RTOL_RANGE, "solver_rtol")
        reuse = check_jacobian_reuse(self.solver_jacobian_reuse, "EnvConfig.solver_jacobian_reuse")
        if self.solver_mode == "fixed" and reuse:
            _fail(self, "solver_jacobian_reuse", "0 with solver_mode 'fixed' (a reused Jacobian needs the error "
                  "control that rejects a step it spoils)")
        if self.solver_mode == "fixed" and self.physics_step_s > MAX_FIXED_STEP_S[self.fidelity] * (1 + 1e-9):
            _fail(self, "physics_step_s", f"at most {MAX_FIXED_STEP_S[self.fidelity]:g} s with solver_mode 'fixed' "
                  f"and the {self.fidelity} fidelity (larger fixed steps leave the 2 % accuracy bar; "
                  f"solver_mode 'adaptive' takes any physics_step_s up to {PHYSICS_STEP_RANGE_S[1]:g} s)")
        ratio = 1.0 / (self.control_rate_hz * self.physics_step_s)
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise ValueError(f"EnvConfig.physics_step_s = {self.physics_step_s!r} must divide the control period "
                             f"1/control_rate_hz = {1.0 / self.control_rate_hz!r} s into whole substeps")
        # an episode is a whole number of control steps: the duration is rounded to the nearest
        # step (max_episode_steps), and must hold at least one
        if self.episode_duration_s * self.control_rate_hz < 1.0 - 1e-9:
            _fail(self, "episode_duration_s", f"at least one control period 1/control_rate_hz = "
                  f"{1.0 / self.control_rate_hz:g} s")
        if self.episode_duration_s > MAX_EPISODE_DURATION_S:
            _fail(self, "episode_duration_s", f"at most {MAX_EPISODE_DURATION_S:g} s")
        if self.max_episode_steps * self.substeps > MAX_PHYSICS_STEPS_PER_EPISODE:
            _fail(self, "episode_duration_s", f"at most {MAX_PHYSICS_STEPS_PER_EPISODE:.0e} physics steps "
                  f"(episode_duration_s / physics_step_s = {self.max_episode_steps * self.substeps})")
        events = expected_events(self.road, self.road.speed_range_mps[1], self.episode_duration_s)
        if events > MAX_EVENTS_PER_EPISODE:
            raise ValueError(f"EnvConfig.road.events_per_km = {self.road.events_per_km!r}: expects {events:.0f} "
                             f"events per episode at {self.road.speed_range_mps[1]:g} m/s over "
                             f"{self.episode_duration_s:g} s; must be at most {MAX_EVENTS_PER_EPISODE:g}")
        self._check_vehicle_and_damper()
        if self.randomisation.enabled:
            from .cars import check_ranges  # builds cars: the physics-side module

            check_ranges(self)

    def _check_vehicle_and_damper(self) -> None:
        """Cross-checks of the car, the damper and the valve ranges."""
        v, d = self.vehicle, self.damper
        check_compatible(v, d, prefix="EnvConfig.")
        a = self.action
        if self.resolved_action_ranges == "absolute":
            soft = a.bleed_area_range_m2[0]
            if soft >= d.rod_side_area_m2:
                raise ValueError(f"EnvConfig.action.bleed_area_range_m2 = {a.bleed_area_range_m2!r}: the soft "
                                 f"bleed area must be smaller than the piston's annulus {d.rod_side_area_m2:.4g} m^2")
        else:  # relative: each direction's own valve, scaled
            for direction in ("rebound", "compression"):
                valve = getattr(d, f"{direction}_valve")
                if valve.blow_off_pressure_pa * a.blow_off_scale_range[1] > MAX_BLOW_OFF_PRESSURE_PA:
                    raise ValueError(f"EnvConfig.action.blow_off_scale_range = {a.blow_off_scale_range!r}: the firm "
                                     f"{direction} blow-off pressure must be at most {MAX_BLOW_OFF_PRESSURE_PA:g} Pa")
                if valve.blow_off_pressure_pa <= 0:
                    raise ValueError(f"EnvConfig.action.ranges = {a.ranges!r} (relative): the damper's "
                                     f"{direction}_valve has no "
                                     f"blow-off pressure to scale (blow_off_pressure_pa = 0)")
                if valve.bleed_area_m2 <= 0:
                    raise ValueError(f"EnvConfig.action.ranges = {a.ranges!r} (relative): the damper's "
                                     f"{direction}_valve has no "
                                     f"bleed area to scale (bleed_slot_count x bleed_slot_area_m2 = 0)")
                if valve.bleed_area_m2 * a.bleed_scale_range[0] >= d.rod_side_area_m2:
                    raise ValueError(f"EnvConfig.action.bleed_scale_range = {a.bleed_scale_range!r}: the soft "
                                     f"{direction} bleed area ({valve.bleed_area_m2 * a.bleed_scale_range[0]:.4g} m^2) "
                                     f"must be smaller than the piston's annulus {d.rod_side_area_m2:.4g} m^2")
        hop_per_step = v.wheel_hop_frequency_hz * self.physics_step_s
        if hop_per_step > 0.1:
            raise ValueError(f"EnvConfig.physics_step_s = {self.physics_step_s!r}: must resolve the wheel-hop mode "
                             f"({v.wheel_hop_frequency_hz:.4g} Hz) with at least 10 steps per period")

    @property
    def resolved_action_ranges(self) -> Literal["absolute", "relative"]:
        """``action.ranges`` with ``auto`` resolved: absolute for identical rebound and compression
        valves (the thesis set), relative to each direction's own valve otherwise."""
        if self.action.ranges != "auto":
            return self.action.ranges
        return "absolute" if self.damper.rebound_valve == self.damper.compression_valve else "relative"

    @property
    def substeps(self) -> int:
        return int(round(1.0 / (self.control_rate_hz * self.physics_step_s)))

    @property
    def max_episode_steps(self) -> int:
        """Control steps per episode: ``episode_duration_s * control_rate_hz`` rounded to the nearest."""
        return int(round(self.episode_duration_s * self.control_rate_hz))


_REAL = (int, float)


def _is_tuple(value: Any, kind: type | tuple[type, ...]) -> bool:
    """``value`` is a tuple of ``kind`` (bools excluded from numbers)."""
    return isinstance(value, tuple) and all(
        isinstance(v, kind) and not (isinstance(v, bool) and kind is _REAL) for v in value)


def _is_pair(value: Any) -> bool:
    """``value`` is a pair of finite real numbers."""
    return _is_tuple(value, _REAL) and len(value) == 2 and all(math.isfinite(v) for v in value)


def expected_events(road: RoadConfig, speed_mps: float, duration_s: float) -> float:
    """Mean number of random road events of an episode of ``duration_s`` at ``speed_mps``."""
    return road.events_per_km * speed_mps * duration_s / 1000.0


# --------------------------------------------------------------------------- reset options
#: keys of ``env.reset(options=...)``; ``scenario`` excludes the others
RESET_OPTION_KEYS = ("road_class", "road_profile", "road_seed", "speed_mps", "car", "scenario")


def check_car_option(key: str, value: Any):
    """A reset's car (``options['car']`` or a scenario's ``car``): a ``CarVariant``, a mapping of
    its fields, or None (the configured car or the randomised draw)."""
    from ..scenario import CarVariant

    if value is None or isinstance(value, CarVariant):
        return value
    if isinstance(value, Mapping):
        try:
            return from_mapping(CarVariant, value, path=key)
        except (ValueError, TypeError) as err:
            raise ValueError(f"{key} = {dict(value)!r}: {err}") from None
    raise TypeError(f"{key} must be a shockenv.scenario.CarVariant, a mapping of its factors or None, "
                    f"got {type(value).__name__}")


def _option_speed(road: RoadConfig, duration_s: float, key: str, value: Any) -> float:
    speed = _checks.positive(key, value)
    if speed > MAX_SPEED_MPS:
        raise ValueError(f"{key} = {value!r}: must be at most {MAX_SPEED_MPS:g} m/s")
    events = expected_events(road, speed, duration_s)
    if events > MAX_EVENTS_PER_EPISODE:
        raise ValueError(f"{key} = {value!r}: with road.events_per_km = {road.events_per_km:g} an episode "
                         f"expects {events:.0f} road events, more than {MAX_EVENTS_PER_EPISODE:g}")
    return speed


def _option_class(key: str, value: Any) -> str | None:
    if value is None:
        return None
    if not isinstance(value, str) or value not in ISO8608_GD_N0:
        raise ValueError(f"{key} = {value!r}: must be one of the ISO 8608 classes {tuple(ISO8608_GD_N0)} or None")
    return str(value)


def _option_seed(key: str, value: Any) -> int | None:
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"{key} = {value!r}: must be an integer >= 0 or None")
    return int(value)


def check_reset_options(options: Mapping[str, Any] | None, config: EnvConfig) -> dict[str, Any]:
    """``env.reset(options=...)`` checked before any work, as a new dict with Python scalars.

    Keys: ``road_class`` (an ISO 8608 class), ``speed_mps`` (in (0, 100] m/s), ``road_seed``
    (an integer >= 0), ``road_profile`` (a ``RoadProfile``), ``car`` (a
    ``shockenv.scenario.CarVariant`` or a mapping of its factors: the episode's car), each
    optional (``None``: drawn), or ``scenario`` alone, whose speed, class, seed and car are
    checked the same way (whether a car fits the configured one is checked when the reset builds
    it, ``shockenv.envs.cars``). NumPy scalars are
    accepted. A speed is also checked against ``road.events_per_km`` (the events one episode
    expects, see :data:`MAX_EVENTS_PER_EPISODE`).

    Raises
    ------
    TypeError
        If ``options`` is not a mapping, a key is not a string, or ``road_profile`` is not a
        ``RoadProfile``.
    ValueError
        On an unknown key or a bad value, naming ``options['key']`` and the value.
    """
    from ..road import RoadProfile

    road, episode_duration_s = config.road, config.episode_duration_s
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise TypeError(f"reset options = {options!r}: must be a dict or None")
    opts = dict(options)
    unknown = [k for k in opts if k not in RESET_OPTION_KEYS]
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown!r}; allowed: {sorted(RESET_OPTION_KEYS)}")
    if "scenario" in opts:
        if len(opts) > 1:
            raise ValueError(f"reset options {sorted(k for k in opts if k != 'scenario')}: not allowed besides "
                             "'scenario' (it fixes the whole road)")
        sc = opts["scenario"]
        changes: dict[str, Any] = {"speed_mps": _option_speed(road, episode_duration_s, "options['scenario'].speed_mps",
                                                              getattr(sc, "speed_mps", None))}
        if hasattr(sc, "road_class") and not isinstance(getattr(sc, "road_class"), (int, float)):
            changes["road_class"] = _option_class("options['scenario'].road_class", sc.road_class)
        if hasattr(sc, "road_seed"):
            changes["road_seed"] = _option_seed("options['scenario'].road_seed", sc.road_seed)
        if getattr(sc, "car", None) is not None:
            check_car_option("options['scenario'].car", sc.car)
        profile = getattr(sc, "profile", None)
        if profile is not None and not isinstance(profile, RoadProfile):
            raise TypeError(f"options['scenario'].profile must be a RoadProfile, got {type(profile).__name__}")
        if profile is None and getattr(sc, "road_class", None) is None and getattr(sc, "kind", "iso8608") in (
                "iso8608", "profile"):
            raise ValueError(f"options['scenario'] = {sc!r}: needs a road_class or a profile")
        try:
            opts["scenario"] = replace(sc, **{k: v for k, v in changes.items() if getattr(sc, k) != v
                                              or type(getattr(sc, k)) is not type(v)})
        except TypeError:  # not a dataclass: the caller's type check names it
            pass
        return opts
    if "speed_mps" in opts and opts["speed_mps"] is not None:
        opts["speed_mps"] = _option_speed(road, episode_duration_s, "options['speed_mps']",
                                          opts["speed_mps"])
    if "road_class" in opts:
        opts["road_class"] = _option_class("options['road_class']", opts["road_class"])
    if "road_seed" in opts:
        opts["road_seed"] = _option_seed("options['road_seed']", opts["road_seed"])
    if "car" in opts:
        opts["car"] = check_car_option("options['car']", opts["car"])
    profile = opts.get("road_profile")
    if profile is not None and not isinstance(profile, RoadProfile):
        raise TypeError(f"options['road_profile'] must be a RoadProfile, got {type(profile).__name__}")
    return opts


# --------------------------------------------------------------------------- keyword arguments
def _named_params(cls: type, value: Any, folder: str, arg: str):
    """A parameter set given as an instance, a mapping, a YAML path or a shipped name (shockenv.configs)."""
    from ..resources import config_file

    if value is None or isinstance(value, cls):
        return value
    if isinstance(value, Mapping):
        return from_mapping(cls, value, path=arg)
    if isinstance(value, (str, Path)):
        path = Path(value)
        if not path.suffix:
            try:
                path = config_file(folder, str(value))
            except FileNotFoundError as err:
                raise ValueError(f"{arg} = {value!r}: {err}") from None
        if not path.is_file():
            raise ValueError(f"{arg} = {value!r}: no such parameter file")
        return load_config(cls, path)
    raise TypeError(f"{arg} must be a {cls.__name__}, a mapping, a YAML path or a name, got {type(value).__name__}")


def _config_file(path: Path) -> EnvConfig:
    """An env YAML; its ``vehicle`` and ``damper`` may name parameter files instead of inlining them."""
    data = load_yaml_file(path)
    try:
        for key, cls, folder in (("vehicle", VehicleParams, "vehicle"), ("damper", DamperParams, "damper")):
            if isinstance(data.get(key), str):
                ref = Path(data[key])
                ref = ref if ref.is_absolute() or ref.suffix == "" else (path.parent / ref)
                data[key] = _named_params(cls, str(ref) if ref.suffix else data[key], folder, key)
        params = {k: data.pop(k) for k in ("vehicle", "damper")
                  if isinstance(data.get(k), (VehicleParams, DamperParams))}
        cfg = from_mapping(EnvConfig, data, path="")
        return replace(cfg, **params) if params else cfg
    except (ValueError, TypeError) as exc:
        msg = str(exc)
        raise ConfigError(msg if msg.startswith(str(path)) else f"{path}: {msg}") from None


def _speed_range(value: Any) -> tuple[float, float]:
    """``speed_mps``: one speed or a ``(low, high)`` pair."""
    if isinstance(value, (str, bytes, Mapping)):
        raise TypeError(f"expected a speed in m/s or a (low, high) pair, got {type(value).__name__}")
    if isinstance(value, Sequence) or isinstance(value, np.ndarray) and value.ndim == 1:
        if len(value) != 2:
            raise ValueError(f"expected a speed in m/s or a (low, high) pair, got {len(value)} values")
        return (_checks.positive("low", value[0]), _checks.positive("high", value[1]))
    speed = _checks.positive("speed_mps", value)
    return (speed, speed)


def _road_classes(value: Any) -> tuple[str, ...]:
    """``road_classes``: one class letter or a sequence of them."""
    if isinstance(value, str):
        return (value,)
    if not isinstance(value, (Sequence, np.ndarray)) or isinstance(value, bytes):
        raise TypeError(f"expected a list of ISO 8608 class letters, got {type(value).__name__}")
    return tuple(plain(c) for c in value)


def make_config(config: EnvConfig | str | Path | Mapping | None = None, *, fidelity: str | None = None,
                vehicle: Any = None, damper: Any = None, road: RoadConfig | Mapping | None = None,
                road_classes: Sequence[str] | None = None, speed_mps: float | tuple[float, float] | None = None,
                action_mode: str | None = None, action_channels: str | None = None, obs_mode: str | None = None,
                control_rate_hz: float | None = None, physics_step_s: float | None = None,
                episode_duration_s: float | None = None, reward_weights: Mapping[str, float] | None = None,
                randomisation: RandomisationConfig | Mapping | None = None,
                overrides: Sequence[str] | Mapping[str, Any] | None = None) -> EnvConfig:
    """Resolve the environment's keyword arguments into one validated ``EnvConfig``.

    ``config`` (an ``EnvConfig``, a mapping or a YAML path) is the start; each other argument
    changes it, and ``overrides`` (dotted ``key=value`` strings or a mapping,
    :func:`shockenv.config.apply_overrides`) apply last. Every value is checked before any
    physics runs: a rejected value raises ``ValueError`` or ``TypeError`` (``ConfigError`` for
    files and overrides) whose message starts with the argument's name and value.
    ``randomisation`` (a ``RandomisationConfig`` or a mapping of its ranges, e.g.
    ``{"sprung_mass": (0.7, 1.3)}``) replaces the whole section; ``overrides`` such as
    ``randomisation.valve_wear=[0.8,1.25]`` change one range.
    """
    if config is None:
        cfg = EnvConfig()
    elif isinstance(config, EnvConfig):
        cfg = config
    elif isinstance(config, Mapping):
        cfg = from_mapping(EnvConfig, config)
    elif isinstance(config, (str, Path)):
        cfg = _config_file(Path(config))
    else:
        raise TypeError(f"config must be an EnvConfig, a mapping or a YAML path, got {type(config).__name__}")

    def named(arg: str, value: Any, change):
        """Apply one keyword argument; a rejected value names the argument the user gave."""
        try:
            return change()
        except (ValueError, TypeError) as err:
            raise type(err)(f"{arg} = {value!r}: {err}") from err

    scalars = {"fidelity": fidelity, "control_rate_hz": control_rate_hz, "physics_step_s": physics_step_s,
               "episode_duration_s": episode_duration_s}
    for name, value in scalars.items():
        if value is not None:
            cfg = named(name, value, lambda: replace(cfg, **{name: value}))
    if vehicle is not None:
        cfg = named("vehicle", vehicle, lambda: replace(
            cfg, vehicle=_named_params(VehicleParams, vehicle, "vehicle", "vehicle")))
    if damper is not None:
        cfg = named("damper", damper, lambda: replace(
            cfg, damper=_named_params(DamperParams, damper, "damper", "damper")))
    if road is not None:
        cfg = named("road", road, lambda: replace(
            cfg, road=road if isinstance(road, RoadConfig) else from_mapping(RoadConfig, road, path="road")))
    if road_classes is not None:
        def classes():
            names = _road_classes(road_classes)
            return replace(cfg, road=replace(cfg.road, classes=names, class_weights=(1.0,) * len(names)))
        cfg = named("road_classes", road_classes, classes)
    if speed_mps is not None:
        cfg = named("speed_mps", speed_mps, lambda: replace(cfg, road=replace(cfg.road,
                                                                                speed_range_mps=_speed_range(speed_mps))))
    if randomisation is not None:
        cfg = named("randomisation", randomisation, lambda: replace(
            cfg, randomisation=randomisation if isinstance(randomisation, RandomisationConfig)
            else from_mapping(RandomisationConfig, randomisation, path="randomisation")))
    if action_mode is not None:
        cfg = named("action_mode", action_mode, lambda: replace(cfg, action=replace(cfg.action, mode=action_mode)))
    if action_channels is not None:
        cfg = named("action_channels", action_channels,
                    lambda: replace(cfg, action=replace(cfg.action, channels=action_channels)))
    if obs_mode is not None:
        cfg = named("obs_mode", obs_mode, lambda: replace(cfg, observation=replace(cfg.observation, mode=obs_mode)))
    if reward_weights is not None:
        def weights():
            if not isinstance(reward_weights, Mapping):
                raise TypeError(f"expected a mapping term -> weight, got {type(reward_weights).__name__}")
            known = set(RewardConfig().weights)
            unknown = [k for k in reward_weights if k not in known]
            if unknown:
                raise ValueError(f"unknown term(s) {sorted(map(str, unknown))}; known: {sorted(known)}")
            values = {k: _checks.finite(f"reward_weights[{k!r}]", v) for k, v in reward_weights.items()}
            return replace(cfg, reward=replace(cfg.reward, **values))
        cfg = named("reward_weights", reward_weights, weights)
    if overrides:
        cfg = apply_overrides(cfg, overrides)
    elif overrides is not None and not isinstance(overrides, (Sequence, Mapping)):
        raise TypeError(f"overrides = {overrides!r}: expected a list of 'dotted.key=value' strings or a mapping")
    return cfg
