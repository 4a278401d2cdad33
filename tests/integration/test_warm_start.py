"""Warm start of PPO and SAC from a classic controller (agents.warm_start): the demonstrations are
the controller's episodes, the fit brings the policy to the controller (and SAC's critics to
the returns, its replay buffer to the demonstrations), and a warm-started run is as
reproducible as any other."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.vec_env import VecNormalize  # noqa: E402

from shockenv.agents.training import algo_class, load_train_config  # noqa: E402
from shockenv.agents.warm_start import (SAC_ACTION_CLIP, collect_demonstrations, warm_start_ppo,  # noqa: E402
                                         warm_start_sac)
from shockenv.config import ConfigError  # noqa: E402
from shockenv.envs import MonoShockEnv  # noqa: E402
from shockenv.envs.sb3 import MonoShockSB3VecEnv  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
#: the oracle-signal recipes (full observation, no randomisation): small, fixed envs to test on
ORACLE = {algo: ROOT / "configs" / "train" / f"{algo}_oracle.yaml" for algo in ("ppo", "sac")}
SHORT = {"env_kwargs.episode_duration_s": 0.5, "env_kwargs.fidelity": "reduced",
         "hyperparams.policy_kwargs": "dict(net_arch=[32, 32], log_std_init=-1.5)"}


def _config(**extra):
    return load_train_config(ORACLE["ppo"], overrides={**SHORT, **extra}, seed=1, n_envs=2, total_timesteps=1024)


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
    sac = load_train_config(ORACLE["sac"], overrides={"run.warm_start_controller": "hybrid"})  # SAC too, now
    assert sac.run.warm_start_controller == "hybrid"
    with pytest.raises((ConfigError, ValueError), match="warm_start_controller.*'hybird'"):
        _config(**{"run.warm_start_controller": "hybird"})
    with pytest.raises((ConfigError, ValueError), match="warm_start_episodes"):
        _config(**{"run.warm_start_episodes": 0})


SAC_SHORT = {"env_kwargs.episode_duration_s": 0.5, "env_kwargs.fidelity": "reduced", "hyperparams.gamma": 0.9,
             "hyperparams.policy_kwargs": "dict(net_arch=[32, 32])", "hyperparams.buffer_size": 5000,
             "hyperparams.learning_starts": 0, "hyperparams.batch_size": 64}


def _sac_config(**extra):
    return load_train_config(ORACLE["sac"], overrides={**SAC_SHORT, **extra}, seed=1, n_envs=2, total_timesteps=200)


def _mc_returns(demos, gamma):
    """Per step the discounted return and whether its horizon (gamma^k < 1 %) ends inside the episode."""
    horizon = int(np.ceil(np.log(0.01) / np.log(gamma)))
    g, keep = [], []
    for r in demos.rewards:
        out, acc = np.zeros(len(r)), 0.0
        for t in range(len(r) - 1, -1, -1):
            acc = r[t] + gamma * acc
            out[t] = acc
        g.append(out)
        keep.append(np.arange(len(r)) < len(r) - horizon)
    return np.concatenate(g), np.concatenate(keep)


def test_sac_warm_start_fits_actor_critics_and_replay_buffer():
    """After the warm start the SAC actor's deterministic action follows skyhook on held-out
    demonstration roads (a random init does not; skyhook rather than hybrid: with 600 samples
    of 0.5 s episodes a memoryless MLP cannot clone hybrid's switching on estimated velocities
    to new roads, for PPO's warm start neither), the critics' Q(s, a_demo) follows the
    demonstrations' discounted returns (six roads do not teach it returns on new ones: the road
    ahead is not in the state), the target critics are the critics, the replay buffer holds the
    demonstrations (raw, each episode's end a truncation), and SAC updates run from there."""
    import torch as th

    config = _sac_config()
    env_cfg = config.env_config()
    demos = collect_demonstrations("skyhook", env_cfg, episodes=6, seed=0)
    held = collect_demonstrations("skyhook", env_cfg, episodes=2, seed=100)
    venv = VecNormalize(MonoShockSB3VecEnv(2, config=env_cfg), **config.vecnormalize_kwargs())
    model = algo_class("sac")(config.policy, venv, seed=0, **config.model_kwargs())
    h_obs, h_act = np.concatenate(held.observations), np.concatenate(held.actions)

    def held_fit() -> tuple[float, float]:
        """Mean squared error and share of agreeing sides (firmer or softer than mid-range)."""
        predicted, _ = model.predict(venv.normalize_obs(h_obs), deterministic=True)
        return float(np.mean((predicted - h_act) ** 2)), float(np.mean(np.sign(predicted) == np.sign(h_act)))

    before, side_before = held_fit()
    fit = warm_start_sac(model, venv, demos, epochs=200, batch_size=128, seed=0)
    after, side_after = held_fit()
    assert before > 0.5 and after < 0.15 and after < 0.2 * before, (before, after)
    assert side_after > 0.9 and side_after > side_before + 0.2, (side_before, side_after)
    assert fit["action_mse"] < 0.15 and fit["samples"] == demos.n_steps == 600
    # a small spread, the same everywhere: exploration around the demonstrated command
    t_obs = th.as_tensor(venv.normalize_obs(h_obs), dtype=th.float32)
    with th.no_grad():
        _, log_std, _ = model.policy.actor.get_action_dist_params(t_obs)
    assert th.allclose(log_std, th.full_like(log_std, fit["log_std"]))
    # the critics: Q(s, a_demo) follows the Monte Carlo return (rewards unnormalised in this config)
    assert not config.normalize.norm_reward
    g, keep = _mc_returns(demos, model.gamma)
    d_obs = th.as_tensor(venv.normalize_obs(np.concatenate(demos.observations)), dtype=th.float32)
    d_act = th.as_tensor(np.concatenate(demos.actions), dtype=th.float32)
    with th.no_grad():
        qs, q_target = model.policy.critic(d_obs, d_act), model.policy.critic_target(d_obs, d_act)
    for q, qt in zip(qs, q_target):
        q = q.numpy().ravel()
        assert np.corrcoef(q[keep], g[keep])[0, 1] > 0.6
        assert np.array_equal(q, qt.numpy().ravel())
    assert fit["value_mse"] < fit["value_var"]
    # the buffer: the demonstrations as SAC stores its own transitions (raw observations and rewards)
    buf = model.replay_buffer
    rows = demos.n_steps // 2
    assert fit["buffer_transitions"] == demos.n_steps and buf.pos == rows
    obs = np.concatenate(demos.observations)
    np.testing.assert_array_equal(buf.observations[:rows].reshape(-1, obs.shape[1]), obs)
    np.testing.assert_array_equal(buf.actions[:rows].reshape(-1, 2), np.concatenate(demos.actions))
    np.testing.assert_array_equal(buf.rewards[:rows].ravel(), np.concatenate(demos.rewards).astype(np.float32))
    nxt = buf.next_observations[:rows].reshape(-1, obs.shape[1])
    ends = np.cumsum([len(r) for r in demos.rewards]) - 1
    inner = np.setdiff1d(np.arange(len(obs)), ends)
    np.testing.assert_array_equal(nxt[inner], obs[inner + 1])
    np.testing.assert_array_equal(nxt[ends], np.stack(demos.final_observations))
    done = buf.dones[:rows].ravel().astype(bool)
    assert np.array_equal(np.flatnonzero(done), ends) and buf.timeouts[:rows].ravel()[ends].all()
    # SAC trains from there: updates happen and keep the networks finite
    model.learn(100)
    assert model._n_updates > 0 and buf.pos > rows
    assert all(np.isfinite(p.detach().numpy()).all() for p in model.policy.parameters())


def test_sac_warm_started_run_through_train(tmp_path):
    """shockenv train with run.warm_start_controller for SAC: eval.json records the fit; a
    physically invalid spread and a memory-optimised buffer are refused, naming the setting."""
    from shockenv.agents import train

    config = _sac_config(**{"run.warm_start_controller": "hybrid", "run.warm_start_episodes": 2,
                            "run.warm_start_epochs": 3, "run.eval_freq": 0, "run.checkpoint_freq": 0})
    run_dir = train.run(config, tmp_path, progress_bar=False)
    warm = json.loads((run_dir / "eval.json").read_text())["training"]["warm_start"]
    assert warm["controller"] == "hybrid" and warm["samples"] == warm["buffer_transitions"] == 200
    demos = collect_demonstrations("skyhook", config.env_config(), episodes=1, seed=0)
    venv = MonoShockSB3VecEnv(2, config=config.env_config())
    model = algo_class("sac")(config.policy, venv, seed=0, **config.model_kwargs())
    with pytest.raises(ValueError, match="log_std"):
        warm_start_sac(model, venv, demos, epochs=1, log_std=-30.0)
    mem = algo_class("sac")(config.policy, venv, seed=0, optimize_memory_usage=True,
                            replay_buffer_kwargs={"handle_timeout_termination": False}, **config.model_kwargs())
    with pytest.raises(ValueError, match="optimize_memory_usage"):
        warm_start_sac(mem, venv, demos, epochs=1)
    assert 0 < SAC_ACTION_CLIP < 1


def test_noisy_demonstrations_keep_the_law_commands_and_replay():
    """With action noise the env gets the law's commands plus the noise (clipped to the action
    space, spread as asked where not clipped), the commands are kept apart and are what
    ``law_actions`` gives; replaying the noisy actions reproduces the episodes; a spread outside
    [0, 1] is refused by name."""
    env_cfg = _config().env_config()
    demos = collect_demonstrations("hybrid", env_cfg, episodes=2, seed=5, action_noise_std=0.2)
    actions, commands = np.concatenate(demos.actions), demos.law_actions
    assert commands.shape == actions.shape and np.all(np.abs(actions) <= 1.0)
    inner = np.abs(commands) < 0.4  # commands whose noise the clip at +-1 (3 sigma away) leaves whole
    assert inner.sum() > 50
    noise = (actions - commands)[inner]
    assert abs(noise.std() - 0.2) < 0.03 and abs(noise.mean()) < 0.04, (noise.mean(), noise.std())
    assert np.array_equal(actions, np.clip(actions, -1.0, 1.0)) and np.any(np.abs(actions) == 1.0)
    env = MonoShockEnv(config=env_cfg)
    obs, _ = env.reset(seed=6)
    for t, action in enumerate(demos.actions[1]):
        np.testing.assert_array_equal(obs, demos.observations[1][t])
        obs, reward, *_ = env.step(action)
        assert reward == demos.rewards[1][t]
    again = collect_demonstrations("hybrid", env_cfg, episodes=2, seed=5, action_noise_std=0.2)
    np.testing.assert_array_equal(np.concatenate(again.actions), actions)  # seeded
    clean = collect_demonstrations("hybrid", env_cfg, episodes=1, seed=5)
    assert not clean.commands and np.array_equal(clean.law_actions, clean.actions[0])
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match="action_noise_std"):
            collect_demonstrations("hybrid", env_cfg, episodes=1, seed=0, action_noise_std=bad)


