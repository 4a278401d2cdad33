"""Typed training configuration for Stable-Baselines3 on MonoShock-v0, read from RL Zoo YAML.

A training file (``configs/train/<algo>_<task>.yaml``) is in RL Baselines3 Zoo's hyperparameter
format, so ``python -m rl_zoo3.train --algo sac --env MonoShock-v0 --gym-packages shockenv
-conf configs/train/sac_sensors.yaml`` reads the same file::

    MonoShock-v0:
      n_timesteps: 1000000
      policy: 'MlpPolicy'
      n_envs: 8
      normalize: true                  # or "dict(norm_obs=True, norm_reward=False)"
      env_kwargs: {fidelity: reduced}  # MonoShockEnv keyword arguments
      learning_rate: 0.0003            # or "lin_0.0003", a linear schedule
      policy_kwargs: "dict(net_arch=[64, 64])"
      ...                              # every other key: a constructor argument of the algorithm
    training:                          # optional; RL Zoo ignores other top-level keys
      eval_freq: 50000
      eval_scenarios: [{name: iso_C_20mps_s1, road_class: C, speed_mps: 20.0, road_seed: 1}]

:func:`load_train_config` maps it onto the frozen :class:`TrainConfig`. Everything is checked
when the config is built: the hyperparameter names against the algorithm's constructor
(``inspect.signature``), the environment keyword arguments by building the ``EnvConfig``,
and the ``training`` block strictly (:func:`shockenv.config.from_mapping`). A typo is an
error naming the key. ``stable_baselines3`` is imported inside the functions that need it.
"""

from __future__ import annotations

import ast
import dataclasses
import difflib
import inspect
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from shockenv.config import (ConfigError, from_mapping, load_yaml_file, override_schema, parse_overrides,
                             set_override, to_mapping)
from shockenv.resources import config_dir
from shockenv.scenario import Scenario

__all__ = [
    "ALGOS", "CONFIG_DIR", "DEFAULT_EVAL_SCENARIOS", "ENV_ID", "EVAL_METRIC_KEYS", "LinearSchedule", "NormalizeConfig",
    "RunSettings", "Scenario", "TrainConfig", "WARM_START_ALGOS", "algo_class", "car_static_tyre_force_n",
    "default_config_path", "episode_summary", "hyperparameter_names", "load_train_config", "parse_python_literal",
    "scenario_summary", "train_config_from_mapping",
]

ENV_ID = "MonoShock-v0"
ALGOS = ("ppo", "sac")
#: algorithms agents/warm_start.py can warm-start (RunSettings.warm_start_controller)
WARM_START_ALGOS = ("ppo", "sac")
CONFIG_DIR = config_dir("train")

#: RL Zoo keys of the env block that are not constructor arguments
_ZOO_KEYS = ("n_timesteps", "policy", "n_envs", "normalize", "env_kwargs")
#: RL Zoo keys this loader does not implement (they would change the setup silently)
_ZOO_UNSUPPORTED = ("env_wrapper", "vec_env_wrapper", "frame_stack", "callback", "monitor_kwargs", "noise_type",
                    "noise_std")
#: constructor arguments train.py sets itself
_RESERVED = ("self", "policy", "env", "tensorboard_log", "verbose", "seed", "device", "_init_setup_model")
#: hyperparameters whose string form "lin_<x>" is a linear schedule (RL Zoo)
_SCHEDULES = ("learning_rate", "clip_range", "clip_range_vf")
#: hyperparameters given as a Python expression string (RL Zoo evaluates them)
_PYTHON_KWARGS = ("policy_kwargs", "replay_buffer_kwargs", "rollout_buffer_kwargs")


def algo_class(algo: str):
    """The Stable-Baselines3 class of ``algo`` (``ppo`` or ``sac``)."""
    if algo not in ALGOS:
        raise ConfigError(f"algo = {algo!r}: must be one of {ALGOS}")
    import stable_baselines3 as sb3

    return {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]


