"""The ``Controller`` protocol, the signals contract and the one rollout loop every controller and
benchmark uses.

**Signals contract.** Every controller declares what it reads in ``signals``, a tuple of
:data:`SIGNALS`: ``accelerometers`` (body and wheel acceleration), ``ride_height`` (suspension
travel), ``pressures`` (rod- and head-side chamber pressure), ``valve_position`` (the valves'
actual positions), ``preview`` (road ahead) or ``oracle`` (true states no car measures: absolute
velocities, tyre deflection, the env's internals). ``()`` reads nothing (a passive setting).
:func:`rollout` holds a controller to its declaration:

* ``info`` is a read-only view holding only the declared entries (and the car's clock and
  speed); reading another entry raises :class:`SignalError` (``[]``, ``get`` alike);
* the observation vector is handed over only if the declared signals cover every signal the
  env's observation carries (:func:`shockenv.envs.observation.obs_signals`; ``obs_mode="full"``
  is ``oracle``), else any use of it raises :class:`SignalError`;
* ``reset`` gets a view of the env with its configuration and spaces only, unless the
  controller declares ``oracle`` (then the env itself).

A controller without a ``signals`` declaration is rejected before its first step.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

#: per-step info entries a rollout records (see MonoShockEnv's info)
RECORDED = ("time_s", "acc_sprung_mps2", "acc_unsprung_mps2", "travel_m", "tyre_force_n", "damper_force_n",
            "p_rod_pa", "p_head_pa", "p_gas_pa", "road_height_m", "wk_acc_sq_mean_m2ps4", "wk_acc_4th_mean_m4ps8",
            "wk_acc_peak_mps2", "acc_sq_mean_m2ps4", "tyre_load_rel_sq_mean", "damper_work_j", "peak_pressure_pa",
            "cavitation", "bump_stop", "lift_off")

#: the signal classes a controller may declare (see the module docstring)
SIGNALS = ("accelerometers", "ride_height", "pressures", "valve_position", "preview", "oracle")
#: the info entries (and ``info["sensors"]`` entries) each measurable signal gives
SIGNAL_INFO: dict[str, tuple[str, ...]] = {
    "accelerometers": ("acc_sprung_mps2", "acc_unsprung_mps2"),
    "ride_height": ("travel_m", "ride_height_m"),
    "pressures": ("p_rod_pa", "p_head_pa"),
    "valve_position": ("valve_position",),
    "preview": (),  # road heights ahead come in the observation (obs_mode="sensors", preview_distances_m)
}
#: what every controller may read: the car's clock and speedometer
ALWAYS_READABLE = ("time_s", "speed_mps")


class SignalError(RuntimeError):
    """A controller read a signal it did not declare (or declared none)."""


def declared_signals(controller: Any) -> tuple[str, ...]:
    """The controller's ``signals`` declaration, checked; :class:`SignalError` if it has none."""
    name = getattr(controller, "name", type(controller).__name__)
    if not hasattr(controller, "signals"):
        raise SignalError(f"controller {name!r} ({type(controller).__name__}) declares no signals: give it "
                          f"signals = (...), the signals it reads, a tuple of {SIGNALS} (() for none)")
    sig = controller.signals
    if isinstance(sig, str) or not isinstance(sig, (tuple, list, frozenset, set)):
        raise SignalError(f"controller {name!r}: signals = {sig!r}: must be a tuple of {SIGNALS}")
    bad = [s for s in sig if s not in SIGNALS]
    if bad:
        raise SignalError(f"controller {name!r}: signals = {tuple(sig)!r}: unknown {bad}; known: {SIGNALS}")
    return tuple(s for s in SIGNALS if s in sig)


def signal_class(signals: tuple[str, ...] | list[str]) -> str:
    """One label for tables and plots: ``oracle``, ``none`` or the measurable signals joined by ``+``."""
    if "oracle" in signals:
        return "oracle"
    return "+".join(signals) if signals else "none"


def _info_owner(key: str) -> str:
    for sig, keys in SIGNAL_INFO.items():
        if key in keys:
            return sig
    return "oracle"