def test_sac_td_phase_lowers_the_bellman_residual_and_holds_the_actor():
    """The critic-only TD phase after the Monte Carlo fit: the soft Bellman residual of the
    critics on the demonstrations (actor's next actions, deterministic) falls, the actor's
    parameters and the entropy weight do not move, the target critics trail the critics, and
    the actor is fitted to the law's commands, not to the noisy actions."""
    import torch as th

    # a small fixed entropy weight: the soft Bellman target is then the plain one measured below
    config = _sac_config(**{"hyperparams.gamma": 0.9, "hyperparams.ent_coef": 1e-4})
    env_cfg = config.env_config()
    demos = collect_demonstrations("skyhook", env_cfg, episodes=6, seed=0, action_noise_std=0.3)
    venv = VecNormalize(MonoShockSB3VecEnv(2, config=env_cfg), **config.vecnormalize_kwargs())

    def residual(model) -> float:
        buf, rows = model.replay_buffer, model.replay_buffer.pos
        obs = th.as_tensor(venv.normalize_obs(buf.observations[:rows].reshape(-1, buf.obs_shape[0])))
        nxt = th.as_tensor(venv.normalize_obs(buf.next_observations[:rows].reshape(-1, buf.obs_shape[0])))
        act = th.as_tensor(buf.actions[:rows].reshape(-1, 2))
        rew = th.as_tensor(buf.rewards[:rows].reshape(-1, 1))
        end = th.as_tensor((buf.dones[:rows] * (1 - buf.timeouts[:rows])).reshape(-1, 1))
        with th.no_grad():
            a_next = model.policy.actor(nxt, deterministic=True)
            target = rew + (1 - end) * model.gamma * th.min(*model.policy.critic(nxt, a_next))
            return float(sum(((q - target) ** 2).mean() for q in model.policy.critic(obs, act)))

    plain_venv = VecNormalize(MonoShockSB3VecEnv(2, config=env_cfg), **config.vecnormalize_kwargs())
    plain = algo_class("sac")(config.policy, plain_venv, seed=0, **config.model_kwargs())
    warm_start_sac(plain, plain_venv, demos, epochs=100, batch_size=128, seed=0)  # the statistics: venv's too
    model = algo_class("sac")(config.policy, venv, seed=0, **config.model_kwargs())
    fit = warm_start_sac(model, venv, demos, epochs=100, batch_size=128, seed=0, td_steps=1500)
    assert fit["td_steps"] == 1500 and np.isfinite(fit["td_loss"])
    for a, b in zip(plain.policy.actor.parameters(), model.policy.actor.parameters()):
        assert th.equal(a, b)  # the same fit, and the TD phase leaves the actor alone
    assert model.ent_coef_optimizer is None and float(model.ent_coef_tensor) == pytest.approx(1e-4)
    assert residual(model) < 0.75 * residual(plain), (residual(plain), residual(model))
    same = [th.equal(p, q) for p, q in zip(model.policy.critic.parameters(), model.policy.critic_target.parameters())]
    assert not all(same)  # Polyak: the targets trail
    # the actor's fit reads the commands only: with the noise taken out of the actions it is the same
    quiet = dataclasses.replace(demos, actions=list(demos.commands))
    quiet_venv = VecNormalize(MonoShockSB3VecEnv(2, config=env_cfg), **config.vecnormalize_kwargs())
    other = algo_class("sac")(config.policy, quiet_venv, seed=0, **config.model_kwargs())
    warm_start_sac(other, quiet_venv, quiet, epochs=100, batch_size=128, seed=0)
    for a, b in zip(plain.policy.actor.parameters(), other.policy.actor.parameters()):
        assert th.allclose(a, b, atol=1e-6)
    assert not all(th.equal(a, b) for a, b in zip(plain.policy.critic.parameters(), other.policy.critic.parameters()))
    with pytest.raises(ValueError, match="td_steps"):
        warm_start_sac(model, venv, demos, epochs=1, td_steps=-1)


