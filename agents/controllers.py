"""Baseline damping controllers: passive settings and the classic semi-active laws.

Every controller here reads only measurable signals (``info["sensors"]``: body acceleration,
wheel acceleration, ride height) and estimates the velocities it needs with
``VelocityEstimator``, except the three oracle bounds registered here (``oracle``,
``oracle_ideal_valve``, ``oracle_preview``; agents/oracle.py), which read the true state (the
last also the true road ahead) and declare it.
Force-based laws (continuous skyhook, groundhook, hybrid) turn their desired force into a valve
firmness through the damper's own inverse map; switching laws (on-off skyhook, ADD, Mixed
SH-ADD) pick the firmest or softest setting.

Laws, with ``v_s`` body velocity, ``v_u`` wheel velocity, ``v = v_s - v_u`` stroke rate and
``a_s`` body acceleration:

* skyhook (Karnopp 1974): desired force on the body ``-c_sky v_s``, possible when ``v_s v > 0``;
* groundhook (Valasek et al. 1997): desired force on the wheel ``-c_gnd v_u``, possible when
  ``-v_u v > 0``;
* hybrid: ``-c (alpha v_s - (1 - alpha) v_u)`` on the body, possible when it opposes ``v``;
* acceleration-driven damping, ADD (Savaresi et al. 2005): firm when ``a_s v > 0``;
* Mixed SH-ADD (Savaresi and Spelta 2007): firm when ``v_s^2 <= alpha^2 a_s^2`` and ``a_s v > 0``,
  or when ``v_s^2 > alpha^2 a_s^2`` and ``v_s v > 0``; soft otherwise;
* skyhook with road preview (``skyhook_preview``, the classic preview baseline): desired force on
  the body ``-c_sky v_s + c_ff w_r``, ``w_r`` the road velocity the tyre meets ``preview_lead_s``
  ahead, estimated from the previewed road heights and the car's speed
  (``estimators.PreviewRoadVelocity``), possible when it opposes ``v``. The feed-forward acts
  before the tyre reaches a bump; its sign and size are tuned (scripts/tune_baselines.py), with
  ``c_ff = 0`` the law is skyhook. It reads the preview rows of the observation and runs in its
  own env (``env_overrides``: ``shockenv.PREVIEW_OBSERVATION``, as ``MonoShockPreview-v0``).
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from shockenv.config import ConfigError, from_mapping, load_yaml_file
from shockenv.resources import config_dir

from .estimators import PreviewRoadVelocity, VelocityEstimator
from .inverse import firmness_action, force_map
from .oracle import Oracle, OracleIdealValve, OraclePreview


@dataclass
class Passive:
    """A fixed valve setting: ``firmness`` in [0, 1], or the damper's nominal one if None."""

    name: str = "passive_nominal"
    firmness: float | None = None
    signals: typing.ClassVar[tuple[str, ...]] = ()  # reads nothing (agents/base.py: signals contract)

    def reset(self, env, dt_s: float) -> None:
        self._action = env.nominal_action() if self.firmness is None else firmness_action(self.firmness,
                                                                                             env.action_space.shape[0])

    def act(self, obs, info) -> np.ndarray:
        return self._action


@dataclass
class _SemiActive:
    """Shared plumbing: velocity estimation and the firmness limits."""

    signals: typing.ClassVar[tuple[str, ...]] = ("accelerometers", "ride_height")  # info["sensors"] only
    name: str = "semi_active"
    min_firmness: float = 0.0
    max_firmness: float = 1.0
    integrator_cutoff_hz: float = 0.1
    differentiator_cutoff_hz: float = 40.0
    # switching laws go firm only when their switching product (e.g. v_s * v) exceeds this [SI],
    # so the valves rest instead of chattering on round-off when the car stands still
    switch_threshold: float = 1e-4
    _est: VelocityEstimator | None = field(default=None, init=False, repr=False)

    def reset(self, env, dt_s: float) -> None:
        self._est = VelocityEstimator(dt_s, self.integrator_cutoff_hz, self.differentiator_cutoff_hz)
        self._size = env.action_space.shape[0]
        self._map = force_map(env.config.damper, env.config)

    def _observe(self, info) -> tuple[float, float, float, float]:
        s = info["sensors"]
        self._est.update(s["acc_sprung_mps2"], s["acc_unsprung_mps2"], s["ride_height_m"])
        e = self._est
        return e.body_velocity, e.wheel_velocity, e.relative_velocity, s["acc_sprung_mps2"]

    def _switch(self, product: float) -> np.ndarray:
        """Firmest setting when the switching product is positive (beyond the threshold)."""
        firm = product > self.switch_threshold
        return firmness_action(self.max_firmness if firm else self.min_firmness, self._size)

    def _force(self, force_on_body: float, v_rel: float) -> np.ndarray:
        """The firmness giving ``force_on_body`` if the damper can (it must oppose ``v_rel``)."""
        if force_on_body * v_rel >= 0.0:
            return firmness_action(self.min_firmness, self._size)
        s = self._map.firmness_for(v_rel, abs(force_on_body))
        return firmness_action(min(max(s, self.min_firmness), self.max_firmness), self._size)


