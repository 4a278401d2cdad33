"""Warm start of a PPO or SAC policy from a classic controller (behaviour cloning, then RL).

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

SAC (:func:`warm_start_sac`) takes the same demonstrations and statistics, and

3'. fits the squashed Gaussian actor's pre-tanh mean to ``atanh`` of the controller's actions
   (clipped to +-0.995: a bang-bang law's +-1 has no finite pre-image), so that its
   deterministic action ``tanh(mean)`` is the controller's; the log standard deviation head is
   set to the constant ``log_std`` (small, not collapsed: SAC's entropy term must still see a
   spread). Both critics are fitted to ``Q(s, a_demo)`` = the same Monte Carlo returns as PPO's
   critic (each starting from the mean return: SAC's rewards are often unnormalised, and Adam's
   small steps would take long to cross the offset) and copied to the target critics;
4'. pre-fills the replay buffer with the demonstration transitions (raw observations and
   rewards, as SAC stores them: VecNormalize normalises them when sampling; each episode's last
   step done and flagged ``TimeLimit.truncated``, so SAC bootstraps through it, as for its own
   truncated episodes).

The Monte Carlo returns leave out SAC's entropy bonus (the soft value's ``-alpha log pi`` terms);
SAC's first updates add it. Set ``learning_starts`` low in a warm-started run: before it SAC
collects uniformly random actions and makes no update.

Three options serve SAC, whose actor follows its critics' slope in the action:

* ``action_noise_std`` (:func:`collect_demonstrations`): the controller's commands plus seeded
  Gaussian noise drive the demonstration episodes. Without it every demonstrated action is the
  law's, so the critics see no variation in the action and their slope ``dQ/da`` (what SAC's
  actor climbs) is whatever the network makes of it; with it they can learn which way is better.
  The actor (PPO's and SAC's) is still fitted to the law's own commands.
* ``td_steps`` (:func:`warm_start_sac`): after the Monte Carlo fit, that many soft Bellman updates
  of the critics alone (SAC's own critic loss and Polyak update, on the pre-filled replay
  buffer, the actor held fixed), so the critics agree with the cloned actor before the actor
  starts to follow them.
* ``bc_weight`` (:func:`demonstration_regulariser`, an SB3 callback): during SAC's training, after
  each of SAC's own updates, one step of the actor towards the law's commands on a minibatch of
  the demonstrations (TD3+BC's remedy for an actor that follows an untrained critic away from
  good demonstrations, Fujimoto & Gu 2021, as an alternating step). It has an Adam of its own
  at ``bc_weight`` times SAC's learning rate, so the weight is the size of the pull back to the
  law relative to SAC's step, whatever the scale of Q.

The policy that results is an ordinary SB3 policy of the observation alone: the controller is
not needed to run it.

The controller may also be a bound that reads the true state (``oracle``, ``oracle_preview``):
a privileged teacher. Its demonstrations are driven by what no car measures, but the actor is
fitted to its commands from the training env's observation, so a policy trained on a sensors
observation still reads the sensors alone (``configs/train/ppo_preview.yaml`` and
``ppo_sensors.yaml`` warm-start so). The fit is then the best the observation allows, not a copy:
where the sensors cannot tell what the teacher knows, the clone's error stays large and the RL
that follows has to make up for it. Observation rows that carry what the teacher reads, made
from the sensors, shrink that error: with the Wk filter's states and the previous step's rows
(``observation.sensor_wk``, ``sensor_previous``) the clone of ``oracle`` fell from 0.21 to 0.127.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.signal import lfilter

from shockenv.envs import MonoShockEnv

from .base import rollout
from .controllers import make_controller

__all__ = ["Demonstrations", "collect_demonstrations", "critic_td_updates", "demonstration_regulariser",
           "fill_replay_buffer", "warm_start_ppo", "warm_start_sac"]

#: actions are clipped to this magnitude before atanh (the SAC actor's pre-tanh mean)
SAC_ACTION_CLIP = 0.995


@dataclass(frozen=True)
class Demonstrations:
    """Per episode (list entries): raw observations (steps, obs), the actions the env was given
    (steps, act), rewards (steps,), the observation after the last step (obs,), and the
    controller's own commands (steps, act; the actions less any exploration noise, empty: the
    actions themselves). Every episode ends by truncation (MonoShock-v0 has no terminal state; a
    physics failure raises in the single env)."""

    observations: list[np.ndarray]
    actions: list[np.ndarray]
    rewards: list[np.ndarray]
    final_observations: list[np.ndarray] = field(default_factory=list)
    commands: list[np.ndarray] = field(default_factory=list)

    @property
    def law_actions(self) -> np.ndarray:
        """The controller's commands of every step (what the actor is fitted to)."""
        return np.concatenate(self.commands if self.commands else self.actions)

    @property
    def n_steps(self) -> int:
        return sum(len(r) for r in self.rewards)


