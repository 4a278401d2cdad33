"""Typed configuration of an RLlib training run (``configs/train/rllib_<algo>.yaml``).

The file is shockenv's own format (RLlib has no hyperparameter-file format of its own that
the new API stack reads)::

    algo: ppo                       # ppo or sac
    iterations: 100                 # Algorithm.train() calls
    seed: 0
    env_kwargs: {fidelity: reduced, obs_mode: sensors}  # MonoShockEnv keyword arguments, as the SB3 configs
    env_runners: {num_env_runners: 1, num_envs_per_env_runner: 8, vectorize: vector_entry_point}
    training: {lr: 0.0001, gamma: 0.99}   # keyword arguments of <Algo>Config.training()
    model: {fcnet_hiddens: [64, 64], fcnet_activation: tanh}
    run: {torch_threads: 1, checkpoint_every: 0}
    tune: {seeds: [0, 1, 2], grid: {lr: [0.0001, 0.0003]}}   # read by --tune only

:func:`load_rllib_config` maps it strictly onto the frozen :class:`RLlibConfig`: the blocks
``env_runners``, ``model``, ``run`` and ``tune`` through :func:`shockenv.config.from_mapping`
(an unknown key or a wrong type is an error naming it), ``env_kwargs`` by building the
``EnvConfig`` (the same path as ``shockenv.agents.training``), and the names in ``training``
and ``tune.grid`` against the signature of the algorithm's ``training()`` method (this one
check imports ray; everything else here is ray-free).
"""

from __future__ import annotations

import dataclasses
import difflib
import inspect
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from shockenv.config import (ConfigError, from_mapping, load_yaml_file, override_schema, parse_overrides,
                             set_override, to_mapping)
from shockenv.resources import config_dir

__all__ = ["ALGOS", "EnvRunnerSettings", "ModelSettings", "RLlibConfig", "RLlibRunSettings", "TuneSettings",
           "default_rllib_config_path", "load_rllib_config", "rllib_config_from_mapping", "training_names"]

ALGOS = ("ppo", "sac")
#: the env as RLlib's env runners build it (gymnasium.make_vec imports shockenv on each runner)
ENV_ID = "shockenv:MonoShock-v0"
#: training() arguments this module sets itself, or that are objects rather than values
_RESERVED_TRAINING = ("self", "kwargs", "model", "learner_class", "learner_connector",
                      "add_default_connectors_to_learner_pipeline", "learner_config_dict", "optimizer",
                      "q_model_config", "policy_model_config")
#: old-API-stack spellings the new stack ignores or rejects
_OLD_STACK = ("train_batch_size", "num_sgd_iter", "max_requests_in_flight_per_sampler_worker", "lr_schedule",
              "entropy_coeff_schedule", "vf_share_layers")


def _algo_config_class(algo: str):
    if algo not in ALGOS:
        raise ConfigError(f"algo = {algo!r}: must be one of {ALGOS}")
    try:
        if algo == "ppo":
            from ray.rllib.algorithms.ppo import PPOConfig

            return PPOConfig
        from ray.rllib.algorithms.sac import SACConfig
    except ImportError as exc:
        raise ConfigError(f"the RLlib engine needs the rllib extra (pip install \"shockenv[rllib]\", in a venv "
                          f"apart from the train extra: it pins gymnasium 1.2.2): {exc}") from None
    return SACConfig


def training_names(algo: str) -> tuple[str, ...]:
    """The keyword arguments of ``<Algo>Config.training()`` (its own and those of
    ``AlgorithmConfig.training``) a config may set."""
    cls = _algo_config_class(algo)
    names: list[str] = []
    for klass in cls.__mro__:
        fn = klass.__dict__.get("training")
        if fn is None:
            continue
        for n in inspect.signature(fn).parameters:
            if n not in names and n not in _RESERVED_TRAINING and n not in _OLD_STACK:
                names.append(n)
    return tuple(names)


def default_rllib_config_path(algo: str) -> Path:
    """``configs/train/rllib_<algo>.yaml``."""
    return config_dir("train") / f"rllib_{algo}.yaml"