def test_demonstration_regulariser_keeps_sac_near_the_law():
    """SAC from the same warm start, with and without the regulariser: the same number of SAC
    updates leave the actor closer to the law's commands with it; it steps only once SAC
    updates; a weight <= 0 and a PPO model are refused by name."""
    from shockenv.agents.warm_start import demonstration_regulariser

    config = _sac_config(**{"hyperparams.learning_rate": 3e-3})  # large steps: a drift within 300 updates
    env_cfg = config.env_config()
    demos = collect_demonstrations("skyhook", env_cfg, episodes=4, seed=0)
    obs = np.concatenate(demos.observations)

    def drift(bc_weight: float) -> tuple[float, object]:
        venv = VecNormalize(MonoShockSB3VecEnv(2, config=env_cfg), **config.vecnormalize_kwargs())
        model = algo_class("sac")(config.policy, venv, seed=0, **config.model_kwargs())
        warm_start_sac(model, venv, demos, epochs=100, batch_size=128, seed=0)
        before, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
        callback = demonstration_regulariser(demos, bc_weight, batch_size=128) if bc_weight else None
        model.learn(600, callback=callback)
        after, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
        assert model._n_updates >= 250
        return float(np.mean((after - demos.law_actions) ** 2) - np.mean((before - demos.law_actions) ** 2)), callback

    free, _ = drift(0.0)
    held, callback = drift(3.0)
    assert callback.loss is not None and np.isfinite(callback.loss)
    assert held < 0.5 * free and free > 0.0, (free, held)
    # before learning_starts SAC makes no update, and neither does the regulariser
    late = _sac_config(**{"hyperparams.learning_starts": 10_000})
    model = algo_class("sac")(late.policy, MonoShockSB3VecEnv(2, config=env_cfg), seed=0, **late.model_kwargs())
    idle = demonstration_regulariser(demos, 1.0)
    model.learn(200, callback=idle)
    assert model._n_updates == 0 and idle.loss is None
    with pytest.raises(ValueError, match="bc_weight"):
        demonstration_regulariser(demos, 0.0)
    with pytest.raises((ConfigError, ValueError), match="warm_start_bc_weight"):
        _config(**{"run.warm_start_controller": "hybrid", "run.warm_start_bc_weight": 1.0})
