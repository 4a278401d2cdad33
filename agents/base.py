"""The ``Controller`` protocol and the one rollout loop every controller and benchmark uses."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

#: per-step info entries a rollout records (see MonoShockEnv's info)
RECORDED = ("time_s", "acc_sprung_mps2", "acc_unsprung_mps2", "travel_m", "tyre_force_n", "damper_force_n",
            "p_rod_pa", "p_head_pa", "p_gas_pa", "road_height_m", "wk_acc_sq_mean_m2ps4", "wk_acc_4th_mean_m4ps8",
            "wk_acc_peak_mps2", "acc_sq_mean_m2ps4", "tyre_load_rel_sq_mean", "damper_work_j", "peak_pressure_pa",
            "cavitation", "bump_stop", "lift_off")


@runtime_checkable
class Controller(Protocol):
    """A damping controller: called once per control step with what the car reports.

    ``reset`` starts an episode (``dt_s`` is the control period); ``act`` returns the action
    in the env's action space (-1 soft .. +1 firm per entry). Controllers read only the
    measurable signals in ``info["sensors"]`` unless they say otherwise.
    """

    name: str

    def reset(self, env: Any, dt_s: float) -> None: ...

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray: ...


def sensors(info: dict) -> dict[str, float]:
    """What a production car measures (docs/references.md): body and wheel acceleration, ride height."""
    return {"acc_sprung_mps2": info["acc_sprung_mps2"], "acc_unsprung_mps2": info["acc_unsprung_mps2"],
            "ride_height_m": info["travel_m"]}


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
    """Run one episode of ``controller`` on ``env`` (a MonoShockEnv, wrapped or not)."""
    base = env.unwrapped
    obs, info = env.reset(seed=seed, options=options)
    dt = 1.0 / base.config.control_rate_hz
    controller.reset(base, dt)
    limit = base.core.max_steps if max_steps is None else max_steps
    rows: dict[str, list] = {k: [] for k in RECORDED}
    rewards, actions, valves, observations = [], [], [], []
    info = dict(info, sensors=sensors(info))
    for _ in range(limit):
        action = np.asarray(controller.act(obs, info), dtype=np.float32)
        observations.append(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        info = dict(info, sensors=sensors(info))
        for k in RECORDED:
            rows[k].append(info[k])
        rewards.append(reward)
        actions.append(action)
        valves.append(info["valve_position"])
        if terminated or truncated:
            break
    return Episode(controller.name, scenario_name, dt, {k: np.asarray(v) for k, v in rows.items()},
                   np.asarray(rewards), np.asarray(actions), np.asarray(valves), np.asarray(observations))
