"""The environment's configuration: YAML equals the defaults, strict checks name the key."""

from pathlib import Path

import pytest

from shockenv.config import ConfigError
from shockenv.envs import EnvConfig, make_config
from shockenv.envs.core import command_map
from shockenv.envs import kernel as kn

ROOT = Path(__file__).resolve().parents[2]


def test_default_yaml_equals_builtin_defaults():
    assert make_config(ROOT / "configs/env/monoshock_default.yaml") == EnvConfig()


def test_named_vehicle_and_damper_files():
    cfg = make_config(vehicle="literature_300kg", damper=ROOT / "configs/damper/variants/gas_5bar.yaml")
    assert cfg.vehicle.unsprung_mass_kg == 60.0
    assert cfg.damper.gas.pressure_pa == 5e5


@pytest.mark.parametrize("kwargs,needle", [
    ({"physics_step_s": 3e-4}, "physics_step_s"),
    ({"control_rate_hz": 0.0}, "control_rate_hz"),
    ({"overrides": ["action.blow_off_range_pa=[8e5, 5e4]"]}, "blow_off_range_pa"),
    ({"overrides": ["road.classes=[Z]"]}, "classes"),
    ({"overrides": ["observation.delay_steps=-1"]}, "delay_steps"),
    ({"reward_weights": {"fun": 1.0}}, "fun"),
])
def test_bad_settings_name_their_key(kwargs, needle):
    with pytest.raises((ValueError, ConfigError), match=needle):
        make_config(**kwargs)


@pytest.mark.parametrize("mode,channels,size", [("preload", "shared", 1), ("bleed", "shared", 1),
                                                ("both", "shared", 2), ("preload", "separate", 2),
                                                ("both", "separate", 4)])
def test_action_channels_map_onto_the_valve_commands(mode, channels, size):
    cfg = make_config(action_mode=mode, action_channels=channels)
    assert cfg.action.size == size
    m = command_map(cfg)
    driven = sorted({int(c) for c in m[:, kn.M_CHAN] if c >= 0})
    assert driven == list(range(size))  # every action entry drives at least one valve command
    if mode == "preload":
        assert all(m[2:, kn.M_CHAN] < 0)  # bleed areas stay at their nominal
    if channels == "separate":
        assert m[0, kn.M_CHAN] != m[1, kn.M_CHAN]  # rebound and compression apart


def test_vehicle_yaml_equals_builtin_default():
    from shockenv.config import load_config
    from shockenv.vehicle import VehicleParams
    assert load_config(VehicleParams, ROOT / "configs/vehicle/thesis_corner.yaml") == VehicleParams()
    lit = load_config(VehicleParams, ROOT / "configs/vehicle/literature_300kg.yaml")
    assert (lit.sprung_mass_kg, lit.unsprung_mass_kg, lit.spring_rate_npm, lit.tyre_stiffness_npm) == (
        300.0, 60.0, 16000.0, 190000.0)
    assert 8.5 < lit.wheel_hop_frequency_hz < 9.5 and 1.0 < lit.body_frequency_hz < 1.2
