"""One test per class of bad input: each is a clear error naming the key and the value, raised
before any physics runs (the env is never built, or ``reset`` raises before drawing a road)."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import shockenv.envs  # noqa: F401  (registers MonoShock-v0)
from shockenv.config import (ConfigError, apply_overrides, from_mapping, load_yaml_file, override_schema,
                             parse_overrides, set_override, to_mapping)
from shockenv.damper.params import DamperParams, PistonParams, PortParams, TubeParams, ValveParams
from shockenv.envs import EnvConfig, make_config
from shockenv.envs.config import (MAX_EVENTS_PER_KM, MAX_SPEED_MPS, ObservationConfig, RewardConfig, RoadConfig,
                                  check_reset_options)
from shockenv.vehicle.params import BumpStopParams, VehicleParams


def _raises(match: str, exc: type[BaseException] = ValueError, **kwargs):
    with pytest.raises(exc, match=match):
        make_config(**kwargs)


# --------------------------------------------------------------------------- scales
@pytest.mark.parametrize(("key", "value"), [
    ("reward.comfort_scale_mps2", 1e-300), ("reward.comfort_scale_mps2", 1e300), ("reward.comfort_scale_mps2", 0.0),
    ("reward.travel_scale_m", 1e-300), ("reward.travel_scale_m", 1e9),
    ("reward.comfort", 1e300), ("reward.action_rate", -1.0),
    ("observation.accel_noise_std_mps2", 1e300), ("observation.pressure_noise_std_pa", 1e300),
    ("observation.height_noise_std_m", 1e3),
])
def test_scales_weights_and_noise_are_bounded(key: str, value: float) -> None:
    leaf = key.split(".")[-1]
    with pytest.raises(ConfigError, match=re.escape(f"{leaf} = {value!r}: must be finite and in [")):
        make_config(overrides={key: value})


def test_scales_at_their_bounds_give_finite_rewards() -> None:
    env = gym.make("MonoShock-v0", fidelity="reduced", episode_duration_s=0.02,
                   overrides={"reward.comfort_scale_mps2": 1e-3, "reward.travel_scale_m": 1e-4,
                              "reward.comfort": 1e6, "reward.travel": 1e6})
    env.reset(seed=0, options={"road_class": "H", "speed_mps": 30.0})
    for _ in range(4):
        obs, reward, *_ = env.step(env.action_space.high)
        assert math.isfinite(reward) and np.all(np.isfinite(obs))


# --------------------------------------------------------------------------- durations
@pytest.mark.parametrize("duration", [1e-9, 0.004, 0.0024])
def test_an_episode_shorter_than_one_control_step_is_rejected(duration: float) -> None:
    _raises(rf"episode_duration_s = {duration!r}: .*at least one control period 1/control_rate_hz = 0.005 s",
            episode_duration_s=duration)


def test_episode_length_and_physics_steps_are_bounded() -> None:
    _raises(r"episode_duration_s = 0.0: .*must be finite and > 0", episode_duration_s=0.0)
    _raises(r"episode_duration_s = 601.0: .*at most 600 s", episode_duration_s=601.0)
    _raises(r"episode_duration_s = 500.0: .*physics steps", episode_duration_s=500.0, physics_step_s=2.5e-5)
    assert make_config(episode_duration_s=0.005).max_episode_steps == 1  # exactly one step is fine
    assert make_config(episode_duration_s=0.0074).max_episode_steps == 1  # rounded to the nearest step


# --------------------------------------------------------------------------- rates
@pytest.mark.parametrize(("kwargs", "match"), [
    (dict(control_rate_hz=0.5), r"control_rate_hz = 0.5: .*in \[1, 10000\] Hz"),
    (dict(control_rate_hz=1e6), r"control_rate_hz = 1000000.0: .*in \[1, 10000\] Hz"),
    (dict(physics_step_s=1e-9), r"physics_step_s = 1e-09: .*at least 1e-05 s"),
    (dict(physics_step_s=0.01), r"physics_step_s = 0.01: .*at most 1e-3 s"),
    (dict(physics_step_s=3e-4), r"physics_step_s = 0.0003 must divide the control period"),
    (dict(overrides={"action.time_constant_firming_s": 1e3}), r"time_constant_firming_s = 1000.0: .*\(0, 10\] s"),
    (dict(overrides={"action.rate_limit_per_s": 0.0}), r"rate_limit_per_s = 0.0: .*\(0, 1e\+06\]"),
    (dict(control_rate_hz=True), r"control_rate_hz = True"),
])
def test_rates_are_bounded(kwargs: dict, match: str) -> None:
    _raises(match, **kwargs)


# --------------------------------------------------------------------------- event density
def test_events_per_km_has_a_physical_upper_bound() -> None:
    with pytest.raises(ConfigError, match=rf"events_per_km = 1000000000.0: must be finite and in \[0, "
                                          rf"{MAX_EVENTS_PER_KM:g}\] per km"):
        make_config(overrides=["road.events_per_km=1e9"])
    assert make_config(overrides=["road.events_per_km=100"]).road.events_per_km == 100.0


def test_events_per_episode_are_bounded_by_config_and_by_reset_speed() -> None:
    with pytest.raises(ConfigError, match=r"events_per_km = 100.0: expects 6000 events per episode"):
        make_config(episode_duration_s=600.0, overrides=["road.events_per_km=100", "road.speed_range_mps=[10, 100]"])
    cfg = make_config(episode_duration_s=500.0, overrides=["road.events_per_km=50"])  # 750 events at 30 m/s
    with pytest.raises(ValueError, match=r"options\['speed_mps'\] = 100.0: with road.events_per_km = 50"):
        check_reset_options({"speed_mps": 100.0}, cfg)


# --------------------------------------------------------------------------- geometry
@pytest.mark.parametrize(("change", "match"), [
    (dict(rebound_port=PortParams(diameter_m=0.02)), r"DamperParams.rebound_port.diameter_m = 0.02: .*annulus"),
    (dict(compression_port=PortParams(count=100)), r"rebound_port.count, compression_port.count = \(4, 100\)"),
    (dict(piston=PistonParams(radial_gap_m=0.005)), r"piston.radial_gap_m = 0.005: .*tenth of the bore radius"),
    (dict(rebound_valve=ValveParams(disk_radius_m=0.03)), r"rebound_valve.disk_radius_m = 0.03: .*bore radius"),
    (dict(compression_valve=ValveParams(disk_radius_m=0.004)), r"disk_radius_m = 0.004: .*between the rod radius"),
    (dict(rebound_valve=ValveParams(effective_area_m2=2e-3)), r"rebound_valve.effective_area_m2 = 0.002"),
    (dict(rebound_valve=ValveParams(bleed_slot_count=5000)), r"bleed_slot_count, bleed_slot_area_m2 = \(5000,"),
])
def test_damper_geometry_is_cross_checked(change: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        replace(DamperParams(), **change)


def test_damper_part_checks() -> None:
    with pytest.raises(ValueError, match=r"TubeParams.rod_diameter_m = 0.04: must be smaller than inner_diameter_m"):
        TubeParams(rod_diameter_m=0.04)
    with pytest.raises(ValueError, match=r"ValveParams.bleed_hydraulic_diameter_m = 0.002: must be at most"):
        ValveParams(bleed_hydraulic_diameter_m=2e-3)
    with pytest.raises(ConfigError, match=r"DamperParams.rebound_port.diameter_m = 0.05"):  # as an env override
        make_config(overrides=["damper.rebound_port.diameter_m=0.05"])


@pytest.mark.parametrize(("kwargs", "match"), [
    (dict(overrides=["vehicle.bump_stops.compression_clearance_m=0.5"]),
     r"compression_clearance_m = 0.5: must be shorter than the damper's compression stroke"),
    (dict(overrides=["vehicle.bump_stops.rebound_clearance_m=0.36"]),
     r"rebound_clearance_m = 0.36: must be shorter than the damper's rebound stroke"),
    (dict(overrides=["vehicle.gravity_mps2=1.62"]), r"vehicle.gravity_mps2 = 1.62: must equal damper.gravity_mps2"),
    (dict(overrides=["action.bleed_area_range_m2=[1e-3, 1e-6]"]), r"bleed_area_range_m2 = \(0.001, 1e-06\)"),
    (dict(overrides=["vehicle.unsprung_mass_kg=1e-300"]), r"unsprung_mass_kg = 1e-300: must be finite and in"),
    (dict(overrides=["vehicle.unsprung_mass_kg=0.2", "vehicle.tyre_stiffness_npm=1e9"]),
     r"physics_step_s = 0.00025: must resolve the wheel-hop mode"),
])
def test_vehicle_and_damper_are_cross_checked(kwargs: dict, match: str) -> None:
    _raises(match, **kwargs)
    with pytest.raises(ValueError, match=r"BumpStopParams.rebound_clearance_m = 2.0"):
        BumpStopParams(rebound_clearance_m=2.0)


# --------------------------------------------------------------------------- reset options
def test_zero_speed_with_road_intensity_is_a_clear_error_not_a_division_by_zero() -> None:
    env = gym.make("MonoShock-v0", fidelity="reduced", episode_duration_s=0.02,
                   overrides=["reward.normalise_by=road_intensity"])
    for speed in (0.0, -3.0, math.nan, np.float32(0.0)):
        with pytest.raises(ValueError, match=r"options\['speed_mps'\]"):
            env.reset(options={"road_class": "C", "speed_mps": speed})

    @dataclass(frozen=True)
    class Bare:  # a scenario that skipped its own validation
        speed_mps: float
        road_class: str | None = "C"
        road_seed: int | None = None
        profile: object = None

    cfg = env.unwrapped.config
    with pytest.raises(ValueError, match=r"options\['scenario'\].speed_mps must be > 0, got 0.0"):
        check_reset_options({"scenario": Bare(0.0)}, cfg)
    env.close()


@pytest.mark.parametrize(("options", "exc", "match"), [
    ({"speed_mps": 1e6}, ValueError, r"options\['speed_mps'\] = 1000000.0: must be at most 100 m/s"),
    ({"speed_mps": True}, TypeError, r"options\['speed_mps'\] must be a real number, got True"),
    ({"road_class": "Z"}, ValueError, r"options\['road_class'\] = 'Z'"),
    ({"road_seed": -1}, ValueError, r"options\['road_seed'\] = -1: must be an integer >= 0"),
    ({"road_seed": 1.5}, ValueError, r"options\['road_seed'\] = 1.5"),
    ({"road_profile": "flat"}, TypeError, r"options\['road_profile'\] must be a RoadProfile, got str"),
    ({"speed": 20.0}, ValueError, r"unknown reset option\(s\) \['speed'\]"),
    ({"scenario": None, "speed_mps": 3.0}, ValueError, r"\['speed_mps'\]: not allowed besides 'scenario'"),
    ([("speed_mps", 3.0)], TypeError, r"reset options = \[\('speed_mps', 3.0\)\]: must be a dict or None"),
])
def test_bad_reset_options(options, exc, match: str) -> None:
    cfg = EnvConfig()
    with pytest.raises(exc, match=match):
        check_reset_options(options, cfg)


# --------------------------------------------------------------------------- numpy scalars
def test_numpy_scalars_are_accepted_and_stored_as_python_scalars() -> None:
    cfg = make_config(control_rate_hz=np.float32(100.0), physics_step_s=np.float64(2.5e-4),
                      episode_duration_s=np.float32(0.5), speed_mps=np.float32(20.0),
                      road_classes=np.array(["B", "C"]), reward_weights={"comfort": np.float32(2.0)},
                      overrides={"observation.mode": "sensors", "observation.delay_steps": np.int64(2),
                                 "observation.sensor_pressures": np.bool_(True),
                                 "damper.rebound_port.count": np.int64(3), "road.events_per_km": np.float32(5.0)})
    assert cfg.control_rate_hz == 100.0 and type(cfg.control_rate_hz) is float
    assert type(cfg.observation.delay_steps) is int and cfg.observation.sensor_pressures is True
    assert type(cfg.damper.rebound_port.count) is int and cfg.road.classes == ("B", "C")
    assert all(type(c) is str for c in cfg.road.classes) and type(cfg.road.speed_range_mps[0]) is float
    assert type(cfg.reward.comfort) is float
    assert from_mapping(EnvConfig, to_mapping(cfg)) == cfg  # plain again: round-trips and dumps
    assert PortParams(count=np.int64(2)).count == 2 and ObservationConfig(delay_steps=np.int32(1)).delay_steps == 1
    assert VehicleParams(sprung_mass_kg=np.float32(250.0)).sprung_mass_kg == 250.0
    assert RewardConfig(relative_to_passive=np.bool_(False)).relative_to_passive is False
    env = gym.make("MonoShock-v0", fidelity="reduced", episode_duration_s=np.float32(0.02))
    obs, _ = env.reset(seed=3, options={"road_class": np.str_("C"), "speed_mps": np.float32(15.0),
                                                  "road_seed": np.int64(4)})
    assert env.unwrapped.core.speeds[0] == 15.0 and np.all(np.isfinite(obs))
    env.close()


def test_numpy_bools_are_not_numbers() -> None:
    _raises(r"control_rate_hz = True", control_rate_hz=np.bool_(True))
    with pytest.raises(ValueError, match=r"PortParams.count = True: must be an integer >= 1"):
        PortParams(count=True)


# --------------------------------------------------------------------------- files
def test_a_non_utf8_yaml_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "latin1.yaml"
    path.write_bytes("name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(ConfigError, match=r"latin1\.yaml: not a UTF-8 text file \(byte b'\\xe9' at offset 9\)"):
        load_yaml_file(path)
    with pytest.raises(ConfigError, match=r"latin1\.yaml: not a UTF-8 text file"):
        make_config(path)
    with pytest.raises(ValueError, match=r"latin1\.yaml: not a UTF-8 text file"):
        make_config(vehicle=path)
    child = tmp_path / "child.yaml"
    child.write_text("extends: latin1.yaml\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"latin1\.yaml: not a UTF-8"):
        make_config(child)


# --------------------------------------------------------------------------- one override engine
def test_env_and_training_overrides_share_one_engine() -> None:
    from shockenv.agents import training

    assert training.set_override is set_override and training.parse_overrides is parse_overrides
    with pytest.raises(ConfigError, match=r"override reward.comfrt: unknown key\(s\) reward.comfrt \(did you mean: "
                                          r"comfrt -> comfort\?\)"):
        make_config(overrides=["reward.comfrt=1"])
    with pytest.raises(ConfigError, match=r"override run.eval_frq: unknown key\(s\) run.eval_frq \(did you mean: "
                                          r"eval_frq -> eval_freq\?\)"):
        training.apply_train_overrides({}, ["run.eval_frq=1"], "ppo")


def test_override_engine() -> None:
    assert parse_overrides("a.b=1e-3") == [("a.b", 1e-3)]
    assert parse_overrides({"a": [1]}) == [("a", [1])] and parse_overrides(None) == []
    with pytest.raises(ConfigError, match=r"override 3: expected a 'dotted.key=value' string, got int"):
        parse_overrides([3])
    with pytest.raises(ConfigError, match=r"overrides = 3: expected a mapping"):
        parse_overrides(3)
    with pytest.raises(ConfigError, match=r"override key 3: expected a non-empty dotted key"):
        parse_overrides({3: 1})
    schema = override_schema(EnvConfig)
    assert schema["reward"]["comfort"] is None and "rebound_port" in schema["damper"]
    data: dict = {"free": {"x": 1}}
    set_override(data, "free.y.z", 2, {"free": None})  # a free-form section takes any key
    set_override(data, "free", {"x": 3}, {"free": None})  # a mapping merges
    assert data == {"free": {"x": 3, "y": {"z": 2}}}
    cfg = apply_overrides(EnvConfig(), {"road": {"events_per_km": 2.0}})
    assert cfg.road.events_per_km == 2.0 and cfg.road.classes == EnvConfig().road.classes


def test_make_config_arguments_of_the_wrong_type_are_named() -> None:
    _raises(r"road_classes = False: expected a list of ISO 8608 class letters", TypeError, road_classes=False)
    _raises(r"reward_weights = 5: expected a mapping", TypeError, reward_weights=5)
    _raises(r"reward_weights = \{'comfort': 'x'\}: reward_weights\['comfort'\] must be a real number", TypeError,
            reward_weights={"comfort": "x"})
    _raises(r"speed_mps = 'fast': expected a speed", TypeError, speed_mps="fast")
    _raises(r"speed_mps = \(1.0, 2.0, 3.0\): expected a speed in m/s or a \(low, high\) pair, got 3",
            speed_mps=(1.0, 2.0, 3.0))
    _raises(rf"speed_mps = 200.0: .*high <= {MAX_SPEED_MPS:g} m/s", speed_mps=200.0)
    _raises(r"overrides = 5: expected a mapping", ConfigError, overrides=5)
    with pytest.raises(ValueError, match=r"RoadConfig.n_min_cycles_per_m = 1e-300"):
        RoadConfig(n_min_cycles_per_m=1e-300)