def hyperparameter_names(algo: str) -> tuple[str, ...]:
    """Constructor arguments of ``algo`` a config may set (not env, policy, seed, logging, device)."""
    params = inspect.signature(algo_class(algo).__init__).parameters
    return tuple(n for n, p in params.items() if n not in _RESERVED and p.kind is not p.VAR_KEYWORD)


def default_config_path(algo: str) -> Path:
    """``configs/train/<algo>_sensors.yaml``: the recipe of the shipped policy ``agents/policies/<algo>/``
    (measurable signals only; the oracle-signal and preview recipes are ``<algo>_oracle.yaml`` and
    ``<algo>_preview.yaml``)."""
    return CONFIG_DIR / f"{algo}_sensors.yaml"


# --------------------------------------------------------------------------- RL Zoo values
_NN_MODULES = ("nn", "th.nn", "torch.nn")


def _dotted(node: ast.AST) -> str | None:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        base = _dotted(node.value)
        return None if base is None else f"{base}.{node.attr}"
    return None


def parse_python_literal(text: str, key: str, *, resolve: bool = True) -> Any:
    """RL Zoo's Python-expression strings, without ``eval``.

    Accepts literals, ``dict(a=..., b=...)``, dict/list/tuple displays and ``nn.<Module>``
    (also ``th.nn.`` or ``torch.nn.``), e.g. ``"dict(net_arch=[64, 64], activation_fn=nn.ReLU)"``.
    With ``resolve=False`` the ``nn`` names are only checked for form (no torch import).
    """
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ConfigError(f"{key} = {text!r}: not a Python expression ({exc.msg})") from None

    def value(node: ast.AST) -> Any:
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            v = value(node.operand)
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, (ast.List, ast.Tuple)):
            items = [value(e) for e in node.elts]
            return items if isinstance(node, ast.List) else tuple(items)
        if isinstance(node, ast.Dict):
            if any(k is None for k in node.keys):
                raise ConfigError(f"{key} = {text!r}: '**' is not supported")
            return {value(k): value(v) for k, v in zip(node.keys, node.values)}
        if isinstance(node, ast.Call) and _dotted(node.func) == "dict" and not node.args:
            if any(kw.arg is None for kw in node.keywords):
                raise ConfigError(f"{key} = {text!r}: '**' is not supported")
            return {kw.arg: value(kw.value) for kw in node.keywords}
        name = _dotted(node)
        if name is not None:
            module, _, attr = name.rpartition(".")
            if module in _NN_MODULES:
                if not resolve:
                    return name
                import torch.nn

                if not hasattr(torch.nn, attr):
                    raise ConfigError(f"{key} = {text!r}: torch.nn has no {attr!r}")
                return getattr(torch.nn, attr)
        raise ConfigError(f"{key} = {text!r}: only literals, dict(...), lists and nn.<Module> are allowed "
                          f"(got {ast.dump(node)[:60]})")

    return value(tree.body)


@dataclass(frozen=True)
class LinearSchedule:
    """RL Zoo's ``lin_<x>``: ``x`` times the remaining progress (1 at the start, 0 at the end)."""

    initial_value: float

    def __call__(self, progress_remaining: float) -> float:
        return progress_remaining * self.initial_value


def _schedule(value: Any, key: str) -> Any:
    if isinstance(value, str):
        kind, _, number = value.partition("_")
        try:
            x = float(number)
        except ValueError:
            x = math.nan
        if kind != "lin" or not math.isfinite(x):
            raise ConfigError(f"{key} = {value!r}: expected a number or 'lin_<number>'")
        return LinearSchedule(x)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{key} = {value!r}: expected a number or 'lin_<number>'")
    return float(value)