class _Explored:
    """A controller whose commands get seeded Gaussian noise (clipped to the action space
    [-1, 1]); it keeps the commands of its episode, before the noise, in ``commands``."""

    def __init__(self, law, std: float, rng: np.random.Generator) -> None:
        self.law, self.std, self.rng = law, std, rng
        self.name, self.signals = law.name, law.signals
        self.commands: list[np.ndarray] = []

    def reset(self, env, dt_s: float) -> None:
        self.law.reset(env, dt_s)
        self.commands = []

    def act(self, obs, info) -> np.ndarray:
        command = np.asarray(self.law.act(obs, info), dtype=np.float32)
        self.commands.append(command)
        return np.clip(command + self.std * self.rng.standard_normal(command.shape), -1.0, 1.0).astype(np.float32)


def collect_demonstrations(controller_name: str, env_config, episodes: int, seed: int,
                           action_noise_std: float = 0.0) -> Demonstrations:
    """``episodes`` episodes of ``controller_name`` on roads drawn as in training (seeded by
    ``seed``); with ``action_noise_std`` > 0 the env gets the commands plus that much Gaussian
    noise (action units, seeded by ``seed`` too; see the module docstring)."""
    if episodes < 1:
        raise ValueError(f"episodes = {episodes!r}: must be >= 1")
    if not np.isfinite(action_noise_std) or not 0.0 <= action_noise_std <= 1.0:
        raise ValueError(f"action_noise_std = {action_noise_std!r}: must be within [0, 1] (action units)")
    env = MonoShockEnv(config=env_config)
    rng = np.random.default_rng([seed, 0x5EED])
    runs, finals, commands = [], [], []
    try:
        for k in range(episodes):
            law = make_controller(controller_name)
            driver = _Explored(law, action_noise_std, rng) if action_noise_std > 0 else law
            runs.append(rollout(env, driver, seed=seed + k))
            finals.append(np.asarray(env.core.observation(0), dtype=np.float32).copy())  # after the last step
            if action_noise_std > 0:
                commands.append(np.asarray(driver.commands, dtype=np.float32))
    finally:
        env.close()
    return Demonstrations([ep.observations.astype(np.float32) for ep in runs], [ep.actions for ep in runs],
                          [ep.rewards.astype(np.float64) for ep in runs], finals, commands)