@dataclass(frozen=True)
class EnvRunnerSettings:
    """How samples are collected (``AlgorithmConfig.env_runners``).

    ``num_env_runners``: 0 samples in the driver process; ``n`` starts ``n`` Ray actors, each
    with ``num_envs_per_env_runner`` cars. ``vectorize``: ``vector_entry_point`` steps a
    runner's cars in one compiled batch (``MonoShockVectorEnv``, NEXT_STEP autoreset as RLlib
    expects), ``sync`` steps single envs one after the other (gymnasium's SyncVectorEnv).
    ``rollout_fragment_length``: steps per car per sample call (``None``: RLlib's ``auto``,
    the train batch split over the cars)."""

    num_env_runners: int = 0
    num_envs_per_env_runner: int = 8
    vectorize: Literal["vector_entry_point", "sync"] = "vector_entry_point"
    rollout_fragment_length: int | None = None
    num_cpus_per_env_runner: float = 1.0

    def __post_init__(self) -> None:
        if self.num_env_runners < 0:
            raise ValueError(f"env_runners.num_env_runners = {self.num_env_runners!r}: must be >= 0")
        if self.num_envs_per_env_runner < 1:
            raise ValueError(f"env_runners.num_envs_per_env_runner = {self.num_envs_per_env_runner!r}: must be >= 1")
        if self.rollout_fragment_length is not None and self.rollout_fragment_length < 1:
            raise ValueError(f"env_runners.rollout_fragment_length = {self.rollout_fragment_length!r}: "
                             f"must be >= 1 or null (auto)")
        if not (math.isfinite(self.num_cpus_per_env_runner) and self.num_cpus_per_env_runner > 0):
            raise ValueError(f"env_runners.num_cpus_per_env_runner = {self.num_cpus_per_env_runner!r}: must be > 0")


@dataclass(frozen=True)
class ModelSettings:
    """The default RLModule's networks (``DefaultModelConfig``): hidden layers and activation."""

    fcnet_hiddens: tuple[int, ...] = (64, 64)
    fcnet_activation: Literal["tanh", "relu", "silu", "linear"] = "tanh"
    vf_share_layers: bool = False

    def __post_init__(self) -> None:
        if not self.fcnet_hiddens or any(h < 1 for h in self.fcnet_hiddens):
            raise ValueError(f"model.fcnet_hiddens = {self.fcnet_hiddens!r}: must be a non-empty list of sizes >= 1")


@dataclass(frozen=True)
class RLlibRunSettings:
    """How the run is carried out: threads of the driver's learner (torch) and of the physics
    (numba, in the driver and, through Ray's runtime environment, in each env runner), the
    CPUs of a local Ray instance (``None``: the machine's), a checkpoint every
    ``checkpoint_every`` iterations (0: only the final one), the progress bar."""

    torch_threads: int = 1
    numba_threads: int = 1
    num_cpus: int | None = None
    checkpoint_every: int = 0
    progress_bar: bool = True

    def __post_init__(self) -> None:
        for name in ("torch_threads", "numba_threads"):
            if getattr(self, name) < 1:
                raise ValueError(f"run.{name} = {getattr(self, name)!r}: must be >= 1")
        if self.num_cpus is not None and self.num_cpus < 1:
            raise ValueError(f"run.num_cpus = {self.num_cpus!r}: must be >= 1 or null (the machine's)")
        if self.checkpoint_every < 0:
            raise ValueError(f"run.checkpoint_every = {self.checkpoint_every!r}: must be >= 0")


