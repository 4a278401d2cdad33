"""Residual policies: a learned correction on top of a classic law's command.

With ``training.residual_controller`` set (a controller name, e.g. ``mixed_sh_add``), the action
the agent chooses is not sent to the valves as it is: the car gets

    clip(law's action + residual_scale x agent's action, -1, 1)

(residual reinforcement learning: Johannink et al., "Residual Reinforcement Learning for Robot
Control", ICRA 2019; Silver et al., "Residual Policy Learning", 2018). An agent whose actions are
zero drives exactly the law, so training starts at the law itself rather than at a cloned copy
of it (the warm start's fit leaves an error), and every change the agent makes is a deviation
the reward has to pay for. The law reads the same measurable signals as in the benchmark
(``info["sensors"]``, through ``agents.base``'s env view: the configuration and spaces only).

* :func:`residual_vec_env` composes an SB3 ``VecEnv`` of MonoShock-v0 cars with one law per car
  (training, the EvalCallback's roads; ``stable_baselines3`` is imported there);
* :class:`ResidualLaw` is the same composition for one car, used by the trained policy's
  ``SB3Controller`` (``agents.sb3_policy``) when it is evaluated.
"""

from __future__ import annotations

import copy
import functools
import types
from typing import Any

import numpy as np

from .base import EnvView, SignalView, declared_signals, readable_info, with_sensors

__all__ = ["ResidualLaw", "check_residual_scale", "residual_vec_env"]


def check_residual_scale(scale: Any, where: str = "residual_scale") -> float:
    """The residual's scale, checked: a finite number in (0, 2] (2 lets the agent reach either
    end of the action range from any command of the law)."""
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not 0.0 < scale <= 2.0:
        raise ValueError(f"{where} = {scale!r}: must be a number within (0, 2] (action units)")
    return float(scale)


class ResidualLaw:
    """One car's classic law and the residual's scale: ``reset`` starts the law's episode,
    ``command(agent_action, info)`` is what the car gets for the agent's action."""

    def __init__(self, controller: str, scale: float) -> None:
        from .controllers import make_controller

        self.controller = controller
        self.scale = check_residual_scale(scale)
        self.law = make_controller(controller)
        self.signals = declared_signals(self.law)
        if "oracle" in self.signals:
            raise ValueError(f"residual_controller = {controller!r}: reads {self.signals}; a residual law must read "
                             "measurable signals (accelerometers, ride height, pressures, valve positions, preview)")
        self._allowed = readable_info(self.signals)
        self._who = f"residual law {controller!r}"

    def reset(self, env: Any, dt_s: float) -> None:
        self.law.reset(env, dt_s)

    def command(self, agent_action: np.ndarray, info: Any, obs: Any = None) -> np.ndarray:
        """The valve action for ``agent_action``, the law reading ``info`` (an env info, or
        ``rollout``'s view of one: the law sees only its own signals) and, if it reads the road
        preview, the env's (unnormalised) observation ``obs``."""
        if "sensors" not in info:
            info = with_sensors(info)
        law = np.asarray(self.law.act(obs, SignalView(info, self._allowed, self._who)), dtype=np.float64)
        return np.clip(law + self.scale * np.asarray(agent_action, dtype=np.float64), -1.0, 1.0)

    def __deepcopy__(self, memo: dict) -> ResidualLaw:
        out = copy.copy(self)
        out.law = copy.deepcopy(self.law, memo)  # the law's estimator state is per episode
        return out


def residual_vec_env(venv: Any, controller: str, scale: float) -> Any:
    """``venv`` (a ``MonoShockSB3VecEnv``, not normalised) as a ``ResidualVecEnv``: its actions
    are residuals on ``controller``'s commands (see the module docstring)."""
    return _residual_vec_env_class()(venv, controller, scale)


@functools.cache
def _residual_vec_env_class() -> type:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvWrapper

    class ResidualVecEnv(VecEnvWrapper):
        """``venv`` (a ``MonoShockSB3VecEnv``, not normalised) whose actions are residuals on
        ``controller``'s commands, one law per car, each restarted with its car's episode.

        The law sees each car's info after the step (after an automatic reset: the new episode's
        reset info) and decides the command the next action corrects, as in ``rollout``.
        """

        def __init__(self, venv: VecEnv, controller: str, scale: float) -> None:
            super().__init__(venv)
            core = getattr(venv, "core", None)
            if core is None:
                raise TypeError(f"ResidualVecEnv wraps a MonoShockSB3VecEnv, got {type(venv).__name__}")
            self.laws = [ResidualLaw(controller, scale) for _ in range(self.num_envs)]
            config = core.config
            view = types.SimpleNamespace(  # what rollout's EnvView opens of a MonoShockEnv
                config=config, action_space=venv.action_space, observation_space=venv.observation_space,
                observation_labels=core.obs_labels, nominal_action=core.nominal_action)
            self._env_view = EnvView(view, f"residual law {controller!r}")
            self._dt_s = 1.0 / config.control_rate_hz
            self._infos: list[dict] = [{} for _ in range(self.num_envs)]
            self._obs = np.zeros((self.num_envs, *venv.observation_space.shape), dtype=np.float32)
            self.last_commands = np.zeros((self.num_envs, venv.action_space.shape[0]))  # what the cars got last

        def _start(self, i: int, info: dict) -> None:
            self.laws[i].reset(self._env_view, self._dt_s)
            self._infos[i] = info

        def reset(self) -> np.ndarray:
            obs = self.venv.reset()
            self._obs[:] = obs
            self.reset_infos = list(self.venv.reset_infos)
            for i in range(self.num_envs):
                self._start(i, self.reset_infos[i])
            return obs

        def step_async(self, actions: np.ndarray) -> None:
            agent = np.asarray(actions, dtype=np.float64).reshape(self.last_commands.shape)
            for i, law in enumerate(self.laws):
                info = self._infos[i]
                self.last_commands[i] = law.command(agent[i], info, self._obs[i])
            self.venv.step_async(self.last_commands.copy())

        def step_wait(self):
            obs, rewards, dones, infos = self.venv.step_wait()
            self._obs[:] = obs  # a finished car's is its next episode's first (SB3's autoreset)
            for i in range(self.num_envs):
                if dones[i]:  # the car starts its next episode: so does its law
                    self.reset_infos[i] = self.venv.reset_infos[i]
                    self._start(i, self.venv.reset_infos[i])
                else:
                    self._infos[i] = infos[i]
            return obs, rewards, dones, infos

    return ResidualVecEnv