class SignalView(Mapping):
    """A read-only view of an info dict that holds only the entries of the declared signals.

    Reading an entry of the underlying dict that the signals do not cover raises
    :class:`SignalError` naming the entry and the signal it belongs to; keys the dict does not
    have raise ``KeyError`` as usual."""

    __slots__ = ("_SignalView__data", "_SignalView__allowed", "_SignalView__who")

    def __init__(self, data: Mapping[str, Any], allowed: frozenset[str], who: str) -> None:
        self.__data = data
        self.__allowed = allowed
        self.__who = who

    def __getitem__(self, key: str) -> Any:
        if key in self.__allowed and key in self.__data:
            value = self.__data[key]
            if isinstance(value, Mapping):
                return SignalView(value, self.__allowed, self.__who)
            return value
        if key in self.__data:
            raise SignalError(f"{self.__who} read info[{key!r}], a {_info_owner(key)!r} signal it did not declare")
        raise KeyError(key)

    def get(self, key: str, default: Any = None) -> Any:
        try:
            return self[key]
        except KeyError:
            return default

    def __contains__(self, key: object) -> bool:
        return key in self.__allowed and key in self.__data

    def __iter__(self) -> Iterator[str]:
        return (k for k in self.__data if k in self.__allowed)

    def __len__(self) -> int:
        return sum(1 for _ in self)

    def __repr__(self) -> str:
        return f"SignalView({dict(self)!r})"


class WithheldObservation:
    """Stands in for an observation vector that carries signals the controller did not declare:
    any use raises :class:`SignalError`."""

    __slots__ = ("_why",)

    def __init__(self, why: str) -> None:
        object.__setattr__(self, "_why", why)

    def _refuse(self, *args: Any, **kwargs: Any):
        raise SignalError(object.__getattribute__(self, "_why"))

    __array__ = __getitem__ = __iter__ = __len__ = __float__ = __array_ufunc__ = __array_function__ = _refuse
    __add__ = __sub__ = __mul__ = __truediv__ = __matmul__ = __radd__ = __rmul__ = __rmatmul__ = _refuse

    def __getattr__(self, name: str):
        raise SignalError(object.__getattribute__(self, "_why"))

    def __repr__(self) -> str:
        return "WithheldObservation()"


class EnvView:
    """What a controller without the ``oracle`` signal sees of the env in ``reset``: its
    configuration (vehicle, damper, action map), spaces, observation labels and nominal action."""

    _OPEN = ("config", "action_space", "observation_space", "observation_labels", "nominal_action", "spec",
             "metadata")

    def __init__(self, env: Any, who: str) -> None:
        object.__setattr__(self, "_env", env)
        object.__setattr__(self, "_who", who)

    def __getattr__(self, name: str) -> Any:
        if name in EnvView._OPEN:
            return getattr(object.__getattribute__(self, "_env"), name)
        if name == "unwrapped":
            return self
        raise SignalError(f"{object.__getattribute__(self, '_who')} read env.{name} in reset: the env's state "
                          f"is the 'oracle' signal (declared: only config, spaces and nominal_action are open)")

    def __setattr__(self, name: str, value: Any) -> None:
        raise SignalError(f"{object.__getattribute__(self, '_who')} tried to set env.{name}")


def guard(controller: Any, env: Any) -> tuple[tuple[str, ...], Any]:
    """Check ``controller``'s declaration against ``env`` (unwrapped): (signals, what reset gets)."""
    signals = declared_signals(controller)
    who = f"controller {getattr(controller, 'name', type(controller).__name__)!r} (signals {signals or '()'})"
    return signals, (env if "oracle" in signals else EnvView(env, who))


def readable_info(signals: tuple[str, ...]) -> frozenset[str]:
    """The info entries a controller declaring ``signals`` may read: its signals' entries,
    ``sensors`` and what every controller may read (:data:`ALWAYS_READABLE`)."""
    allowed = set(ALWAYS_READABLE) | {"sensors"}
    for s in signals:
        allowed.update(SIGNAL_INFO.get(s, ()))
    return frozenset(allowed)