@dataclass(frozen=True)
class TuneSettings:
    """The Ray Tune sweep of ``--tune``: a grid over ``seeds`` and, for each ``grid`` entry
    (a ``training()`` argument), its listed values; every combination is one trial of
    ``iterations`` iterations (``None``: the run's). The best trial by ``metric`` (``mode``),
    its last reported value (episode returns are reported only in iterations where episodes
    end), becomes the run's policy. ``max_concurrent_trials``: trials at
    once (each takes 1 CPU plus its env runners'). Choose on training returns, or on a
    validation evaluation afterwards: never on the benchmark's test split."""

    seeds: tuple[int, ...] = (0, 1, 2)
    grid: dict[str, tuple[Any, ...]] = field(default_factory=dict)
    iterations: int | None = None
    metric: str = "env_runners/episode_return_mean"
    mode: Literal["max", "min"] = "max"
    max_concurrent_trials: int = 1

    def __post_init__(self) -> None:
        if not self.seeds or any(s < 0 for s in self.seeds) or len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"tune.seeds = {self.seeds!r}: must be distinct integers >= 0")
        if not isinstance(self.grid, Mapping):
            raise ValueError(f"tune.grid = {self.grid!r}: must be a mapping of training() arguments to lists")
        grid = {}
        for k, v in self.grid.items():
            if isinstance(v, (str, bytes)) or not isinstance(v, Sequence) or not v:
                raise ValueError(f"tune.grid.{k} = {v!r}: must be a non-empty list of values")
            grid[str(k)] = tuple(v)
        object.__setattr__(self, "grid", grid)
        if self.iterations is not None and self.iterations < 1:
            raise ValueError(f"tune.iterations = {self.iterations!r}: must be >= 1 or null (the run's)")
        if self.max_concurrent_trials < 1:
            raise ValueError(f"tune.max_concurrent_trials = {self.max_concurrent_trials!r}: must be >= 1")

    @property
    def n_trials(self) -> int:
        return len(self.seeds) * math.prod(len(v) for v in self.grid.values())


