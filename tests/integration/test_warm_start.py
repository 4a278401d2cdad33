"""Warm start of PPO from a classic controller (agents.warm_start): the demonstrations are the
controller's episodes, the fit brings the policy to the controller, and a warm-started run is
as reproducible as any other."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.vec_env import VecNormalize  # noqa: E402

from shockenv.agents.training import algo_class, load_train_config  # noqa: E402
from shockenv.agents.warm_start import collect_demonstrations, warm_start_ppo  # noqa: E402
from shockenv.config import ConfigError  # noqa: E402
from shockenv.envs import MonoShockEnv  # noqa: E402
from shockenv.envs.sb3 import MonoShockSB3VecEnv  # noqa: E402

SHORT = {"env_kwargs.episode_duration_s": 0.5, "env_kwargs.fidelity": "reduced",
         "hyperparams.policy_kwargs": "dict(net_arch=[32, 32], log_std_init=-1.5)"}


def _config(**extra):
    return load_train_config(algo="ppo", overrides={**SHORT, **extra}, seed=1, n_envs=2, total_timesteps=1024)


def test_demonstrations_are_the_controllers_episodes():
    """Replaying the recorded actions on the same seeded roads gives back the recorded
    observations and rewards exactly."""
    env_cfg = _config().env_config()
    demos = collect_demonstrations("skyhook", env_cfg, episodes=2, seed=5)
    assert demos.n_steps == 2 * 100
    env = MonoShockEnv(config=env_cfg)
    for k in range(2):
        obs, _ = env.reset(seed=5 + k)
        for t, action in enumerate(demos.actions[k]):
            np.testing.assert_array_equal(obs, demos.observations[k][t])
            obs, reward, *_ = env.step(action)
            assert reward == demos.rewards[k][t]
    assert np.ptp(np.concatenate(demos.actions)) > 0.5  # skyhook switches: not a constant command


def test_warm_start_fits_the_controller_and_the_normalisation():
    config = _config(**{"hyperparams.gamma": 0.9})  # a horizon (44 steps) within the 100-step episodes
    env_cfg = config.env_config()
    demos = collect_demonstrations("hybrid", env_cfg, episodes=6, seed=0)
    venv = VecNormalize(MonoShockSB3VecEnv(2, config=env_cfg), **config.vecnormalize_kwargs())
    model = algo_class("ppo")(config.policy, venv, seed=0, **config.model_kwargs())
    obs = np.concatenate(demos.observations)
    actions = np.concatenate(demos.actions)

    def action_mse() -> float:
        predicted, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
        return float(np.mean((predicted - actions) ** 2))

    log_std = model.policy.log_std.detach().clone()
    before = action_mse()
    fit = warm_start_ppo(model, venv, demos, epochs=200, batch_size=128, seed=0)
    after = action_mse()
    assert after < 0.3 * before
    assert fit["action_mse"] == pytest.approx(float(np.mean((model.policy.get_distribution(
        model.policy.obs_to_tensor(venv.normalize_obs(obs))[0]).distribution.mean.detach().numpy() - actions) ** 2)),
        rel=1e-5)
    assert fit["value_mse"] < fit["value_var"]
    assert fit["samples"] == demos.n_steps
    # statistics as if the training env had seen the demonstrations (VecNormalize starts at count 1e-4)
    np.testing.assert_allclose(venv.obs_rms.mean, obs.mean(axis=0), rtol=1e-6, atol=1e-9)
    assert np.array_equal(model.policy.log_std.detach(), log_std)  # exploration left as configured


def test_warm_started_run_is_reproducible(tmp_path):
    from shockenv.agents import train

    config = _config(**{"run.warm_start_controller": "hybrid", "run.warm_start_episodes": 2,
                        "run.warm_start_epochs": 3, "run.eval_freq": 0, "run.checkpoint_freq": 0,
                        "hyperparams.n_steps": 256, "hyperparams.batch_size": 64, "hyperparams.n_epochs": 1})
    first = train.run(config, tmp_path / "a", progress_bar=False)
    second = train.run(config, tmp_path / "b", progress_bar=False)
    from shockenv.agents.sb3_policy import load_run

    a, b = load_run(first), load_run(second)
    for (name, pa), (_, pb) in zip(a.model.policy.state_dict().items(), b.model.policy.state_dict().items()):
        assert np.array_equal(pa.numpy(), pb.numpy()), name
    warm = json.loads((first / "eval.json").read_text())["training"]["warm_start"]
    assert warm["controller"] == "hybrid" and warm["samples"] == 2 * 100
    assert warm["value_mse"] is None  # 100-step episodes, gamma 0.99: no step has a whole return


def test_warm_start_settings_are_checked():
    with pytest.raises(ConfigError, match="warm_start_controller.*ppo"):
        load_train_config(algo="sac", overrides={"run.warm_start_controller": "hybrid"})
    with pytest.raises((ConfigError, ValueError), match="warm_start_controller.*'hybird'"):
        _config(**{"run.warm_start_controller": "hybird"})
    with pytest.raises((ConfigError, ValueError), match="warm_start_episodes"):
        _config(**{"run.warm_start_episodes": 0})
