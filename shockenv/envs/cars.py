"""Cars of an episode: the configured car and damper changed by a ``CarVariant``.

A variant (``shockenv.scenario.CarVariant``: a pinned car, or a draw of
``EnvConfig.randomisation``) is applied with ``dataclasses.replace`` on the configured
``VehicleParams`` and ``DamperParams``; the stepping core then packs the result with the same
functions as the configured car (``quarter_car.pack``, ``core.command_map``,
``quarter_car.initial_state``), so no equation exists twice. What each factor changes:

* ``sprung_mass``: ``VehicleParams.sprung_mass_kg``; ``pack`` sets the spring preload from it,
  so the heavier car rests at the same ride height (as a self-levelling or re-trimmed car would;
  the bump-stop clearances stay those of the configured car) and its static tyre load grows.
* ``tyre_stiffness``: ``VehicleParams.tyre_stiffness_npm``.
* ``gas_charge``: ``GasParams.pressure_pa`` (the volume stays: the stroke limits do not move).
  The gas force on the rod changes, and the spring preload with it.
* ``valve_wear`` ``w``: each direction's ``blow_off_pressure_pa`` times ``w`` and
  ``bleed_slot_area_m2`` times ``1 / w`` (slot count and hydraulic diameter kept). Wear is of the
  hardware, so the valve answers every actuator command scaled the same way: with relative
  action ranges the command map follows from the worn valve itself; with absolute ranges the
  env's ``blow_off_range_pa`` and ``bleed_area_range_m2`` are scaled by ``w`` and ``1 / w``. The
  normalised action, and the damper's own setting in it, mean the same actuator position on
  every car.
* ``entrained_air_fraction``: ``FluidParams.entrained_air_fraction`` (absolute).

What a car does not change: the observation's scales (its pressures are offset by the
configured gas charge, a fixed sensor calibration, so a car with a leaking charge reads below
zero at rest) and every controller's knowledge, which is of the configured car (``env.config``).
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np

from ..scenario import CarVariant
from .config import RANDOMISED, EnvConfig, RandomisationConfig

__all__ = ["CAR_KEYS", "car_config", "car_values", "check_ranges", "draw_variant"]

#: what ``info`` reports of each episode's car (shockenv.envs.info), in this order
CAR_KEYS = ("car_sprung_mass_kg", "car_tyre_stiffness_npm", "car_gas_pressure_pa", "car_entrained_air_fraction",
            "car_valve_wear", "car_static_tyre_force_n")


def car_config(config: EnvConfig, car: CarVariant, where: str = "car") -> EnvConfig:
    """``config`` with its vehicle, damper (and for absolute ranges its valve ranges) changed by
    ``car``, validated as a configuration of its own (randomisation off): the env configured with
    that car directly. A car that cannot be built raises ``ValueError`` naming ``where``, the
    variant and the reason."""
    v, d, a = config.vehicle, config.damper, config.action
    w = car.valve_wear
    vehicle = replace(v, sprung_mass_kg=v.sprung_mass_kg * car.sprung_mass,
                      tyre_stiffness_npm=v.tyre_stiffness_npm * car.tyre_stiffness)
    fluid = d.fluid if car.entrained_air_fraction is None else replace(
        d.fluid, entrained_air_fraction=car.entrained_air_fraction)
    try:
        damper = replace(
            d, fluid=fluid, gas=replace(d.gas, pressure_pa=d.gas.pressure_pa * car.gas_charge),
            rebound_valve=replace(d.rebound_valve, blow_off_pressure_pa=d.rebound_valve.blow_off_pressure_pa * w,
                                  bleed_slot_area_m2=d.rebound_valve.bleed_slot_area_m2 / w),
            compression_valve=replace(d.compression_valve,
                                      blow_off_pressure_pa=d.compression_valve.blow_off_pressure_pa * w,
                                      bleed_slot_area_m2=d.compression_valve.bleed_slot_area_m2 / w))
        ranges = config.resolved_action_ranges  # pinned: the worn car keeps the configured car's kind of map
        action = replace(a, ranges=ranges)
        if ranges == "absolute" and w != 1.0:
            action = replace(action, blow_off_range_pa=(a.blow_off_range_pa[0] * w, a.blow_off_range_pa[1] * w),
                             bleed_area_range_m2=(a.bleed_area_range_m2[0] / w, a.bleed_area_range_m2[1] / w))
        return replace(config, vehicle=vehicle, damper=damper, action=action, randomisation=RandomisationConfig())
    except ValueError as err:
        raise ValueError(f"{where} = {car!r}: not a valid car of vehicle {v.name!r} with damper {d.name!r}: "
                         f"{err}") from None


def draw_variant(randomisation: RandomisationConfig, rng: np.random.Generator) -> CarVariant:
    """One car from the ranges: five uniforms from ``rng`` (one per field, set or not), uniform
    factors, a log-uniform ``valve_wear``, an absolute uniform air fraction."""
    u = rng.random(len(RANDOMISED))
    values = {}
    for k, name in enumerate(RANDOMISED):
        r = getattr(randomisation, name)
        if r is None:
            continue
        lo, hi = r
        if name == "valve_wear":
            values[name] = float(np.exp(np.log(lo) + u[k] * (np.log(hi) - np.log(lo))))
        else:
            values[name] = float(lo + u[k] * (hi - lo))
        values[name] = min(max(values[name], lo), hi)  # rounding must not leave the range
    return CarVariant(**values)


def check_ranges(config: EnvConfig) -> None:
    """Every car ``config.randomisation`` can draw is valid: the cars at the corners of the ranges'
    box (each check involves one quantity, monotonically, so the corners bound every draw). On a
    failure the error names the range whose end makes the invalid car (each end tried with the
    others as configured), else the corner."""
    rnd = config.randomisation
    ranges = {name: getattr(rnd, name) for name in RANDOMISED if getattr(rnd, name) is not None}
    for corner in itertools.product(*ranges.values()):
        car = CarVariant(**dict(zip(ranges, corner)))
        try:
            car_config(config, car)
        except ValueError as corner_err:
            for name, (lo, hi) in ranges.items():
                for end in (lo, hi):
                    try:
                        car_config(config, CarVariant(**{name: end}))
                    except ValueError as err:
                        raise ValueError(f"EnvConfig.randomisation.{name} = {(lo, hi)!r}: the end {end!r} makes an "
                                         f"invalid car: {err}") from None
            raise ValueError(f"EnvConfig.randomisation = {rnd!r}: the corner {car.to_mapping()!r} makes an "
                             f"invalid car: {corner_err}") from None


def car_values(config: EnvConfig, car: CarVariant | None) -> np.ndarray:
    """The :data:`CAR_KEYS` values of the car ``config`` describes (``car_config``'s result, or the
    configured car with ``car`` None): masses, stiffness and charge as built, the wear factor."""
    v, d = config.vehicle, config.damper
    return np.array([v.sprung_mass_kg, v.tyre_stiffness_npm, d.gas.pressure_pa, d.fluid.entrained_air_fraction,
                     1.0 if car is None else car.valve_wear, v.static_tyre_force_n])
