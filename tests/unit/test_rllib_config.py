"""The RLlib run config (agents/rllib/config.py) is strict and round-trips; ray-free (the check of
`training` names against RLlib's signature is left to tests/integration/test_rllib.py)."""

from __future__ import annotations

import importlib.util

import pytest

from shockenv.agents.rllib.config import (RLlibConfig, TuneSettings, default_rllib_config_path, load_rllib_config,
                                          rllib_config_from_mapping)
from shockenv.config import ConfigError

HAS_RAY = importlib.util.find_spec("ray") is not None


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_shipped_configs_load_and_round_trip(algo) -> None:
    cfg = load_rllib_config(algo=algo, check_names=HAS_RAY)
    assert default_rllib_config_path(algo).is_file()
    assert cfg.algo == algo
    assert cfg.env_config().observation.mode == "sensors"  # measurable signals only
    assert rllib_config_from_mapping(cfg.to_mapping()) == cfg


@pytest.mark.parametrize("override, names", [
    ("env_runners.num_env_runnerz=2", "env_runners.num_env_runnerz"),
    ("model.fcnet_hidden=[8]", "model.fcnet_hidden"),
    ("iteration=3", "iteration"),
    ("tune.seed=[1]", "tune.seed"),
])
def test_unknown_keys_are_errors_naming_them(override, names) -> None:
    with pytest.raises(ConfigError, match=names.replace(".", r"\.")):
        load_rllib_config(algo="ppo", overrides=[override], check_names=False)


@pytest.mark.parametrize("override, names", [
    ("env_runners.num_env_runners=-1", "num_env_runners"),
    ("env_runners.vectorize=async", "vectorize"),
    ("env_runners.num_envs_per_env_runner=2.5", "num_envs_per_env_runner"),
    ("env_kwargs.obs_mod=sensors", "obs_mod"),
    ("env_kwargs.fidelity=half", "fidelity"),
    ("tune.seeds=[1, 1]", "tune.seeds"),
    ("tune.grid.lr=[]", "tune.grid.lr"),
    ("iterations=0", "iterations"),
])
def test_bad_values_are_errors_naming_the_key(override, names) -> None:
    with pytest.raises(ConfigError, match=names):
        load_rllib_config(algo="ppo", overrides=[override], check_names=False)


def test_algo_must_match_the_file() -> None:
    with pytest.raises(ConfigError, match="algo"):
        load_rllib_config(default_rllib_config_path("ppo"), algo="sac", check_names=False)


def test_tune_trials_are_the_grid_product() -> None:
    ts = TuneSettings(seeds=(0, 1, 2), grid={"lr": [1e-4, 3e-4], "gamma": (0.95, 0.99)})
    assert ts.n_trials == 12
    assert ts.grid == {"lr": (1e-4, 3e-4), "gamma": (0.95, 0.99)}


def test_overrides_and_explicit_arguments_apply() -> None:
    cfg = load_rllib_config(algo="ppo", overrides=["training.lr=0.0003", "env_runners.num_env_runners=2"], seed=4,
                            iterations=3, fidelity="full", check_names=False)
    assert (cfg.training["lr"], cfg.env_runners.num_env_runners, cfg.seed, cfg.iterations) == (3e-4, 2, 4, 3)
    assert cfg.env_config().fidelity == "full"
    assert isinstance(cfg, RLlibConfig)


@pytest.mark.skipif(HAS_RAY, reason="checks the message shown when ray is absent")
def test_without_ray_the_engine_names_the_extra(capsys) -> None:
    from shockenv.cli import main

    assert main(["train", "--engine", "rllib", "--algo", "ppo", "--print-config"]) == 2
    assert "rllib extra" in capsys.readouterr().err