# --------------------------------------------------------------------------- the config
#: roads the training never draws on purpose (the env draws its training roads from its own generator)
# roads of the benchmark's tuning split (road seed 1), none of its held-out ones
DEFAULT_EVAL_SCENARIOS = tuple(Scenario(name=f"iso_{c}_{v:g}mps_s1", road_class=c, speed_mps=v, road_seed=1)
                               for c, v in (("B", 30.0), ("C", 20.0), ("D", 10.0)))
#: the metrics (shockenv.metrics.METRICS) of eval.json and of the evaluations during training
EVAL_METRIC_KEYS = ("wk_rms_mps2", "tyre_load_rms_rel")


@dataclass(frozen=True)
class NormalizeConfig:
    """``VecNormalize`` of the training env (RL Zoo's ``normalize``); its ``gamma`` is the algorithm's."""

    enabled: bool = True
    norm_obs: bool = True
    norm_reward: bool = True
    clip_obs: float = 10.0
    clip_reward: float = 10.0

    def __post_init__(self) -> None:
        for name in ("clip_obs", "clip_reward"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"NormalizeConfig.{name} = {v!r}: must be finite and > 0")


@dataclass(frozen=True)
class RunSettings:
    """How a run is carried out and checked (the ``training:`` block; not RL Zoo's).

    Frequencies count timesteps summed over the environments; 0 switches the callback off.
    ``eval_scenarios``: the evaluation roads (:class:`shockenv.scenario.Scenario`, named, with a
    fixed road and no ``duration_s``: each runs the env's whole episode); keep them off the
    benchmark's held-out split (its ISO roads use road seeds 2 to 5).
    ``baselines`` are compared with the final policy in ``eval.json`` (those that exist).
    ``numba_threads`` / ``torch_threads``: threads of the batched physics and of torch (on a
    small shared machine one each is fastest: numba's parallel step oversubscribes otherwise).
    ``warm_start_controller``: if set (a controller name, e.g. ``hybrid``; PPO or SAC), the policy
    is first fitted to ``warm_start_episodes`` episodes of that controller on training roads,
    ``warm_start_epochs`` passes over them (``shockenv.agents.warm_start``; for SAC the critics
    too, and the episodes pre-fill its replay buffer); "" trains from scratch.
    ``warm_start_action_noise``: Gaussian noise on the controller's commands in those episodes
    (action units; the actor is still fitted to the commands), so that SAC's critics see the
    action vary; ``warm_start_td_steps``: SAC only, soft Bellman updates of the critics alone
    after the fit, before SAC's own updates; ``warm_start_bc_weight``: SAC only, > 0 keeps
    pulling the actor back to the law's commands during training, at that fraction of SAC's
    step (``warm_start.demonstration_regulariser``).
    ``residual_controller``: if set (a controller name reading measurable signals), the agent's
    action is a correction on that law's command: the car gets ``clip(law + residual_scale x
    action, -1, 1)`` in training and when the policy is evaluated (``agents.residual``); with
    zero actions the agent drives the law itself, so it needs no warm start.
    ``keep_checkpoint``: which policy the run's ``model.zip`` is: ``final`` (the last step's) or
    ``best`` (the evaluation callback's best on ``eval_scenarios``; the last step's then stays in
    ``final/``). A recipe that ships its best checkpoint says so here, so the command that trains
    it gives the shipped policy.
    """

    eval_freq: int = 50_000
    checkpoint_freq: int = 250_000
    eval_scenarios: tuple[Scenario, ...] = DEFAULT_EVAL_SCENARIOS
    baselines: tuple[str, ...] = ("passive_nominal", "skyhook")
    numba_threads: int = 1
    torch_threads: int = 1
    device: str = "cpu"
    progress_bar: bool = True
    verbose: int = 0
    warm_start_controller: str = ""
    warm_start_episodes: int = 64
    warm_start_epochs: int = 20
    warm_start_action_noise: float = 0.0
    warm_start_td_steps: int = 0
    warm_start_bc_weight: float = 0.0
    residual_controller: str = ""
    residual_scale: float = 0.5
    keep_checkpoint: str = "final"

    def __post_init__(self) -> None:
        if self.keep_checkpoint not in ("final", "best"):
            raise ValueError(f"RunSettings.keep_checkpoint = {self.keep_checkpoint!r}: must be 'final' or 'best'")
        if self.keep_checkpoint == "best" and self.eval_freq == 0:
            raise ValueError("RunSettings.keep_checkpoint = 'best' needs evaluations (eval_freq > 0)")
        for name in ("eval_freq", "checkpoint_freq"):
            if getattr(self, name) < 0:
                raise ValueError(f"RunSettings.{name} = {getattr(self, name)!r}: must be >= 0")
        for name in ("numba_threads", "torch_threads", "warm_start_episodes", "warm_start_epochs"):
            if getattr(self, name) < 1:
                raise ValueError(f"RunSettings.{name} = {getattr(self, name)!r}: must be >= 1")
        if self.warm_start_td_steps < 0:
            raise ValueError(f"RunSettings.warm_start_td_steps = {self.warm_start_td_steps!r}: must be >= 0")
        noise = self.warm_start_action_noise
        if isinstance(noise, bool) or not isinstance(noise, (int, float)) or not 0.0 <= noise <= 1.0:
            raise ValueError(f"RunSettings.warm_start_action_noise = {noise!r}: must be a number within [0, 1] "
                             "(action units)")
        bc = self.warm_start_bc_weight
        if isinstance(bc, bool) or not isinstance(bc, (int, float)) or not 0.0 <= bc < float("inf"):
            raise ValueError(f"RunSettings.warm_start_bc_weight = {bc!r}: must be a finite number >= 0")
        if (noise or self.warm_start_td_steps or bc) and not self.warm_start_controller:
            raise ValueError("RunSettings.warm_start_action_noise / warm_start_td_steps / warm_start_bc_weight: "
                             "set only with a warm_start_controller")
        if not self.eval_scenarios:
            raise ValueError("RunSettings.eval_scenarios must not be empty")
        for i, sc in enumerate(self.eval_scenarios):  # fixed roads, each the env's whole episode
            sc.require(fixed=True, named=True, duration=False, where=f"RunSettings.eval_scenarios[{i}]")
        names = [s.name for s in self.eval_scenarios]
        if len(set(names)) != len(names):
            raise ValueError(f"RunSettings.eval_scenarios: duplicate names in {names}")
        if "passive_nominal" not in self.baselines:
            raise ValueError("RunSettings.baselines must include 'passive_nominal' (the reference)")
        if self.warm_start_controller:
            from .controllers import available_controllers

            if self.warm_start_controller not in available_controllers():
                raise ValueError(f"RunSettings.warm_start_controller = {self.warm_start_controller!r}: "
                                 f"must be one of {available_controllers()} or ''")
        if self.residual_controller:
            from .controllers import available_controllers
            from .residual import ResidualLaw

            if self.residual_controller not in available_controllers():
                raise ValueError(f"RunSettings.residual_controller = {self.residual_controller!r}: "
                                 f"must be one of {available_controllers()} or ''")
            if self.warm_start_controller:
                raise ValueError("RunSettings.residual_controller and warm_start_controller: set one, not both (a "
                                 "residual agent starts at its law with zero actions)")
            try:
                ResidualLaw(self.residual_controller, self.residual_scale)
            except ValueError as exc:
                raise ValueError(f"RunSettings.{exc}") from None
        else:
            from .residual import check_residual_scale

            check_residual_scale(self.residual_scale, "RunSettings.residual_scale")


