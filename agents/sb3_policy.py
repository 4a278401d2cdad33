"""A trained Stable-Baselines3 policy as a ``Controller``, and loading a training run directory.

>>> from shockenv.agents.sb3_policy import load_run
>>> from shockenv.agents import rollout
>>> ctrl = load_run("runs/sac_20250101-120000_s0")  # doctest: +SKIP
>>> shipped = load_run("ppo")                         # the shipped policy  # doctest: +SKIP
>>> env = ctrl.make_env()                             # doctest: +SKIP
>>> episode = rollout(env, ctrl, seed=0, options={"road_class": "C", "speed_mps": 20.0, "road_seed": 2})
... # doctest: +SKIP

A run directory (``scripts/train.py``) holds ``model.zip``, ``vecnormalize.pkl`` (the
observation statistics; absent if the run did not normalise) and ``config.yaml`` (the
resolved ``TrainConfig`` under ``train`` and the ``EnvConfig`` under ``env``).
``stable_baselines3`` (and torch) are imported only inside the functions that need them.
"""

from __future__ import annotations

import copy
import pickle
from pathlib import Path
from typing import Any

import numpy as np

from shockenv.config import ConfigError
from shockenv.resources import policy_dir

__all__ = ["MODEL_FILE", "VECNORMALIZE_FILE", "CONFIG_FILE", "RunFileError", "SB3Controller", "load_run",
           "load_run_config", "resolve_run_dir"]

MODEL_FILE = "model.zip"
VECNORMALIZE_FILE = "vecnormalize.pkl"
CONFIG_FILE = "config.yaml"


class RunFileError(ConfigError):
    """A file of a training run directory is missing, truncated or not what it should be; the
    message names the file."""


class SB3Controller:
    """A Stable-Baselines3 model acting through the ``Controller`` protocol.

    ``act`` normalises the observation with the training run's ``VecNormalize`` statistics
    (frozen: no updates) and returns ``model.predict(obs, deterministic=...)``. The policy
    reads the env's observation vector, not ``info["sensors"]``: what it sees is set by the
    env's ``obs_mode`` it was trained with (``env_config``), and so are its ``signals``. The model is stateless between
    steps (MLP policy), so copies share it; a controller loaded with :func:`load_run` pickles
    as a reference to its run directory (for process-pool benchmarks). A run trained as a
    residual (``training.residual_controller``) acts as its law plus the scaled model action
    (``agents.residual``), and declares its law's signals too.
    """

    def __init__(self, model: Any, vecnormalize: Any = None, name: str = "sb3", deterministic: bool = True, *,
                 env_config: Any = None, train_config: Any = None, run_dir: str | Path | None = None,
                 checkpoint: str = MODEL_FILE, residual: Any = None) -> None:
        self.model = model
        self.residual = residual  # agents.residual.ResidualLaw: the model's actions correct its law's
        self.vecnormalize = vecnormalize
        self.name = name
        self.deterministic = deterministic
        self.env_config = env_config
        self.train_config = train_config
        self.run_dir = None if run_dir is None else Path(run_dir)
        self.checkpoint = checkpoint  # normalize_obs only reads the statistics: they never change here

    # ---- Controller protocol
    @property
    def signals(self) -> tuple[str, ...]:
        """The signals of the observation it was trained on (``shockenv.envs.observation.obs_signals``):
        ``("oracle",)`` for ``obs_mode="full"`` (true velocities) and for an unknown env config."""
        if self.env_config is None:
            return ("oracle",)
        from shockenv.envs.observation import obs_signals

        from .base import SIGNALS

        own = obs_signals(self.env_config)
        if self.residual is None:
            return own
        return tuple(s for s in SIGNALS if s in own or s in self.residual.signals)  # and its law's

    def reset(self, env: Any, dt_s: float) -> None:
        obs_shape = tuple(env.observation_space.shape)
        act_shape = tuple(env.action_space.shape)
        want_obs = tuple(self.model.observation_space.shape)
        want_act = tuple(self.model.action_space.shape)
        if obs_shape != want_obs or act_shape != want_act:
            raise ValueError(f"{self.name}: the env has observations {obs_shape} and actions {act_shape}, the policy "
                             f"was trained on {want_obs} and {want_act} (use the run's env config: make_env())")
        if self.residual is not None:
            self.residual.reset(env, dt_s)

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        o = np.asarray(obs, dtype=np.float32)
        if self.vecnormalize is not None:
            o = self.vecnormalize.normalize_obs(o).astype(np.float32)
        action, _ = self.model.predict(o, deterministic=self.deterministic)
        action = np.asarray(action, dtype=np.float32).reshape(-1)
        if self.residual is not None:  # clipped as SB3 clips the agent's actions in training
            action = self.residual.command(np.clip(action, -1.0, 1.0), info, obs).astype(np.float32)
        return action

    # ---- helpers
    def make_env(self, **overrides: Any):
        """A ``MonoShockEnv`` with the configuration the policy was trained on (changed by ``overrides``,
        keyword arguments of the env, e.g. ``fidelity="full"`` or ``episode_duration_s=20``)."""
        from shockenv.envs import MonoShockEnv

        if self.env_config is None:
            raise ValueError(f"{self.name}: no env config (load the controller with load_run)")
        return MonoShockEnv(config=self.env_config, **overrides)

    def __repr__(self) -> str:
        where = f", run_dir={str(self.run_dir)!r}" if self.run_dir is not None else ""
        return f"SB3Controller(name={self.name!r}, model={type(self.model).__name__}{where})"

    def __deepcopy__(self, memo: dict) -> SB3Controller:
        out = copy.copy(self)  # the model and statistics are read-only while acting
        out.residual = copy.deepcopy(self.residual, memo)  # a residual's law has an episode state
        return out

    def __reduce__(self):
        if self.run_dir is None:
            raise TypeError(f"{self.name}: an SB3Controller not loaded from a run directory cannot be pickled")
        return (_reload, (str(self.run_dir), self.name, self.deterministic, self.checkpoint))


