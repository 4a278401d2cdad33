"""Stable-Baselines3 ``VecEnv`` over the batched MonoShock-v0 (needs the ``train`` extra).

SB3 has no adapter for ``gymnasium.vector.VectorEnv``; this one steps all cars in one
compiled call and follows SB3's conventions: a finished episode is reset within the same
step, its last observation kept in ``info["terminal_observation"]`` and
``info["TimeLimit.truncated"] = True`` (MonoShock-v0 episodes only truncate). A car whose
physics fails is flagged (``info["physics_failure"]``, ``info["failure_reason"]``) and
truncated in the same way, its terminal observation that of its last good step; the other
cars step on (see ``MonoShockVectorEnv``).

>>> from stable_baselines3 import PPO
>>> from shockenv.envs.sb3 import MonoShockSB3VecEnv
>>> venv = MonoShockSB3VecEnv(num_envs=8, fidelity="reduced")
>>> model = PPO("MlpPolicy", venv)  # doctest: +SKIP
"""

from __future__ import annotations

from typing import Any, Sequence

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from .monoshock import check_action, frame_data
from .vector import MonoShockVectorEnv


class MonoShockSB3VecEnv(VecEnv):
    """``num_envs`` MonoShock-v0 cars as an SB3 ``VecEnv``; keyword arguments as for the env."""

    def __init__(self, num_envs: int = 1, **env_kwargs: Any) -> None:
        self.venv = MonoShockVectorEnv(num_envs, **env_kwargs)
        self.core = self.venv.core
        super().__init__(self.venv.num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._actions = np.zeros((self.num_envs, self.core.n_act))
        self._all = np.ones(self.num_envs, dtype=bool)

    # --- SB3 VecEnv API -------------------------------------------------------------------
    def reset(self):
        for i in range(self.num_envs):
            rng = self.venv._rng(i, self._seeds[i])
            self.core.reset_car(i, rng, self._options[i] or None)
            self.reset_infos[i] = self.core.info(i)
        self._reset_seeds()
        self._reset_options()
        return self.core.observations()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = check_action(actions, (self.num_envs, self.core.n_act), "actions")

    def step_wait(self):
        core = self.core
        rewards, dones = core.step(self._actions, self._all)
        obs = core.observations()
        infos = core.car_infos()
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = obs[i].copy()
            infos[i]["TimeLimit.truncated"] = True
            core.reset_car(int(i), self.venv._rng(int(i), None), None)
            self.reset_infos[i] = core.info(int(i))
            obs[i] = core.observation(int(i))
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self.venv, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(f"cannot set {attr_name!r}: the cars of a MonoShockSB3VecEnv share one configuration")

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        method = getattr(self.venv, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.venv.render_mode != "rgb_array":
            return [None for _ in range(self.num_envs)]
        from .render import Renderer
        renderer = Renderer(640, 480)
        try:
            return [renderer.draw(frame_data(self.core, i)) for i in range(self.num_envs)]
        finally:
            renderer.close()