def _running_return(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """``R_t = r_t + gamma R_(t-1)``: the discounted sum of past rewards VecNormalize keeps."""
    return lfilter([1.0], [1.0, -gamma], rewards)


def _return_to_go(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """``G_t = r_t + gamma G_(t+1)``, zero after the last step."""
    return _running_return(rewards[::-1], gamma)[::-1]


def _normalised_targets(venv, demos: Demonstrations, gamma: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Set ``venv``'s VecNormalize statistics from ``demos`` (if it is one); return the
    normalised observations, the discounted Monte Carlo returns of the (normalised) rewards and
    the mask of the steps whose return is whole (its horizon, where gamma^k falls below 1 %,
    ends inside the episode)."""
    from stable_baselines3.common.vec_env import VecNormalize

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
    return obs, np.concatenate(values), np.concatenate(keep)


def _fit_minibatches(policy, optimiser, batch_loss, n: int, *, epochs: int, batch_size: int, seed: int) -> None:
    """``epochs`` passes over ``n`` samples in shuffled minibatches (seeded), one optimiser step on
    ``batch_loss(indices)`` each, with ``policy`` in training mode meanwhile."""
    import torch as th

    rng = np.random.default_rng(seed)
    policy.set_training_mode(True)
    for _ in range(epochs):
        for idx in np.array_split(rng.permutation(n), max(n // batch_size, 1)):
            loss = batch_loss(th.as_tensor(idx, device=policy.device))
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
    policy.set_training_mode(False)


def warm_start_ppo(model, venv, demos: Demonstrations, *, epochs: int, batch_size: int = 1024,
                   learning_rate: float = 1e-3, seed: int = 0) -> dict[str, float]:
    """Fit ``model``'s (SB3 PPO) actor mean and critic to ``demos``; ``venv`` is the training
    env, a ``VecNormalize`` whose statistics are set from ``demos`` first (or any other VecEnv,
    when not normalising). Returns the final mean squared errors of action and value (the
    critic is left as it is, and its error ``None``, if every episode is shorter than the
    discount horizon: no step then has a return to fit)."""
    import torch as th

    if epochs < 1:
        raise ValueError(f"epochs = {epochs!r}: must be >= 1")
    gamma = float(model.gamma)
    obs, values, keep = _normalised_targets(venv, demos, gamma)
    fit_values = bool(keep.any())
    actions = demos.law_actions

    policy = model.policy
    device = policy.device
    t_obs = th.as_tensor(obs, dtype=th.float32, device=device)
    t_act = th.as_tensor(actions, dtype=th.float32, device=device)
    t_val = th.as_tensor(values, dtype=th.float32, device=device)
    t_keep = th.as_tensor(keep, dtype=th.float32, device=device)
    params = [p for name, p in policy.named_parameters() if name != "log_std"]
    optimiser = th.optim.Adam(params, lr=learning_rate)

    def batch_loss(i):
        loss = ((policy.get_distribution(t_obs[i]).distribution.mean - t_act[i]) ** 2).mean()
        if fit_values:
            v = policy.predict_values(t_obs[i]).flatten()
            w = t_keep[i]
            loss = loss + (w * (v - t_val[i]) ** 2).sum() / w.sum().clamp(min=1.0)
        return loss

    _fit_minibatches(policy, optimiser, batch_loss, len(t_obs), epochs=epochs, batch_size=batch_size, seed=seed)
    with th.no_grad():
        mean = policy.get_distribution(t_obs).distribution.mean
        act_mse = float(((mean - t_act) ** 2).mean())
        val_mse = val_var = None
        if fit_values:
            v = policy.predict_values(t_obs).flatten()
            val_mse = float(((v - t_val) ** 2 * t_keep).sum() / t_keep.sum())
            val_var = float(values[keep].var())
    return {"action_mse": act_mse, "value_mse": val_mse, "value_var": val_var, "samples": len(t_obs)}


def fill_replay_buffer(buffer, demos: Demonstrations, n_envs: int) -> int:
    """Add ``demos``' transitions to an SB3 ``ReplayBuffer`` as SAC's own collection would:
    raw observations, next observations and rewards, each episode's last step done with
    ``TimeLimit.truncated`` (bootstrapped, not terminal). The buffer takes ``n_envs``
    transitions per row, so the transitions are added ``n_envs`` at a time in time order and the
    remainder (fewer than ``n_envs``) is left out. Returns the number of transitions added."""
    if not demos.final_observations or len(demos.final_observations) != len(demos.observations):
        raise ValueError("demos.final_observations: one per episode is needed for next observations "
                         "(collect the demonstrations with collect_demonstrations)")
    if getattr(buffer, "optimize_memory_usage", False):
        raise ValueError("replay_buffer_kwargs.optimize_memory_usage = True: the demonstrations' next observations "
                         "cannot be stored (one array holds obs and next obs); use the default buffer")
    obs = np.concatenate(demos.observations)
    next_obs = np.concatenate([np.concatenate([o[1:], f[None]]) for o, f in zip(demos.observations,
                                                                              demos.final_observations)])
    actions = np.concatenate(demos.actions).astype(np.float32)
    rewards = np.concatenate(demos.rewards).astype(np.float32)
    dones = np.concatenate([np.arange(len(r)) == len(r) - 1 for r in demos.rewards])
    rows = len(obs) // n_envs
    capacity = buffer.buffer_size  # rows of n_envs transitions
    if rows > capacity:
        raise ValueError(f"buffer_size: the replay buffer holds {capacity * n_envs} transitions, the demonstrations "
                         f"have {len(obs)}; raise buffer_size or use fewer warm_start_episodes")
    for j in range(rows):
        i = slice(j * n_envs, (j + 1) * n_envs)
        infos = [{"TimeLimit.truncated": True} if d else {} for d in dones[i]]
        buffer.add(obs[i], next_obs[i], actions[i], rewards[i], dones[i].astype(np.float32), infos)
    return rows * n_envs


def _sac_clone_targets(policy, demos: Demonstrations) -> tuple[np.ndarray, np.ndarray]:
    """The law's commands in SAC's [-1, 1] and the pre-tanh means that give them (clipped to
    ``SAC_ACTION_CLIP``: a bang-bang law's +-1 has no finite pre-image)."""
    commands = policy.scale_action(demos.law_actions.astype(np.float32))
    return commands, np.arctanh(np.clip(commands, -SAC_ACTION_CLIP, SAC_ACTION_CLIP))


def _sac_clone_loss(actor, obs, pre_tanh):
    """Mean squared distance of the SAC actor's pre-tanh mean at ``obs`` from ``pre_tanh`` (tensors)."""
    mean, _, _ = actor.get_action_dist_params(obs)
    return ((mean - pre_tanh) ** 2).mean()


def warm_start_sac(model, venv, demos: Demonstrations, *, epochs: int, batch_size: int = 1024,
                   learning_rate: float = 1e-3, log_std: float = -1.5, td_steps: int = 0,
                   seed: int = 0) -> dict[str, float]:
    """Fit ``model``'s (SB3 SAC) actor and both critics to ``demos``, copy the critics to the
    target critics and pre-fill the replay buffer (see the module docstring). ``venv``: the
    training env, a ``VecNormalize`` whose statistics are set from ``demos`` first (or any other
    VecEnv). ``log_std``: the constant the log standard deviation head is set to (pre-tanh; -1.5
    is a spread of about +-0.2 around the demonstrated command). ``td_steps``: soft Bellman
    updates of the critics alone after the fit (:func:`critic_td_updates`). Returns the final
    mean squared errors of the deterministic action (against the law's commands) and of the
    critics' Q (``None`` when no step has a whole return, as for PPO), the returns' variance,
    the samples, the transitions in the buffer and the last TD loss (``None`` without TD)."""
    import torch as th

    if epochs < 1:
        raise ValueError(f"epochs = {epochs!r}: must be >= 1")
    if not np.isfinite(log_std) or not -5.0 <= log_std <= 1.0:
        raise ValueError(f"log_std = {log_std!r}: must be within [-5, 1] (a collapsed or exploding spread)")
    if td_steps < 0:
        raise ValueError(f"td_steps = {td_steps!r}: must be >= 0")
    policy = model.policy
    actor, critic = policy.actor, policy.critic
    if actor.use_sde:
        raise ValueError("use_sde = True: the SAC warm start fits the unstructured squashed Gaussian (use_sde false)")
    gamma = float(model.gamma)
    obs, values, keep = _normalised_targets(venv, demos, gamma)
    fit_values = bool(keep.any())
    actions = policy.scale_action(np.concatenate(demos.actions).astype(np.float32))  # to SAC's [-1, 1]
    commands, pre_tanh = _sac_clone_targets(policy, demos)

    device = policy.device
    t_obs = th.as_tensor(obs, dtype=th.float32, device=device)
    t_act = th.as_tensor(actions, dtype=th.float32, device=device)
    t_cmd = th.as_tensor(commands, dtype=th.float32, device=device)
    t_pre = th.as_tensor(pre_tanh, dtype=th.float32, device=device)
    t_val = th.as_tensor(values, dtype=th.float32, device=device)[:, None]
    t_keep = th.as_tensor(keep, dtype=th.float32, device=device)[:, None]
    with th.no_grad():  # a state-independent spread: SAC then learns its own
        actor.log_std.weight.zero_()
        actor.log_std.bias.fill_(log_std)
        if fit_values:  # each Q starts at the mean return: Adam's small steps need not cross an unnormalised offset
            for q_net in critic.q_networks:
                q_net[-1].bias.fill_(float(values[keep].mean()))
    actor_params = [p for name, p in actor.named_parameters() if not name.startswith("log_std.")]
    critic_params = [p for name, p in critic.named_parameters()
                     if not (policy.share_features_extractor and "features_extractor" in name)]
    optimiser = th.optim.Adam([{"params": actor_params}, {"params": critic_params}], lr=learning_rate)

    def batch_loss(i):
        loss = _sac_clone_loss(actor, t_obs[i], t_pre[i])
        if fit_values:
            w = t_keep[i]
            for q in critic(t_obs[i], t_act[i]):
                loss = loss + (w * (q - t_val[i]) ** 2).sum() / w.sum().clamp(min=1.0)
        return loss

    _fit_minibatches(policy, optimiser, batch_loss, len(t_obs), epochs=epochs, batch_size=batch_size, seed=seed)
    policy.critic_target.load_state_dict(critic.state_dict())
    stored = fill_replay_buffer(model.replay_buffer, demos, model.n_envs)
    td_loss = critic_td_updates(model, td_steps) if td_steps else None
    with th.no_grad():
        deterministic = actor(t_obs, deterministic=True)
        act_mse = float(((deterministic - t_cmd) ** 2).mean())
        val_mse = val_var = None
        if fit_values:
            qs = critic(t_obs, t_act)
            val_mse = float(np.mean([float(((q - t_val) ** 2 * t_keep).sum() / t_keep.sum()) for q in qs]))
            val_var = float(values[keep].var())
    return {"action_mse": act_mse, "value_mse": val_mse, "value_var": val_var, "samples": len(t_obs),
            "buffer_transitions": int(stored), "log_std": float(log_std), "td_steps": int(td_steps),
            "td_loss": td_loss}


def critic_td_updates(model, steps: int) -> float:
    """``steps`` updates of an SB3 SAC ``model``'s critics alone: SAC's soft Bellman loss on
    minibatches of its replay buffer (``model.batch_size``, normalised by its VecNormalize as
    SAC samples them), the target ``r + gamma (1 - done) (min Q'(s', a') - alpha log pi(a'|s'))``
    with ``a'`` drawn from the current actor, then the Polyak update of the target critics
    (``model.tau``, every ``model.target_update_interval`` updates). The actor and the entropy
    weight are left as they are. Minibatches and the actor's samples come from numpy's and
    torch's global generators, which SB3 seeds with the model. Returns the mean critic loss of
    the last 100 updates."""
    import torch as th
    from stable_baselines3.common.utils import polyak_update

    if steps < 1:
        raise ValueError(f"steps = {steps!r}: must be >= 1")
    policy = model.policy
    actor, critic, target = policy.actor, policy.critic, policy.critic_target
    if model.ent_coef_optimizer is not None:
        alpha = th.exp(model.log_ent_coef.detach())
    else:
        alpha = model.ent_coef_tensor
    losses = []
    policy.set_training_mode(True)
    for k in range(steps):
        data = model.replay_buffer.sample(model.batch_size, env=model._vec_normalize_env)
        discounts = data.discounts if getattr(data, "discounts", None) is not None else model.gamma
        with th.no_grad():
            next_actions, next_log_prob = actor.action_log_prob(data.next_observations)
            next_q = th.min(th.cat(target(data.next_observations, next_actions), dim=1), dim=1, keepdim=True)[0]
            next_q = next_q - alpha * next_log_prob.reshape(-1, 1)
            target_q = data.rewards + (1 - data.dones) * discounts * next_q
        loss = 0.5 * sum(th.nn.functional.mse_loss(q, target_q) for q in critic(data.observations, data.actions))
        critic.optimizer.zero_grad()
        loss.backward()
        critic.optimizer.step()
        if k % model.target_update_interval == 0:
            polyak_update(critic.parameters(), target.parameters(), model.tau)
            polyak_update(model.batch_norm_stats, model.batch_norm_stats_target, 1.0)
        losses.append(float(loss.detach()))
    policy.set_training_mode(False)
    return float(np.mean(losses[-100:]))


def demonstration_regulariser(demos: Demonstrations, weight: float, *, batch_size: int = 256, seed: int = 0):
    """A :class:`DemonstrationRegulariser` (an SB3 callback; ``stable_baselines3`` imported here)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class DemonstrationRegulariser(BaseCallback):
        """After each rollout of an SB3 SAC run (one ``train`` call per rollout), one Adam step of
        the actor's pre-tanh mean towards ``atanh`` of the law's commands on a seeded minibatch of
        ``demos`` (observations normalised by the run's VecNormalize as they are now), at
        ``weight`` times SAC's current learning rate (see the module docstring). Steps start
        with SAC's own updates (after ``learning_starts``). ``self.loss``: the last step's loss."""

        def __init__(self) -> None:
            super().__init__()
            if not np.isfinite(weight) or weight <= 0.0:
                raise ValueError(f"bc_weight = {weight!r}: must be > 0 (leave the regulariser out for none)")
            self.obs = np.concatenate(demos.observations)
            self.pre_tanh = None  # the clone's targets, from the model's action space (training start)
            self.rng = np.random.default_rng([seed, 0xBC])
            self.optimiser = None
            self.loss = None

        def _on_training_start(self) -> None:
            import torch as th

            if not hasattr(self.model, "replay_buffer") or not hasattr(self.model.policy, "actor"):
                raise ValueError("DemonstrationRegulariser: the model must be SB3 SAC (an actor with a pre-tanh mean)")
            actor = self.model.policy.actor
            _, self.pre_tanh = _sac_clone_targets(self.model.policy, demos)
            params = [p for n, p in actor.named_parameters() if not n.startswith("log_std.")]
            self.optimiser = th.optim.Adam(params, lr=1.0)  # lr set at each step

        def _on_step(self) -> bool:
            return True

        def _on_rollout_end(self) -> None:
            import torch as th

            model = self.model
            if model.num_timesteps <= model.learning_starts:
                return
            lr = weight * model.lr_schedule(model._current_progress_remaining)
            for g in self.optimiser.param_groups:
                g["lr"] = lr
            idx = self.rng.integers(0, len(self.obs), batch_size)
            norm = model._vec_normalize_env
            obs = self.obs[idx] if norm is None else norm.normalize_obs(self.obs[idx])
            device = model.policy.device
            loss = _sac_clone_loss(model.policy.actor, th.as_tensor(obs, dtype=th.float32, device=device),
                                   th.as_tensor(self.pre_tanh[idx], device=device))
            self.optimiser.zero_grad()
            loss.backward()
            self.optimiser.step()
            self.loss = float(loss.detach())

    return DemonstrationRegulariser()