@dataclass
class SkyhookOnOff(_SemiActive):
    name: str = "skyhook_on_off"

    def act(self, obs, info) -> np.ndarray:
        v_s, _, v, _ = self._observe(info)
        return self._switch(v_s * v)


@dataclass
class Skyhook(_SemiActive):
    name: str = "skyhook"
    c_sky_nspm: float = 3000.0

    def act(self, obs, info) -> np.ndarray:
        v_s, _, v, _ = self._observe(info)
        return self._force(-self.c_sky_nspm * v_s, v)


@dataclass
class Groundhook(_SemiActive):
    name: str = "groundhook"
    c_gnd_nspm: float = 3000.0

    def act(self, obs, info) -> np.ndarray:
        _, v_u, v, _ = self._observe(info)
        return self._force(self.c_gnd_nspm * v_u, v)  # -c v_u on the wheel = +c v_u on the body


@dataclass
class Hybrid(_SemiActive):
    name: str = "hybrid"
    c_nspm: float = 3000.0
    alpha: float = 0.7  # 1 = skyhook, 0 = groundhook

    def act(self, obs, info) -> np.ndarray:
        v_s, v_u, v, _ = self._observe(info)
        return self._force(-self.c_nspm * (self.alpha * v_s - (1.0 - self.alpha) * v_u), v)


@dataclass
class ADD(_SemiActive):
    name: str = "add"

    def act(self, obs, info) -> np.ndarray:
        _, _, v, a_s = self._observe(info)
        return self._switch(a_s * v)


@dataclass
class MixedSHADD(_SemiActive):
    name: str = "mixed_sh_add"
    alpha_s: float = 0.05  # ~1/(2 pi f*) with f* ~ 3 Hz, the SH/ADD crossover

    def act(self, obs, info) -> np.ndarray:
        v_s, _, v, a_s = self._observe(info)
        if v_s * v_s - (self.alpha_s * a_s) ** 2 <= 0.0:
            return self._switch(a_s * v)
        return self._switch(v_s * v)


def _preview_overrides() -> tuple[str, ...]:
    """Env overrides giving the benchmark's env MonoShockPreview-v0's observation, without the
    optional rows of signals the law does not declare (a policy's env may carry them)."""
    from shockenv import PREVIEW_OBSERVATION

    rows = tuple(f"observation.{k}={list(v) if isinstance(v, tuple) else v}" for k, v in PREVIEW_OBSERVATION.items())
    return rows + ("observation.sensor_pressures=false", "observation.sensor_valves=false")


@dataclass
class SkyhookPreview(Skyhook):
    """Skyhook plus a feed-forward of the previewed road velocity (see the module docstring).

    The skyhook part reads ``info["sensors"]`` through the same estimator as :class:`Skyhook`;
    the preview rows come from the observation (``road_ahead_<d>m``, noisy as the env's preview
    sensor is) and the speed from the car's speedometer (``info["speed_mps"]``, readable by every
    controller). ``road_velocity_ahead_mps`` and ``feed_forward_force_n`` keep the last step's
    estimate and feed-forward force.
    """

    signals: typing.ClassVar[tuple[str, ...]] = ("accelerometers", "ride_height", "preview")
    #: the benchmark runs this row in an env with the preview sensor (agents/benchmark/runner.py)
    env_overrides: typing.ClassVar[tuple[str, ...]] = _preview_overrides()
    name: str = "skyhook_preview"
    c_ff_nspm: float = 0.0
    preview_lead_s: float = 0.05
    preview_window_s: float = 0.05

    def reset(self, env, dt_s: float) -> None:
        super().reset(env, dt_s)
        labels = env.observation_labels
        rows = [i for i, (lab, _, _) in enumerate(labels) if lab.startswith("road_ahead_")]
        if not rows:
            raise ValueError(f"{self.name}: the env's observation has no road preview (road_ahead_<d>m rows); "
                             f"use MonoShockPreview-v0 or MonoShockEnv(overrides={list(self.env_overrides)!r})")
        self._rows = np.array(rows)
        self._row_scale_m = np.array([labels[i][2] for i in rows])
        self._preview = PreviewRoadVelocity(tuple(env.config.observation.preview_distances_m),
                                            self.preview_lead_s, self.preview_window_s)
        self.road_velocity_ahead_mps = 0.0
        self.feed_forward_force_n = 0.0

    def act(self, obs, info) -> np.ndarray:
        v_s, _, v, _ = self._observe(info)
        heights_m = np.asarray(obs, dtype=float)[self._rows] * self._row_scale_m
        self.road_velocity_ahead_mps = self._preview.estimate(heights_m, info["speed_mps"])
        self.feed_forward_force_n = self.c_ff_nspm * self.road_velocity_ahead_mps
        return self._force(-self.c_sky_nspm * v_s + self.feed_forward_force_n, v)