def with_sensors(info: Mapping[str, Any]) -> dict[str, Any]:
    """``info`` with its ``sensors`` entry (:func:`sensors`), as controllers are handed it."""
    return dict(info, sensors=sensors(info))


class _Guard:
    """Per-episode filter of info and observation for one controller."""

    def __init__(self, controller: Any, base: Any) -> None:
        from shockenv.envs.observation import obs_signals

        self.signals, self.env_view = guard(controller, base)
        self.oracle = "oracle" in self.signals
        self.who = f"controller {getattr(controller, 'name', type(controller).__name__)!r}"
        self.allowed = readable_info(self.signals)
        carried = obs_signals(base.config)
        missing = [s for s in carried if s not in self.signals]
        self.obs_open = self.oracle or not missing
        self.why = (f"{self.who} read the observation, which carries {missing} (obs_mode="
                    f"{base.config.observation.mode!r}), signals it did not declare {self.signals}")

    def info(self, info: dict) -> Any:
        full = with_sensors(info)
        return full if self.oracle else SignalView(full, self.allowed, self.who)

    def obs(self, obs: np.ndarray) -> Any:
        return obs if self.obs_open else WithheldObservation(self.why)


@runtime_checkable
class Controller(Protocol):
    """A damping controller: called once per control step with what the car reports.

    ``reset`` starts an episode (``dt_s`` is the control period); ``act`` returns the action
    in the env's action space (-1 soft .. +1 firm per entry). ``signals`` declares what the
    controller reads (see the module docstring); :func:`rollout` enforces it.
    """

    name: str
    signals: tuple[str, ...]

    def reset(self, env: Any, dt_s: float) -> None: ...

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray: ...


def sensors(info: dict) -> dict[str, float]:
    """What a production car can measure (docs/references.md): body and wheel acceleration, ride
    height, and (with pressure sensors) the chamber pressures."""
    out = {"acc_sprung_mps2": info["acc_sprung_mps2"], "acc_unsprung_mps2": info["acc_unsprung_mps2"],
           "ride_height_m": info["travel_m"]}
    for k in ("p_rod_pa", "p_head_pa"):
        if k in info:
            out[k] = info[k]
    return out


@dataclass
class Episode:
    """A recorded episode: per-step series (name -> array), the rewards, the actions and the
    observations they were chosen from."""

    controller: str
    scenario: str
    dt_s: float
    series: dict[str, np.ndarray] = field(default_factory=dict)
    rewards: np.ndarray = field(default_factory=lambda: np.zeros(0))
    actions: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    valve_position: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    observations: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    @property
    def return_(self) -> float:
        return float(self.rewards.sum())


def rollout(env: Any, controller: Controller, *, seed: int | None = None, options: dict | None = None,
            scenario_name: str = "", max_steps: int | None = None) -> Episode:
    """Run one episode of ``controller`` on ``env`` (a MonoShockEnv, wrapped or not), holding the
    controller to its declared signals (see the module docstring)."""
    base = env.unwrapped
    gate = _Guard(controller, base)  # SignalError before the episode if nothing is declared
    obs, info = env.reset(seed=seed, options=options)
    dt = 1.0 / base.config.control_rate_hz
    controller.reset(gate.env_view, dt)
    limit = base.core.max_steps if max_steps is None else max_steps
    rows: dict[str, list] = {k: [] for k in RECORDED}
    rewards, actions, valves, observations = [], [], [], []
    for _ in range(limit):
        action = np.asarray(controller.act(gate.obs(obs), gate.info(info)), dtype=np.float32)
        observations.append(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        for k in RECORDED:
            rows[k].append(info[k])
        rewards.append(reward)
        actions.append(action)
        valves.append(info["valve_position"])
        if terminated or truncated:
            break
    return Episode(controller.name, scenario_name, dt, {k: np.asarray(v) for k, v in rows.items()},
                   np.asarray(rewards), np.asarray(actions), np.asarray(valves), np.asarray(observations))