def _unknown(key: str, name: str, valid: Sequence[str]) -> ConfigError:
    close = difflib.get_close_matches(name, list(valid), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return ConfigError(f"{key}: unknown key {name!r}{hint}; valid: {', '.join(sorted(valid))}")


@dataclass(frozen=True)
class TrainConfig:
    """One training run: algorithm, budget, environment and hyperparameters.

    ``env_kwargs``: keyword arguments of ``MonoShockEnv`` (see ``shockenv.envs.make_config``);
    ``hyperparams``: constructor arguments of the SB3 algorithm in RL Zoo's form (schedules as
    ``lin_<x>``, ``policy_kwargs`` as a ``dict(...)`` string), turned into Python objects by
    :meth:`model_kwargs`. Both mappings are checked when the config is built.
    """

    algo: str
    total_timesteps: int
    n_envs: int = 1
    seed: int = 0
    policy: str = "MlpPolicy"
    normalize: NormalizeConfig = field(default_factory=NormalizeConfig)
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    hyperparams: dict[str, Any] = field(default_factory=dict)
    run: RunSettings = field(default_factory=RunSettings)

    def __post_init__(self) -> None:
        if self.algo not in ALGOS:
            raise ConfigError(f"algo = {self.algo!r}: must be one of {ALGOS}")
        for name, low in (("total_timesteps", 1), ("n_envs", 1), ("seed", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise ConfigError(f"{name} = {v!r}: must be an integer >= {low}")
        if self.policy != "MlpPolicy":
            raise ConfigError(f"policy = {self.policy!r}: only 'MlpPolicy' is supported (flat observations)")
        object.__setattr__(self, "env_kwargs", dict(self.env_kwargs))
        object.__setattr__(self, "hyperparams", dict(self.hyperparams))
        self._check_hyperparams()
        self.env_config()  # raises on a bad env keyword argument
        if self.run.warm_start_controller and self.algo not in WARM_START_ALGOS:
            raise ConfigError(f"run.warm_start_controller = {self.run.warm_start_controller!r}: the warm start "
                              f"is implemented for {', '.join(WARM_START_ALGOS)}, not {self.algo}")
        if self.run.warm_start_td_steps and self.algo != "sac":
            raise ConfigError(f"run.warm_start_td_steps = {self.run.warm_start_td_steps!r}: the critic-only TD "
                              f"phase is SAC's (Q critics), not {self.algo}'s")
        if self.run.warm_start_bc_weight and self.algo != "sac":
            raise ConfigError(f"run.warm_start_bc_weight = {self.run.warm_start_bc_weight!r}: the demonstration "
                              f"regulariser is SAC's, not {self.algo}'s (PPO's clipped steps stay near the law)")

    def _check_hyperparams(self) -> None:
        valid = hyperparameter_names(self.algo)
        for name, value in self.hyperparams.items():
            key = f"{ENV_ID}.{name}"
            if name in _ZOO_UNSUPPORTED:
                raise ConfigError(f"{key}: RL Zoo's {name!r} is not supported by shockenv.agents.training")
            if name in _RESERVED:
                raise ConfigError(f"{key}: set by scripts/train.py, not a hyperparameter")
            if name not in valid:
                raise _unknown(f"{ENV_ID} ({self.algo.upper()} hyperparameters)", name, valid)
            self._convert(name, value, resolve=False)

    @staticmethod
    def _convert(name: str, value: Any, resolve: bool = True) -> Any:
        key = f"{ENV_ID}.{name}"
        if name in _SCHEDULES and value is not None:
            if name != "learning_rate" and isinstance(value, (int, float)) and value < 0:
                return value  # RL Zoo: a negative clip range is left as is
            return _schedule(value, key)
        if name in _PYTHON_KWARGS and isinstance(value, str):
            out = parse_python_literal(value, key, resolve=resolve)
            if not isinstance(out, dict):
                raise ConfigError(f"{key} = {value!r}: must give a dict")
            return out
        if name == "train_freq" and isinstance(value, list):
            return tuple(value)
        return value

    # ---- derived
    def env_config(self):
        """The resolved, validated ``EnvConfig``."""
        from shockenv.envs import make_config

        valid = [n for n in inspect.signature(make_config).parameters]
        for name in self.env_kwargs:
            if name not in valid:
                raise _unknown(f"{ENV_ID}.env_kwargs", name, valid)
        try:
            return make_config(**self.env_kwargs)
        except (ValueError, TypeError) as exc:
            raise ConfigError(f"{ENV_ID}.env_kwargs: {exc}") from None

    @property
    def gamma(self) -> float:
        """The discount factor (the algorithm's default if not set)."""
        if "gamma" in self.hyperparams:
            return float(self.hyperparams["gamma"])
        return float(inspect.signature(algo_class(self.algo).__init__).parameters["gamma"].default)

    def model_kwargs(self) -> dict[str, Any]:
        """The hyperparameters as the algorithm's constructor takes them."""
        return {k: self._convert(k, v) for k, v in self.hyperparams.items()}

    def vecnormalize_kwargs(self) -> dict[str, Any]:
        n = self.normalize
        return {"norm_obs": n.norm_obs, "norm_reward": n.norm_reward, "clip_obs": n.clip_obs,
                "clip_reward": n.clip_reward, "gamma": self.gamma}

    def to_mapping(self) -> dict[str, Any]:
        """Plain nested values (YAML-safe), the inverse of :func:`train_config_from_mapping`."""
        out = _plain(to_mapping(self))
        out["run"]["eval_scenarios"] = [sc.to_mapping() for sc in self.run.eval_scenarios]  # the fields set
        return out

    def to_zoo(self) -> dict[str, Any]:
        """This config in RL Zoo's format (``{ENV_ID: {...}}``)."""
        n = self.normalize
        normalize: Any = n.enabled
        changed = {f.name: getattr(n, f.name) for f in dataclasses.fields(n)
                   if f.name != "enabled" and getattr(n, f.name) != f.default}
        if n.enabled and changed:
            normalize = f"dict({', '.join(f'{k}={v!r}' for k, v in changed.items())})"
        block = {"n_timesteps": self.total_timesteps, "policy": self.policy, "n_envs": self.n_envs,
                 "normalize": normalize, **_plain(self.hyperparams)}
        if self.env_kwargs:
            block["env_kwargs"] = _plain(self.env_kwargs)
        return {ENV_ID: block}


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _zoo_normalize(value: Any) -> dict[str, Any]:
    key = f"{ENV_ID}.normalize"
    if isinstance(value, str):
        value = parse_python_literal(value, key)
    if isinstance(value, bool):
        return {"enabled": value}
    if isinstance(value, Mapping):
        if "gamma" in value:
            raise ConfigError(f"{key}: gamma is the algorithm's (RL Zoo sets it from the hyperparameters)")
        return {"enabled": True, **value}
    raise ConfigError(f"{key} = {value!r}: expected true, false or a dict of VecNormalize arguments")


def _from_zoo(data: Mapping[str, Any], algo: str, source: str) -> dict[str, Any]:
    """The raw TrainConfig mapping of a RL Zoo file's contents."""
    extra = [k for k in data if k not in (ENV_ID, "training")]
    if extra:
        raise ConfigError(f"{source}: unknown top-level key(s) {extra}; expected {ENV_ID!r} and optionally 'training'")
    if ENV_ID not in data:
        raise ConfigError(f"{source}: no {ENV_ID!r} block (RL Zoo format: hyperparameters under the env id)")
    block = dict(data[ENV_ID] or {})
    if "n_timesteps" not in block:
        raise ConfigError(f"{source}: {ENV_ID}.n_timesteps is required")
    steps = block.pop("n_timesteps")
    if isinstance(steps, float) and steps.is_integer():
        steps = int(steps)  # RL Zoo writes "!!float 1e6"
    raw: dict[str, Any] = {"algo": algo, "total_timesteps": steps}
    if "n_envs" in block:
        raw["n_envs"] = block.pop("n_envs")
    if "policy" in block:
        raw["policy"] = block.pop("policy")
    if "normalize" in block:
        raw["normalize"] = _zoo_normalize(block.pop("normalize"))
    else:
        raw["normalize"] = {"enabled": False}
    env_kwargs = block.pop("env_kwargs", None) or {}
    if not isinstance(env_kwargs, Mapping):
        raise ConfigError(f"{source}: {ENV_ID}.env_kwargs must be a mapping, got {env_kwargs!r}")
    raw["env_kwargs"] = dict(env_kwargs)
    raw["hyperparams"] = block
    if data.get("training"):
        raw["run"] = dict(data["training"])
    return raw


def train_config_from_mapping(raw: Mapping[str, Any]) -> TrainConfig:
    """A TrainConfig from its plain mapping (``TrainConfig.to_mapping`` or a run's ``config.yaml``)."""
    if not isinstance(raw, Mapping):
        raise ConfigError(f"train config: expected a mapping, got {raw!r}")
    valid = [f.name for f in dataclasses.fields(TrainConfig)]
    for k in raw:
        if k not in valid:
            raise _unknown("train config", str(k), valid)
    kwargs = dict(raw)
    run = kwargs.get("run")
    if isinstance(run, Mapping) and isinstance(run.get("eval_scenarios"), (list, tuple)):
        for i, item in enumerate(run["eval_scenarios"]):
            if isinstance(item, Mapping) and item.get("profile") is not None:
                raise ConfigError(f"run.eval_scenarios[{i}].profile: a road profile cannot be given in a config "
                                  f"(describe the road with road_class and road_seed, or an event kind)")
    for name, cls in (("normalize", NormalizeConfig), ("run", RunSettings)):
        if name in kwargs and not isinstance(kwargs[name], cls):
            kwargs[name] = from_mapping(cls, kwargs[name] or {}, path=name)
    for name in ("env_kwargs", "hyperparams"):
        if name in kwargs and not isinstance(kwargs[name], Mapping):
            raise ConfigError(f"{name}: expected a mapping, got {kwargs[name]!r}")
    try:
        return TrainConfig(**kwargs)
    except TypeError as exc:
        raise ConfigError(f"train config: {exc}") from None


# --------------------------------------------------------------------------- overrides
def _override_key(key: str, algo: str) -> str:
    """RL Zoo's spellings of a dotted key: ``n_timesteps`` and a bare hyperparameter name."""
    parts = key.split(".")
    top = [f.name for f in dataclasses.fields(TrainConfig)]
    if parts[0] == "n_timesteps":  # RL Zoo's name
        parts[0] = "total_timesteps"
    if parts[0] not in top:
        if len(parts) == 1 and parts[0] in hyperparameter_names(algo):
            return f"hyperparams.{parts[0]}"  # as RL Zoo's --hyperparams takes it
        raise _unknown(f"override {key}", parts[0], top + list(hyperparameter_names(algo)))
    return ".".join(parts)


def apply_train_overrides(raw: dict[str, Any], overrides: Sequence[str] | Mapping[str, Any], algo: str) -> None:
    """Apply ``dotted.key=value`` overrides to a raw TrainConfig mapping, in place.

    Keys are the TrainConfig fields (``total_timesteps``, ``n_envs``, ``seed``, ``normalize.*``,
    ``env_kwargs.*``, ``hyperparams.*``, ``run.*``); a bare hyperparameter name (``gamma=0.98``)
    and RL Zoo's ``n_timesteps`` are accepted too. An unknown key raises ``ConfigError``. The
    engine is shockenv's (``shockenv.config.set_override``); ``env_kwargs`` are checked when the
    env config is built.
    """
    schema = {**override_schema(TrainConfig), "hyperparams": dict.fromkeys(hyperparameter_names(algo))}
    for key, value in parse_overrides(overrides):
        set_override(raw, _override_key(key, algo), value, schema)


def load_train_config(path: str | Path | None = None, *, algo: str | None = None,
                      overrides: Sequence[str] | Mapping[str, Any] = (), seed: int | None = None,
                      n_envs: int | None = None, total_timesteps: int | None = None,
                      fidelity: str | None = None) -> TrainConfig:
    """Read a RL Zoo-format training file into a :class:`TrainConfig`.

    ``path`` defaults to :func:`default_config_path`; ``algo`` defaults to the file's stem up to its
    first ``_`` (``ppo_preview.yaml``: ``ppo``).
    ``overrides`` (see :func:`apply_train_overrides`) apply first, then the explicit arguments.
    Raises :class:`shockenv.config.ConfigError` naming the file and the offending key.
    """
    if path is None:
        if algo is None:
            raise ConfigError("load_train_config: give a path or an algo")
        path = default_config_path(algo)
    path = Path(path)
    if algo is None:
        algo = path.stem.lower().split("_")[0]
    if algo not in ALGOS:
        raise ConfigError(f"algo = {algo!r}: must be one of {ALGOS}")
    data = load_yaml_file(path)
    try:
        raw = _from_zoo(data, algo, str(path))
        apply_train_overrides(raw, overrides, algo)
        for name, value in (("seed", seed), ("n_envs", n_envs), ("total_timesteps", total_timesteps)):
            if value is not None:
                raw[name] = value
        if fidelity is not None:
            raw.setdefault("env_kwargs", {})["fidelity"] = fidelity
        return train_config_from_mapping(raw)
    except ConfigError as exc:
        msg = str(exc)
        raise ConfigError(msg if msg.startswith(str(path)) else f"{path}: {msg}") from None


# --------------------------------------------------------------------------- episode summary
def car_static_tyre_force_n(env) -> float:
    """The static tyre load of the car of ``env``'s current episode, ``info["car_static_tyre_force_n"]``:
    with domain randomisation or a pinned car (``EnvConfig.randomisation``, reset option ``car``)
    that car's own load, which differs from the configured car's (``env.config.vehicle``)."""
    return float(env.unwrapped.core.info(0)["car_static_tyre_force_n"])


def episode_summary(episode, static_tyre_force_n: float) -> dict[str, float]:
    """The metrics :data:`EVAL_METRIC_KEYS` (Wk r.m.s. body acceleration, r.m.s. dynamic tyre
    load over static; :func:`shockenv.metrics.from_env_steps`, from the env's exact per-step
    sums over the physics substeps), the peak dynamic tyre load over static
    (``tyre_load_peak_rel``), the return and the number of steps of an
    ``shockenv.agents.Episode``. ``static_tyre_force_n``: the static load of the episode's own
    car (:func:`car_static_tyre_force_n`; the env's r.m.s. sums already use it)."""
    from shockenv.metrics import from_env_steps

    if np.size(episode.series.get("wk_acc_sq_mean_m2ps4", ())) == 0:
        raise ValueError(f"episode {episode.controller!r} on {episode.scenario!r} has no steps")
    m = from_env_steps(episode.series, episode.dt_s, static_tyre_force_n, episode.valve_position).as_dict()
    return {**{k: float(m[k]) for k in (*EVAL_METRIC_KEYS, "tyre_load_peak_rel")}, "return": float(episode.return_),
            "steps": int(np.size(episode.rewards))}


def scenario_summary(env, controller, scenario: Scenario) -> dict[str, float]:
    """:func:`episode_summary` of ``controller`` driving ``scenario`` in ``env`` (a MonoShockEnv),
    normalised by the static tyre load of the episode's own car (drawn or pinned at reset)."""
    from .base import rollout

    episode = rollout(env, controller, seed=scenario.seed, options=scenario.options, scenario_name=scenario.name)
    return episode_summary(episode, car_static_tyre_force_n(env))
