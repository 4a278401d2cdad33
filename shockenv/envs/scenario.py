"""Scenario source: the road and speed of each episode, from reset options or drawn at random.

``ScenarioSource.sample`` turns a reset's ``options`` and the car's generator into a
``shockenv.scenario.Scenario`` (ISO 8608 class, a given profile or an event, at a speed), its
road profile (shifted so the car starts from static equilibrium) and the road under the tyre sampled at every physics
substep of the episode. It knows nothing of the car, the observation or the reward.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import road as roads
from ..scenario import Scenario  # the one scenario type, shared with the benchmark and training
from .config import EnvConfig, check_reset_options

__all__ = ["RESET_OPTIONS", "Road", "Scenario", "ScenarioSource"]

#: reset options besides ``scenario`` (which excludes them)
RESET_OPTIONS = ("road_class", "road_profile", "road_seed", "speed_mps")


@dataclass(frozen=True)
class Road:
    """One episode's road: the scenario, its profile (zero under the tyre at the start) and
    ``samples[k] = (height_m, vertical velocity_mps)`` under the tyre at physics substep ``k``."""

    scenario: Scenario
    profile: roads.RoadProfile
    samples: np.ndarray


class ScenarioSource:
    """Scenarios and road samples for ``n_samples`` physics substeps of ``physics_step_s``."""

    def __init__(self, config: EnvConfig, n_samples: int, lookahead_m: float) -> None:
        self.config = config
        self.road = config.road
        self.h = config.physics_step_s
        self.n_samples = int(n_samples)
        self.lookahead_m = float(lookahead_m)  # road needed beyond the last sample (preview)

    def draw(self, rng: np.random.Generator, options: dict | None) -> Scenario:
        """The episode's scenario: from ``options`` where given, else drawn from the road config."""
        rc = self.road
        options = check_reset_options(options, self.config)  # a new dict, checked before any work
        if "scenario" in options:
            sc = options.pop("scenario")
            if not isinstance(sc, Scenario):
                raise TypeError(f"options['scenario'] must be a Scenario, got {type(sc).__name__}")
            if options:
                raise ValueError(f"unknown reset options {sorted(options)} besides 'scenario'")
            return sc
        unknown = set(options) - set(RESET_OPTIONS)
        if unknown:
            allowed = sorted(RESET_OPTIONS + ("scenario",))
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; allowed: {allowed}")
        weights = np.asarray(rc.class_weights, dtype=float)
        road_class = options.get("road_class")
        if road_class is None and options.get("road_profile") is None:
            road_class = rc.classes[int(rng.choice(len(rc.classes), p=weights / weights.sum()))]
        speed = options.get("speed_mps")
        if speed is None:
            speed = float(rng.uniform(*rc.speed_range_mps))
        if not (np.isfinite(speed) and speed > 0):
            raise ValueError(f"options['speed_mps'] = {speed!r}: must be finite and > 0")
        profile = options.get("road_profile")
        if profile is not None and not isinstance(profile, roads.RoadProfile):
            raise TypeError(f"options['road_profile'] must be a RoadProfile, got {type(profile).__name__}")
        return Scenario(speed_mps=float(speed), road_class=road_class, road_seed=options.get("road_seed"),
                        profile=profile)

    @staticmethod
    def draws_road(sc: Scenario) -> bool:
        """Does :meth:`profile` draw the scenario's road from the episode's generator (an ISO
        road with neither a profile nor a road seed), rather than take a fixed one?"""
        return sc.profile is None and sc.kind == "iso8608" and sc.road_seed is None

    def profile(self, sc: Scenario, rng: np.random.Generator) -> roads.RoadProfile:
        """The scenario's road profile: its own or its event's (``Scenario.road_profile``), or an
        ISO 8608 road generated from ``road_seed`` if set, else from ``rng``."""
        if sc.profile is not None or sc.kind != "iso8608":
            return sc.road_profile()
        if sc.road_class is None:
            raise ValueError("a Scenario needs a road_class or a profile")
        rc = self.road
        length = sc.speed_mps * (self.n_samples * self.h) + self.lookahead_m + 1.0
        gen = rng if self.draws_road(sc) else np.random.default_rng(sc.road_seed)
        profile = roads.iso8608_road(gen, sc.road_class, length, n_min=rc.n_min_cycles_per_m,
                                     n_max=rc.n_max_cycles_per_m)
        if rc.events_per_km > 0:  # drawn after the road from the same generator: fixed by road_seed too
            profile = roads.scatter_events(gen, profile, rc.events_per_km)
        return profile

    def sample(self, rng: np.random.Generator, options: dict | None) -> Road:
        """The episode's road from ``options`` and ``rng``, starting from static equilibrium."""
        sc = self.draw(rng, options)
        profile = self.profile(sc, rng)
        profile = profile.translated(height_m=-float(profile.height(0.0)))
        xs = sc.speed_mps * (np.arange(self.n_samples) * self.h)
        samples = np.empty((self.n_samples, 2))
        samples[:, 0] = profile.height(xs)
        samples[:, 1] = sc.speed_mps * profile.slope(xs)
        return Road(sc, profile, samples)
