"""A trained RLlib policy (its RLModule) as a ``Controller``, and loading an RLlib run directory.

An RLlib run directory (``shockenv train --engine rllib``) holds ``config.yaml`` (the resolved
:class:`RLlibConfig` under ``rllib``, the ``EnvConfig`` under ``env``), ``rllib_run.json`` (what
the run was, and where in the checkpoint its RLModule is) and ``checkpoint/`` (the Algorithm's
``save_to_path``). Acting needs ray[rllib] and torch, not a running Ray instance: the module is
rebuilt with ``RLModule.from_checkpoint`` and called with ``forward_inference``.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np

from shockenv.config import ConfigError

__all__ = ["CHECKPOINT_DIR", "RUN_FILE", "RLlibController", "is_rllib_run", "load_rllib_run",
           "load_rllib_run_config"]

RUN_FILE = "rllib_run.json"
CHECKPOINT_DIR = "checkpoint"
CONFIG_FILE = "config.yaml"
#: the single-agent module inside an Algorithm checkpoint (new API stack)
MODULE_PATH = "learner_group/learner/rl_module/default_policy"


def is_rllib_run(run_dir: str | Path) -> bool:
    """Is ``run_dir`` a run directory written by the RLlib engine?"""
    return (Path(run_dir) / RUN_FILE).is_file()


def load_rllib_run_config(run_dir: str | Path):
    """``(RLlibConfig, EnvConfig, run record)`` of an RLlib run directory."""
    from shockenv.config import from_mapping, load_yaml_file
    from shockenv.envs import EnvConfig

    from .config import rllib_config_from_mapping

    run_dir = Path(run_dir)
    path = run_dir / CONFIG_FILE
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir}: no {CONFIG_FILE} (not a training run directory?)")
    data = load_yaml_file(path)
    if set(data) != {"rllib", "env"}:
        raise ConfigError(f"{path}: expected the keys 'rllib' and 'env', got {sorted(data)}")
    try:
        record = json.loads((run_dir / RUN_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{run_dir / RUN_FILE}: not readable ({exc})") from None
    try:
        return (rllib_config_from_mapping(data["rllib"]), from_mapping(EnvConfig, data["env"], path="env"), record)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


class RLlibController:
    """An RLlib RLModule acting through the ``Controller`` protocol.

    ``act`` runs ``forward_inference`` on the observation and takes the inference action
    distribution's deterministic action (PPO: the Gaussian's mean; SAC: the tanh of the mean,
    scaled to the distribution's bounds, where RLlib's ``to_deterministic`` omits the tanh),
    then maps it onto the action space as the env runner's module-to-env connector does
    (``normalize_actions``: unsquash from [-1, 1]; ``clip_actions``: clip). No observation
    filter is applied: the env's observations are already scaled to order one and the runs
    train without one. ``signals`` are those of the observation it was trained on
    (``shockenv.envs.observation.obs_signals``). Copies share the (read-only) module; a
    controller pickles as a reference to its run directory (for process-pool benchmarks).
    """

    def __init__(self, module: Any, *, name: str, env_config: Any, train_config: Any, run_dir: Path,
                 normalize_actions: bool = True, clip_actions: bool = False) -> None:
        self.module = module
        self.name = name
        self.env_config = env_config
        self.train_config = train_config
        self.run_dir = Path(run_dir)
        self.normalize_actions = normalize_actions
        self.clip_actions = clip_actions
        self.checkpoint = CHECKPOINT_DIR
        self.deterministic = True
        self._dist_cls = module.get_inference_action_dist_cls()
        from ray.rllib.core.distribution.torch.torch_distribution import TorchSquashedGaussian

        self._squashed = issubclass(self._dist_cls, TorchSquashedGaussian)

    # ---- Controller protocol
    @property
    def signals(self) -> tuple[str, ...]:
        from shockenv.envs.observation import obs_signals

        return obs_signals(self.env_config)

    def reset(self, env: Any, dt_s: float) -> None:
        obs_shape, act_shape = tuple(env.observation_space.shape), tuple(env.action_space.shape)
        want_obs, want_act = tuple(self.module.observation_space.shape), tuple(self.module.action_space.shape)
        if obs_shape != want_obs or act_shape != want_act:
            raise ValueError(f"{self.name}: the env has observations {obs_shape} and actions {act_shape}, the policy "
                             f"was trained on {want_obs} and {want_act} (use the run's env config: make_env())")

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        import torch
        from ray.rllib.core.columns import Columns
        from ray.rllib.utils.spaces.space_utils import clip_action, unsquash_action

        o = torch.as_tensor(np.asarray(obs, dtype=np.float32).reshape(1, -1))
        with torch.no_grad():
            out = self.module.forward_inference({Columns.OBS: o})
            dist = self._dist_cls.from_logits(out[Columns.ACTION_DIST_INPUTS])
            if self._squashed:
                # RLlib's to_deterministic() of a squashed Gaussian gives the mean before the tanh;
                # the policy's actions are squashed, so is its deterministic one (as SB3's SAC)
                action = dist.low + (torch.tanh(dist.loc) + 1.0) * (dist.high - dist.low) / 2.0
            else:
                action = dist.to_deterministic().sample()
        a = action.numpy()[0].astype(np.float32)
        space = self.module.action_space
        if self.normalize_actions:
            a = unsquash_action(a, space)
        elif self.clip_actions:
            a = clip_action(a, space)
        return np.asarray(a, dtype=np.float32).reshape(-1)

    # ---- helpers
    def make_env(self, **overrides: Any):
        """A ``MonoShockEnv`` with the configuration the policy was trained on (changed by ``overrides``)."""
        from shockenv.envs import MonoShockEnv

        return MonoShockEnv(config=self.env_config, **overrides)

    def __repr__(self) -> str:
        return f"RLlibController(name={self.name!r}, module={type(self.module).__name__}, run_dir={str(self.run_dir)!r})"

    def __deepcopy__(self, memo: dict) -> RLlibController:
        return copy.copy(self)

    def __reduce__(self):
        return (_reload, (str(self.run_dir), self.name))


def _reload(run_dir: str, name: str) -> RLlibController:
    import torch

    torch.set_num_threads(1)  # one process per core in a pool
    return load_rllib_run(run_dir, name=name)


def load_rllib_run(run_dir: str | Path, *, name: str | None = None) -> RLlibController:
    """The policy of an RLlib run directory as an :class:`RLlibController` (name ``rllib_<algo>``)."""
    from shockenv.agents.sb3_policy import RunFileError

    run_dir = Path(run_dir)
    cfg, env_cfg, record = load_rllib_run_config(run_dir)
    module_dir = run_dir / record.get("module", f"{CHECKPOINT_DIR}/{MODULE_PATH}")
    if not module_dir.is_dir():
        raise RunFileError(f"{module_dir}: no RLModule checkpoint there (run directory {run_dir})")
    try:
        from ray.rllib.core.rl_module.rl_module import RLModule
    except ImportError as exc:
        raise ConfigError(f"{run_dir}: an RLlib run; loading it needs the rllib extra "
                          f"(pip install \"shockenv[rllib]\"): {exc}") from None
    try:
        module = RLModule.from_checkpoint(str(module_dir.resolve()))
    except Exception as exc:  # a truncated or foreign checkpoint
        raise RunFileError(f"{module_dir}: not a readable RLModule checkpoint "
                           f"({type(exc).__name__}: {' '.join(str(exc).split())[:200]})") from None
    module.eval()
    return RLlibController(module, name=name or f"rllib_{cfg.algo}", env_config=env_cfg, train_config=cfg,
                           run_dir=run_dir, normalize_actions=bool(record.get("normalize_actions", True)),
                           clip_actions=bool(record.get("clip_actions", False)))