@dataclass(frozen=True)
class RLlibConfig:
    """One RLlib training run (see the module docstring)."""

    algo: str
    iterations: int
    seed: int = 0
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    env_runners: EnvRunnerSettings = field(default_factory=EnvRunnerSettings)
    training: dict[str, Any] = field(default_factory=dict)
    model: ModelSettings = field(default_factory=ModelSettings)
    run: RLlibRunSettings = field(default_factory=RLlibRunSettings)
    tune: TuneSettings = field(default_factory=TuneSettings)

    def __post_init__(self) -> None:
        if self.algo not in ALGOS:
            raise ConfigError(f"algo = {self.algo!r}: must be one of {ALGOS}")
        for name, low in (("iterations", 1), ("seed", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ConfigError(f"{name} = {v!r}: must be an integer >= {low}")
        object.__setattr__(self, "env_kwargs", dict(self.env_kwargs))
        object.__setattr__(self, "training", dict(self.training))
        self.env_config()  # a bad env keyword argument raises here

    def check_training_names(self) -> None:
        """``training`` and ``tune.grid`` keys against the algorithm's ``training()`` (imports ray)."""
        valid = training_names(self.algo)
        for where, keys in (("training", self.training), ("tune.grid", self.tune.grid)):
            for name in keys:
                if name in _OLD_STACK:
                    raise ConfigError(f"{where}.{name}: an old-API-stack setting; the new stack does not use it")
                if name not in valid:
                    close = difflib.get_close_matches(name, list(valid), n=1)
                    hint = f" (did you mean {close[0]!r}?)" if close else ""
                    raise ConfigError(f"{where}: unknown key {name!r}{hint}; valid: {', '.join(sorted(valid))}")

    def env_config(self):
        """The resolved, validated ``EnvConfig`` (as ``shockenv.agents.training.TrainConfig.env_config``)."""
        from shockenv.envs import make_config

        valid = list(inspect.signature(make_config).parameters)
        for name in self.env_kwargs:
            if name not in valid:
                close = difflib.get_close_matches(name, valid, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise ConfigError(f"env_kwargs: unknown key {name!r}{hint}; valid: {', '.join(sorted(valid))}")
        try:
            return make_config(**self.env_kwargs)
        except (ValueError, TypeError) as exc:
            raise ConfigError(f"env_kwargs: {exc}") from None

    def to_mapping(self) -> dict[str, Any]:
        """Plain nested values (YAML-safe), the inverse of :func:`rllib_config_from_mapping`."""
        return _plain(to_mapping(self))


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def rllib_config_from_mapping(raw: Mapping[str, Any]) -> RLlibConfig:
    """An :class:`RLlibConfig` from its plain mapping (a config file or a run's ``config.yaml``)."""
    if not isinstance(raw, Mapping):
        raise ConfigError(f"rllib config: expected a mapping, got {raw!r}")
    valid = [f.name for f in dataclasses.fields(RLlibConfig)]
    unknown = [str(k) for k in raw if k not in valid]
    if unknown:
        close = difflib.get_close_matches(unknown[0], valid, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ConfigError(f"rllib config: unknown key {unknown[0]!r}{hint}; valid: {', '.join(valid)}")
    for name in ("algo", "iterations"):
        if name not in raw:
            raise ConfigError(f"rllib config: {name} is required")
    kwargs = dict(raw)
    for name, cls in (("env_runners", EnvRunnerSettings), ("model", ModelSettings), ("run", RLlibRunSettings)):
        if name in kwargs and not isinstance(kwargs[name], cls):
            kwargs[name] = from_mapping(cls, kwargs[name] or {}, path=name)
    if "tune" in kwargs and not isinstance(kwargs["tune"], TuneSettings):
        block = dict(kwargs["tune"] or {})
        grid = block.pop("grid", None) or {}
        if not isinstance(grid, Mapping):
            raise ConfigError(f"tune.grid: expected a mapping of training() arguments to lists, got {grid!r}")
        tune = from_mapping(TuneSettings, block, path="tune")
        try:
            kwargs["tune"] = dataclasses.replace(tune, grid=dict(grid))
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
    for name in ("env_kwargs", "training"):
        if name in kwargs and not isinstance(kwargs[name], Mapping):
            raise ConfigError(f"{name}: expected a mapping, got {kwargs[name]!r}")
    for name in ("iterations", "seed"):
        v = kwargs.get(name)
        if isinstance(v, float) and v.is_integer():
            kwargs[name] = int(v)
    try:
        return RLlibConfig(**kwargs)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(f"rllib config: {exc}") from None


def load_rllib_config(path: str | Path | None = None, *, algo: str | None = None,
                      overrides: Sequence[str] | Mapping[str, Any] = (), seed: int | None = None,
                      iterations: int | None = None, fidelity: str | None = None,
                      check_names: bool = True) -> RLlibConfig:
    """Read an RLlib config file into an :class:`RLlibConfig`.

    ``path`` defaults to ``configs/train/rllib_<algo>.yaml``; ``algo``, if given, must match the
    file's. ``overrides`` (``dotted.key=value``: ``iterations``, ``seed``, ``env_kwargs.<name>``,
    ``training.<name>``, ``env_runners.<name>``, ``model.<name>``, ``run.<name>``, ``tune.<name>``)
    apply first, then the explicit arguments. ``check_names``: check the ``training`` names
    against the algorithm (imports ray). Errors are ``ConfigError`` naming the file and key.
    """
    if path is None:
        if algo is None:
            raise ConfigError("load_rllib_config: give a path or an algo")
        path = default_rllib_config_path(algo)
    path = Path(path)
    data = load_yaml_file(path)
    try:
        if algo is not None and data.get("algo", algo) != algo:
            raise ConfigError(f"algo = {data.get('algo')!r} in the file, {algo!r} asked for (--algo)")
        if algo is not None:
            data.setdefault("algo", algo)
        schema = {**override_schema(RLlibConfig), "env_kwargs": None, "training": None}
        schema["tune"] = {**schema["tune"], "grid": None}
        for key, value in parse_overrides(overrides):
            set_override(data, key, value, schema)
        for name, value in (("seed", seed), ("iterations", iterations)):
            if value is not None:
                data[name] = value
        if fidelity is not None:
            data.setdefault("env_kwargs", {})
            if data["env_kwargs"] is None:
                data["env_kwargs"] = {}
            data["env_kwargs"]["fidelity"] = fidelity
        config = rllib_config_from_mapping(data)
        if check_names:
            config.check_training_names()
        return config
    except ConfigError as exc:
        msg = str(exc)
        raise ConfigError(msg if msg.startswith(str(path)) else f"{path}: {msg}") from None