def _reload(run_dir: str, name: str, deterministic: bool, checkpoint: str) -> SB3Controller:
    import torch

    torch.set_num_threads(1)  # one process per core in a pool
    return load_run(run_dir, name=name, deterministic=deterministic, checkpoint=checkpoint)


def resolve_run_dir(run_dir: str | Path) -> Path:
    """A training run directory, or the name of a shipped policy (``ppo``: ``agents/policies/ppo``,
    installed as ``shockenv.agents/policies/ppo``)."""
    path = Path(run_dir)
    if path.is_dir():
        return path
    if isinstance(run_dir, str) and path.name == run_dir:  # a bare name: a shipped policy
        try:
            return policy_dir(run_dir)
        except FileNotFoundError as err:
            raise FileNotFoundError(f"{run_dir}: not a run directory, and {err}") from None
    raise FileNotFoundError(f"{run_dir}: no such run directory")


def load_run_config(run_dir: str | Path):
    """``(TrainConfig, EnvConfig)`` from a run directory's ``config.yaml`` (see :func:`resolve_run_dir`)."""
    from shockenv.config import ConfigError, from_mapping, load_yaml_file
    from shockenv.envs import EnvConfig

    from .training import train_config_from_mapping

    run_dir = resolve_run_dir(run_dir)
    path = run_dir / CONFIG_FILE
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir}: no {CONFIG_FILE} (not a training run directory?)")
    data = load_yaml_file(path)
    if set(data) != {"train", "env"}:
        raise ConfigError(f"{path}: expected the keys 'train' and 'env', got {sorted(data)}")
    try:
        return train_config_from_mapping(data["train"]), from_mapping(EnvConfig, data["env"], path="env")
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def load_run(run_dir: str | Path, *, name: str | None = None, deterministic: bool = True,
             checkpoint: str = MODEL_FILE, device: str = "cpu") -> SB3Controller:
    """The policy of a training run directory as an :class:`SB3Controller`.

    ``checkpoint``: the model file inside the run directory (``model.zip``, the final policy;
    ``best/best_model.zip``, the best by the EvalCallback, with ``best/vecnormalize.pkl``).
    ``name`` defaults to ``sb3_<algo>``.
    """
    from .training import algo_class

    run_dir = resolve_run_dir(run_dir)
    train_cfg, env_cfg = load_run_config(run_dir)
    model_path = run_dir / checkpoint
    if not model_path.is_file():
        raise RunFileError(f"{model_path}: no such file (run directory {run_dir})")
    cls = algo_class(train_cfg.algo)
    try:
        model = cls.load(model_path, device=device)
    except Exception as exc:  # a truncated zip, a foreign file, another algorithm's model
        raise RunFileError(f"{model_path}: not a readable {cls.__name__} model "
                           f"({type(exc).__name__}: {' '.join(str(exc).split())[:200]})") from None
    stats = model_path.parent / VECNORMALIZE_FILE
    if not stats.is_file():
        stats = run_dir / VECNORMALIZE_FILE
    vecnormalize = None
    if stats.is_file():
        from stable_baselines3.common.vec_env import VecNormalize

        try:
            with stats.open("rb") as fh:
                vecnormalize = pickle.load(fh)  # as VecNormalize.load does, without attaching an env
        except Exception as exc:
            raise RunFileError(f"{stats}: not readable VecNormalize statistics "
                               f"({type(exc).__name__}: {' '.join(str(exc).split())[:200]})") from None
        if not isinstance(vecnormalize, VecNormalize):
            raise RunFileError(f"{stats}: holds a {type(vecnormalize).__name__}, not VecNormalize statistics")
        want = tuple(model.observation_space.shape)
        got = tuple(np.shape(vecnormalize.obs_rms.mean)) if hasattr(vecnormalize, "obs_rms") else want
        if got != want:
            raise RunFileError(f"{stats}: statistics of observations {got}, the model takes {want}")
        vecnormalize.training = False
        vecnormalize.norm_reward = False
    elif train_cfg.normalize.enabled:
        raise RunFileError(f"{run_dir}: the run normalised observations but has no {VECNORMALIZE_FILE}")
    residual = None
    if train_cfg.run.residual_controller:
        from .residual import ResidualLaw

        residual = ResidualLaw(train_cfg.run.residual_controller, train_cfg.run.residual_scale)
    return SB3Controller(model, vecnormalize, name=name or f"sb3_{train_cfg.algo}", deterministic=deterministic,
                         env_config=env_cfg, train_config=train_cfg, run_dir=run_dir, checkpoint=checkpoint,
                         residual=residual)
