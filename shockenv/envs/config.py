"""Configuration of MonoShock-v0: typed, frozen dataclasses mapped strictly from YAML."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from .._checks import fields_non_negative, fields_positive, require
from ..damper.params import DamperParams
from ..road.iso8608 import ISO8608_GD_N0
from ..vehicle.params import VehicleParams


def _fail(owner: object, name: str, what: str) -> None:
    require(owner, name, False, what)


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
        if not self.classes or any(c not in ISO8608_GD_N0 for c in self.classes):
            _fail(self, "classes", f"a non-empty tuple of ISO 8608 classes {tuple(ISO8608_GD_N0)}")
        if len(self.class_weights) != len(self.classes) or any(
                not (math.isfinite(w) and w >= 0) for w in self.class_weights) or sum(self.class_weights) <= 0:
            _fail(self, "class_weights", "one finite weight >= 0 per class, not all zero")
        lo, hi = self.speed_range_mps
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
            _fail(self, "speed_range_mps", "(low, high) with 0 < low <= high")
        fields_positive(self, "n_min_cycles_per_m", "n_max_cycles_per_m")
        if self.n_max_cycles_per_m <= self.n_min_cycles_per_m:
            _fail(self, "n_max_cycles_per_m", "greater than n_min_cycles_per_m")
        fields_non_negative(self, "events_per_km")


@dataclass(frozen=True)
class ActionConfig:
    """How the action in [-1, 1] drives the valves (-1 soft, +1 firm), and the actuator.

    ``mode``: ``preload`` drives the blow-off pressure, ``bleed`` the bleed area, ``both``
    one of each per channel. ``channels``: ``shared`` (one command for rebound and
    compression, like a single proportional valve) or ``separate``. The blow-off pressure is
    interpolated linearly, the bleed area geometrically (the force scales with 1/area^2).
    """

    mode: Literal["preload", "bleed", "both"] = "both"
    channels: Literal["shared", "separate"] = "shared"
    blow_off_range_pa: tuple[float, float] = (0.02e6, 0.4e6)  # (soft, firm); nominal 0.2e6
    bleed_area_range_m2: tuple[float, float] = (3.0e-5, 3.0e-6)  # (soft, firm): ~5x and ~0.5x nominal
    time_constant_firming_s: float = 0.010  # first-order lag, command rising
    time_constant_softening_s: float = 0.010  # command falling
    rate_limit_per_s: float = 200.0  # normalised command units (0..1) per second

    def __post_init__(self) -> None:
        if self.mode not in ("preload", "bleed", "both"):
            _fail(self, "mode", "'preload', 'bleed' or 'both'")
        if self.channels not in ("shared", "separate"):
            _fail(self, "channels", "'shared' or 'separate'")
        soft, firm = self.blow_off_range_pa
        if not (math.isfinite(soft) and math.isfinite(firm) and 0 <= soft < firm):
            _fail(self, "blow_off_range_pa", "(soft, firm) with 0 <= soft < firm")
        soft, firm = self.bleed_area_range_m2
        if not (math.isfinite(soft) and math.isfinite(firm) and soft > firm > 0):
            _fail(self, "bleed_area_range_m2", "(soft, firm) with soft > firm > 0")
        fields_positive(self, "time_constant_firming_s", "time_constant_softening_s", "rate_limit_per_s")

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
    ``sensors``: what production cars measure, with optional noise and delay."""

    mode: Literal["full", "sensors"] = "full"
    sensor_pressures: bool = False  # add rod/head pressure sensors in "sensors" mode
    accel_noise_std_mps2: float = 0.0
    height_noise_std_m: float = 0.0
    pressure_noise_std_pa: float = 0.0
    delay_steps: int = 0  # sensor delay in control steps ("sensors" mode)
    preview_distances_m: tuple[float, ...] = ()  # road heights ahead of the tyre

    def __post_init__(self) -> None:
        if self.mode not in ("full", "sensors"):
            _fail(self, "mode", "'full' or 'sensors'")
        fields_non_negative(self, "accel_noise_std_mps2", "height_noise_std_m", "pressure_noise_std_pa")
        if not (isinstance(self.delay_steps, int) and 0 <= self.delay_steps <= 100):
            _fail(self, "delay_steps", "an integer in [0, 100]")
        if any(not (math.isfinite(d) and 0 <= d <= 50) for d in self.preview_distances_m):
            _fail(self, "preview_distances_m", "distances in [0, 50] m")


@dataclass(frozen=True)
class RewardConfig:
    """Reward = -(sum of weighted terms); each term is returned in ``info["reward_terms"]``.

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
        fields_non_negative(self, "comfort", "road_holding", "travel", "action_rate")
        if not isinstance(self.relative_to_passive, bool):
            _fail(self, "relative_to_passive", "true or false")
        if self.normalise_by not in ("none", "road_intensity", "passive"):
            _fail(self, "normalise_by", "'none', 'road_intensity' or 'passive'")
        if self.comfort_weighting not in ("wk", "none"):
            _fail(self, "comfort_weighting", "'wk' or 'none'")
        fields_positive(self, "comfort_scale_mps2", "travel_scale_m")

    @property
    def weights(self) -> dict[str, float]:
        return {"comfort": self.comfort, "road_holding": self.road_holding, "travel": self.travel,
                "action_rate": self.action_rate}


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
    control_rate_hz: float = 200.0
    physics_step_s: float = 2.5e-4
    episode_duration_s: float = 10.0

    def __post_init__(self) -> None:
        if self.fidelity not in ("full", "reduced"):
            _fail(self, "fidelity", "'full' or 'reduced'")
        fields_positive(self, "control_rate_hz", "physics_step_s", "episode_duration_s")
        ratio = 1.0 / (self.control_rate_hz * self.physics_step_s)
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise ValueError(f"EnvConfig.physics_step_s = {self.physics_step_s!r} must divide the control period "
                             f"1/control_rate_hz = {1.0 / self.control_rate_hz!r} s into whole substeps")
        if self.physics_step_s > 1e-3:
            _fail(self, "physics_step_s", "at most 1e-3 s (the damper's accuracy is validated up to 4e-4 s)")

    @property
    def substeps(self) -> int:
        return int(round(1.0 / (self.control_rate_hz * self.physics_step_s)))

    @property
    def max_episode_steps(self) -> int:
        return int(round(self.episode_duration_s * self.control_rate_hz))
