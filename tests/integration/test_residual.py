"""Residual policies (agents/residual.py): the agent's action corrects a classic law's command.

Checked: an agent that does nothing drives exactly its law (the same commands and rewards as
``rollout`` of the law on the same roads), a residual moves the law's command by its scale and
is clipped to the action range, the settings are validated, and a trained residual run loads
into a controller that acts as its law plus its model, declaring both's signals.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from shockenv.agents import rollout  # noqa: E402
from shockenv.agents.controllers import make_controller  # noqa: E402
from shockenv.agents.residual import ResidualLaw, residual_vec_env  # noqa: E402
from shockenv.agents.sb3_policy import load_run  # noqa: E402
from shockenv.agents.train import FixedScenarioVecEnv  # noqa: E402
from shockenv.agents.training import RunSettings, load_train_config  # noqa: E402
from shockenv.envs import MonoShockEnv  # noqa: E402

SHORT = {"env_kwargs.episode_duration_s": 1.0}


ROOT = Path(__file__).resolve().parents[2]


def _sensor_config(recipe: str = "ppo_sensors"):
    """A training recipe's config (measurable signals, randomised cars), 1 s episodes."""
    config = load_train_config(ROOT / "configs" / "train" / f"{recipe}.yaml", algo="ppo", overrides=SHORT)
    return config, config.env_config()


@pytest.mark.parametrize("law, recipe", [("mixed_sh_add", "ppo_sensors"), ("skyhook_preview", "ppo_preview")])
def test_a_zero_residual_drives_its_law_exactly(law, recipe):
    """Also for a law that reads the road preview from the observation (the residual hands it
    the env's unnormalised observation, as rollout does)."""
    config, env_cfg = _sensor_config(recipe)
    scenarios = config.run.eval_scenarios[:2]
    venv = residual_vec_env(FixedScenarioVecEnv(scenarios, config=env_cfg), law, 0.5)
    venv.reset()
    commands, rewards = [], []
    zero = np.zeros((len(scenarios), venv.action_space.shape[0]), dtype=np.float32)
    for _ in range(env_cfg.max_episode_steps):
        _, r, _, _ = venv.step(zero)
        commands.append(venv.last_commands.copy())
        rewards.append(r)
    commands, rewards = np.array(commands), np.array(rewards)
    for i, sc in enumerate(scenarios):
        episode = rollout(MonoShockEnv(config=env_cfg), make_controller(law), seed=sc.seed, options=sc.options)
        assert len(np.unique(episode.actions)) > 1  # the law switches: the comparison has something to see
        np.testing.assert_array_equal(commands[:, i].astype(np.float32), episode.actions)
        np.testing.assert_allclose(rewards[:, i], episode.rewards, rtol=1e-6, atol=1e-9)


def test_a_residual_moves_its_laws_command_by_its_scale_and_clips():
    env = MonoShockEnv(action_mode="both", action_channels="separate")
    info = env.reset(seed=0)[1]
    n = env.action_space.shape[0]
    res = ResidualLaw("passive_nominal", 0.5)
    res.reset(env, 1.0 / env.config.control_rate_hz)
    law = env.nominal_action().astype(np.float64)
    assert np.all(np.abs(law) < 1.0)  # a command inside the range, so clipping shows on either side
    np.testing.assert_array_equal(res.command(np.zeros(n), info), law)
    agent = np.linspace(-1.0, 1.0, n)
    np.testing.assert_allclose(res.command(agent, info), np.clip(law + 0.5 * agent, -1.0, 1.0), rtol=0, atol=1e-15)
    big = ResidualLaw("passive_nominal", 2.0)
    big.reset(env, 0.005)
    np.testing.assert_array_equal(big.command(np.full(n, 1.0), info), np.ones(n))
    np.testing.assert_array_equal(big.command(np.full(n, -1.0), info), -np.ones(n))


@pytest.mark.parametrize("settings, message", [
    ({"residual_controller": "no_such_law"}, "residual_controller = 'no_such_law'"),
    ({"residual_controller": "oracle"}, "a residual law must read measurable signals"),
    ({"residual_controller": "skyhook", "warm_start_controller": "skyhook"}, "set one, not both"),
    ({"residual_controller": "skyhook", "residual_scale": 0.0}, "residual_scale = 0.0"),
    ({"residual_scale": 2.5}, "residual_scale = 2.5"),
    ({"residual_scale": float("nan")}, "residual_scale = nan"),
])
def test_residual_settings_are_checked(settings, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        RunSettings(**settings)


def test_a_trained_residual_run_acts_as_its_law_plus_its_model(tmp_path):
    from shockenv.agents.train import run

    config = load_train_config(algo="ppo", overrides={
        **SHORT, "env_kwargs.episode_duration_s": 0.5, "hyperparams.policy_kwargs": "dict(net_arch=[16])",
        "n_steps": 128, "batch_size": 64, "n_epochs": 1, "run.eval_freq": 0, "run.checkpoint_freq": 0,
        "run.warm_start_controller": "", "run.residual_controller": "mixed_sh_add", "run.residual_scale": 0.3},
        seed=2, n_envs=2, total_timesteps=256)
    run_dir = run(config, tmp_path, progress_bar=False)
    policy = load_run(run_dir)
    assert policy.residual is not None and policy.residual.scale == 0.3
    assert set(make_controller("mixed_sh_add").signals) <= set(policy.signals)
    env = policy.make_env()
    sc = config.run.eval_scenarios[0]
    episode = rollout(env, policy, seed=sc.seed, options=sc.options)

    # the same episode composed by hand: the law on the car's sensors plus the scaled model action
    law = make_controller("mixed_sh_add")
    env2 = policy.make_env()
    obs, info = env2.reset(seed=sc.seed, options=sc.options)
    law.reset(env2, 1.0 / env2.config.control_rate_hz)
    from shockenv.agents.base import sensors

    for k in range(len(episode.actions)):
        o = policy.vecnormalize.normalize_obs(obs.astype(np.float32)).astype(np.float32)
        model_action = np.clip(policy.model.predict(o, deterministic=True)[0], -1.0, 1.0)
        action = np.clip(law.act(None, dict(info, sensors=sensors(info))) + 0.3 * model_action, -1.0, 1.0)
        np.testing.assert_allclose(episode.actions[k], action.astype(np.float32), rtol=0, atol=1e-6)
        obs, _, _, _, info = env2.step(action.astype(np.float32))
