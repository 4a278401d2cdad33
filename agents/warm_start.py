"""Warm start of a PPO policy from a classic controller (behaviour cloning, then PPO).

From scratch, PPO on MonoShock-v0 settles on "a softer damper with some switching": a local
optimum that the hybrid law beats on PPO's own reward. A warm start puts the policy next to
the controller first, and PPO then improves on it:

1. the controller (e.g. ``hybrid``, on its estimated velocities) drives ``episodes`` episodes
   of the training env (its roads, reward and fidelity), recording observations, its actions
   and the rewards;
2. ``VecNormalize``'s observation statistics and return scale are taken from these episodes,
   as if they had been collected by the training env itself;
3. the actor's mean is fitted to the controller's actions and the critic to the discounted
   normalised returns (Monte Carlo, steps whose horizon runs past the episode's end left out),
   by Adam on minibatches;
4. PPO starts from there; the log standard deviation keeps its ``log_std_init``.

The policy that results is an ordinary SB3 policy of the observation alone: the controller is
not needed to run it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter

from shockenv.envs import MonoShockEnv

from .base import rollout
from .controllers import make_controller

__all__ = ["Demonstrations", "collect_demonstrations", "warm_start_ppo"]


@dataclass(frozen=True)
class Demonstrations:
    """Per episode (list entries): raw observations (steps, obs), actions (steps, act), rewards (steps,)."""

    observations: list[np.ndarray]
    actions: list[np.ndarray]
    rewards: list[np.ndarray]

    @property
    def n_steps(self) -> int:
        return sum(len(r) for r in self.rewards)


def collect_demonstrations(controller_name: str, env_config, episodes: int, seed: int) -> Demonstrations:
    """``episodes`` episodes of ``controller_name`` on roads drawn as in training (seeded by ``seed``)."""
    if episodes < 1:
        raise ValueError(f"episodes = {episodes!r}: must be >= 1")
    env = MonoShockEnv(config=env_config)
    try:
        runs = [rollout(env, make_controller(controller_name), seed=seed + k) for k in range(episodes)]
    finally:
        env.close()
    return Demonstrations([ep.observations.astype(np.float32) for ep in runs], [ep.actions for ep in runs],
                          [ep.rewards.astype(np.float64) for ep in runs])


def _running_return(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """``R_t = r_t + gamma R_(t-1)``: the discounted sum of past rewards VecNormalize keeps."""
    return lfilter([1.0], [1.0, -gamma], rewards)


def _return_to_go(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """``G_t = r_t + gamma G_(t+1)``, zero after the last step."""
    return _running_return(rewards[::-1], gamma)[::-1]


def warm_start_ppo(model, venv, demos: Demonstrations, *, epochs: int, batch_size: int = 1024,
                   learning_rate: float = 1e-3, seed: int = 0) -> dict[str, float]:
    """Fit ``model``'s (SB3 PPO) actor mean and critic to ``demos``; ``venv`` is the training
    env, a ``VecNormalize`` whose statistics are set from ``demos`` first (or any other VecEnv,
    when not normalising). Returns the final mean squared errors of action and value (the
    critic is left as it is, and its error ``None``, if every episode is shorter than the
    discount horizon: no step then has a return to fit)."""
    import torch as th
    from stable_baselines3.common.vec_env import VecNormalize

    if epochs < 1:
        raise ValueError(f"epochs = {epochs!r}: must be >= 1")
    gamma = float(model.gamma)
    obs = np.concatenate(demos.observations)
    norm = venv if isinstance(venv, VecNormalize) else None
    rewards = [r.copy() for r in demos.rewards]
    if norm is not None:
        if norm.norm_obs:
            norm.obs_rms.update(obs)
        if norm.norm_reward:
            # VecNormalize scales rewards by the spread of the running discounted return
            norm.ret_rms.update(np.concatenate([_running_return(r, gamma) for r in rewards]))
            rewards = [norm.normalize_reward(r) for r in rewards]
        obs = norm.normalize_obs(obs)
    horizon = int(np.ceil(np.log(0.01) / np.log(gamma))) if gamma < 1 else 0
    values, keep = [], []
    for r in rewards:
        values.append(_return_to_go(r, gamma))
        k = np.zeros(len(r), dtype=bool)
        k[:max(len(r) - horizon, 0)] = True  # the return of the last steps is cut by the episode's end
        keep.append(k)
    values, keep = np.concatenate(values), np.concatenate(keep)
    fit_values = bool(keep.any())
    actions = np.concatenate(demos.actions)

    policy = model.policy
    device = policy.device
    t_obs = th.as_tensor(obs, dtype=th.float32, device=device)
    t_act = th.as_tensor(actions, dtype=th.float32, device=device)
    t_val = th.as_tensor(values, dtype=th.float32, device=device)
    t_keep = th.as_tensor(keep, dtype=th.float32, device=device)
    params = [p for name, p in policy.named_parameters() if name != "log_std"]
    optimiser = th.optim.Adam(params, lr=learning_rate)
    rng = np.random.default_rng(seed)
    n = len(t_obs)
    policy.set_training_mode(True)
    for _ in range(epochs):
        for idx in np.array_split(rng.permutation(n), max(n // batch_size, 1)):
            i = th.as_tensor(idx, device=device)
            dist = policy.get_distribution(t_obs[i])
            act_loss = ((dist.distribution.mean - t_act[i]) ** 2).mean()
            loss = act_loss
            if fit_values:
                v = policy.predict_values(t_obs[i]).flatten()
                w = t_keep[i]
                loss = loss + (w * (v - t_val[i]) ** 2).sum() / w.sum().clamp(min=1.0)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
    policy.set_training_mode(False)
    with th.no_grad():
        mean = policy.get_distribution(t_obs).distribution.mean
        act_mse = float(((mean - t_act) ** 2).mean())
        val_mse = val_var = None
        if fit_values:
            v = policy.predict_values(t_obs).flatten()
            val_mse = float(((v - t_val) ** 2 * t_keep).sum() / t_keep.sum())
            val_var = float(values[keep].var())
    return {"action_mse": act_mse, "value_mse": val_mse, "value_var": val_var, "samples": int(n)}