CONTROLLERS = {
    "passive": Passive,
    "skyhook_on_off": SkyhookOnOff,
    "skyhook": Skyhook,
    "groundhook": Groundhook,
    "hybrid": Hybrid,
    "add": ADD,
    "mixed_sh_add": MixedSHADD,
    "skyhook_preview": SkyhookPreview,  # reads the road preview: runs in its own env (env_overrides)
    # bounds, not baselines: true states no car measures (agents/oracle.py, signal class "oracle")
    "oracle": Oracle,
    "oracle_ideal_valve": OracleIdealValve,
    "oracle_preview": OraclePreview,  # also reads the true road ahead: the preview task's bound
}
#: the oracle bounds: shown beside the controllers, never counted as a baseline to beat
ORACLE_CONTROLLERS: tuple[str, ...] = ("oracle", "oracle_ideal_valve", "oracle_preview")


#: where tuned gains live, one YAML per controller (scripts/tune_baselines.py writes them)
AGENT_DIR = config_dir("agents")


# --------------------------------------------------------------------------- controllers
#: the passive settings: the damper's own setting, firmness 0 (softest), firmness 1 (firmest)
PASSIVE_SETTINGS: dict[str, float | None] = {"passive_nominal": None, "passive_soft": 0.0, "passive_firm": 1.0}
#: the default line-up (``passive`` of CONTROLLERS is passive_nominal under another name)
#: (the oracle rows need the true state, and the ideal-valve one its own env: opt in by name)
DEFAULT_CONTROLLERS: tuple[str, ...] = (*PASSIVE_SETTINGS, *(k for k in CONTROLLERS
                                                            if k != "passive" and k not in ORACLE_CONTROLLERS))


def available_controllers() -> list[str]:
    """Every controller name the benchmark knows."""
    return [*PASSIVE_SETTINGS, *CONTROLLERS]


def _controller_class(name: str) -> tuple[type, dict[str, Any]]:
    if name in PASSIVE_SETTINGS:
        return Passive, {"firmness": PASSIVE_SETTINGS[name]}
    if name in CONTROLLERS:
        return CONTROLLERS[name], {}
    raise ValueError(f"unknown controller {name!r}; known: {', '.join(available_controllers())}")


def _gain_schema(cls: type) -> type:
    """A frozen mirror of a controller dataclass's init fields, for strict YAML mapping."""
    hints = typing.get_type_hints(cls)
    spec = []
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        default = (dataclasses.field(default=f.default) if f.default is not dataclasses.MISSING
                   else dataclasses.field(default_factory=f.default_factory))
        spec.append((f.name, hints[f.name], default))
    return dataclasses.make_dataclass(f"{cls.__name__}Gains", spec, frozen=True)


def controller_gains(name: str, agents_dir: str | Path | None = None, *, required: bool = True) -> dict[str, Any]:
    """Tuned gains of ``name`` from ``<agents_dir>/<name>.yaml`` (default: the shipped
    ``configs/agents/``); the passive settings have none.

    The file's keys must be fields of the controller's dataclass, with values of their types;
    anything else raises :class:`shockenv.config.ConfigError`, and so does a missing file unless
    ``required`` is false: a law never runs on untuned defaults by accident.
    """
    cls, _ = _controller_class(name)
    if name in PASSIVE_SETTINGS or cls is Passive:
        return {}
    path = Path(AGENT_DIR if agents_dir is None else agents_dir) / f"{name}.yaml"
    if not path.is_file():
        if required:
            raise ConfigError(f"controller {name!r}: no gains file {path} (write it with "
                              "scripts/tune_baselines.py, or pass the gains explicitly)")
        return {}
    data = load_yaml_file(path)
    try:
        gains = from_mapping(_gain_schema(cls), data)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
    return {k: getattr(gains, k) for k in data}


def make_controller(name: str, gains: Mapping[str, Any] | None = None, *,
                    agents_dir: str | Path | None = None):
    """The controller ``name``: default gains, then ``<agents_dir>/<name>.yaml``, then ``gains``.

    The gains file must exist unless ``gains`` are given explicitly (see :func:`controller_gains`)."""
    cls, defaults = _controller_class(name)
    given: dict[str, Any] = {}
    if gains:
        try:
            checked = from_mapping(_gain_schema(cls), dict(gains))
        except ConfigError as exc:
            raise ConfigError(f"gains of {name!r}: {exc}") from None
        given = {k: getattr(checked, k) for k in gains}
    params = {**defaults, **controller_gains(name, agents_dir, required=not gains), **given}
    params["name"] = name  # results are keyed by the benchmark's name
    return cls(**params)
