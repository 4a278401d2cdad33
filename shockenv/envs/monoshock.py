"""MonoShock-v0: a quarter car on a road, its semi-active damper the thesis's monotube model."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..solvers import SolverError
from .config import EnvConfig, make_config
from .core import Scenario, SimCore


class MonoShockEnv(gym.Env):
    """A quarter car whose semi-active damper is the thesis's physical monotube model.

    ## Description
    One corner of a car (sprung mass on a coil spring and the damper, unsprung mass on a tyre
    that can lift off, progressive bump stops) drives over a road at constant speed. The
    damper is the 8-state monotube model (chamber pressures, port flows behind check valves,
    disk blow-off valves with bleed slots, floating piston with stiction, nitrogen gas,
    cavitation, entrained air; ``fidelity="reduced"`` makes the port-valve chains
    quasi-static). The agent sets the valves every control step, as a continuously variable
    damper does: the blow-off (pilot) pressure and/or the bleed area. Semi-activity comes from
    the physics: the damper can only dissipate, and there is no force action.

    ## Action Space
    ``Box(-1, 1, (n,), float32)``, -1 softest, +1 firmest; the entries depend on
    ``action_mode`` and ``action_channels`` (default ``both``/``shared``: n = 2):

    | entry | drives | soft (-1) | firm (+1) | unit |
    |---|---|---|---|---|
    | ``blow_off`` | blow-off pressure P_bo of both valves (linear) | 0.02e6 | 0.4e6 | Pa |
    | ``bleed`` | bleed area of both valves (geometric) | 3.0e-5 | 3.0e-6 | m^2 |

    The damping force this gives (steady state, either direction): soft 59 / 332 / 1011 N,
    nominal (the thesis valve) 289 / 1399 / 2564 N, firm 580 / 1768 / 2946 N at 0.1 / 0.5 /
    1.0 m/s.

    ``separate`` channels give rebound and compression their own entries. The command is held
    over the control step and reaches the valve through a first-order lag (10 ms) with a rate
    limit. Actions outside [-1, 1] are clipped to the space (Gymnasium convention); NaN or
    infinite actions raise ``ValueError``.

    ## Observation Space
    ``Box(-inf, inf, (m,), float32)``; each entry is (quantity - offset) / scale:

    | ``obs_mode="full"`` | unit | offset | scale |
    |---|---|---|---|
    | rod-side, head-side, gas pressure | Pa | gas charge pressure | 1e6 |
    | sprung, unsprung velocity; stroke rate | m/s | 0 | 1 |
    | stroke (suspension deflection, + extension) | m | 0 | 0.1 |
    | sprung acceleration | m/s^2 | 0 | 10 |
    | valve positions, one per action entry | 1 | 0.5 | 0.5 |

    ``obs_mode="sensors"``: sprung acceleration (scale 10 m/s^2), unsprung acceleration
    (100 m/s^2), ride height (0.1 m), optionally rod and head pressures, with optional noise
    and delay. Optional road preview: heights ahead relative to the road under the tyre (0.05 m).

    ## Rewards
    ``r = -(w_comfort * a_w^2 / (1 m/s^2)^2 + w_road_holding * (dF_t / F_static)^2
    + w_travel * (bump-stop compression / 0.01 m)^2 + w_action_rate * |a - a_prev|^2)``, the
    first three averaged over the physics substeps of the step, ``a_w`` the ISO 2631-1
    Wk-weighted body acceleration. Defaults (1, 0.5, 1, 0.01) favour comfort; every term is
    returned in ``info`` as ``reward_<term>`` (e.g. ``info["reward_comfort"]``; the info is
    flat, with the same keys after ``reset`` and ``step``, see ``shockenv.envs.info``).
    ``reward.normalise_by`` divides the comfort and road-holding terms per road: by the ISO 8608
    road intensity (``road_intensity``), or by the passive damper's episode means on the same
    road (``passive``; the terms are then ratios to passive, 1 for the damper's own setting);
    ``reward.relative_to_passive`` subtracts the passive damper's terms step by step (same
    optimum, less variance), see ``RewardConfig``.

    ## Starting State
    Static equilibrium at ride height (damper at mid-stroke, chambers at the gas charge
    pressure, floating piston stuck), the valves at the damper's nominal setting, on a road
    drawn at reset: ISO 8608 class (default A-D) and speed (default 10-30 m/s), with random
    humps, potholes and steps on top if ``road.events_per_km`` > 0, from the
    environment's seeded generator, or fixed with ``reset(options=...)``: ``road_class``,
    ``speed_mps``, ``road_seed``, ``road_profile`` (a ``shockenv.road.RoadProfile``) or
    ``scenario`` (a ``shockenv.envs.Scenario``). The car is the configured one, or with
    ``randomisation`` set one drawn at each reset around it (sprung mass, tyre stiffness, gas
    charge, valve wear, entrained air); ``car`` (a ``shockenv.scenario.CarVariant``, also
    ``Scenario.car``) pins the episode's car. ``info["car_*"]`` reports it, with its static tyre
    load ``car_static_tyre_force_n``.

    ## Episode End
    There is no terminal state. Episodes are truncated after ``episode_duration_s`` (default
    10 s = 2000 steps at 200 Hz) or at the registration's ``max_episode_steps`` (2000),
    whichever comes first; for longer episodes pass both, e.g.
    ``gymnasium.make("MonoShock-v0", episode_duration_s=20, max_episode_steps=4000)``.

    ## Physics Failures
    No NaN or infinite value ever reaches an observation, reward or info. After every step a
    health guard checks the car: a step the solver rejects, a non-finite state or output, a
    chamber or the gas at zero volume (the stroke limit, or a numerical blow-up inside the
    stroke), or a pressure above the model's validity bound (0.1 x the oil's bulk modulus,
    where its linearised state equation stops holding). This single env then raises
    ``shockenv.solvers.SolverError`` naming what happened, the time and the state, and needs
    ``reset()`` before the next step. The vector envs (``MonoShockVectorEnv`` and the SB3
    ``MonoShockSB3VecEnv``) instead flag the car (``info["physics_failure"]``,
    ``info["failure_reason"]``), truncate its episode (reward 0, observation and info those of
    its last good step) so that it autoresets, and step the other cars on untouched.

    ## Arguments
    ``gymnasium.make("MonoShock-v0", **kwargs)`` with

    | argument | default | meaning |
    |---|---|---|
    | ``config`` | None | an ``EnvConfig``, a mapping or a YAML path (see configs/env/) |
    | ``fidelity`` | "full" | "full" or "reduced" damper |
    | ``vehicle`` | "thesis_corner" | ``VehicleParams``, YAML path or name in configs/vehicle |
    | ``damper`` | thesis set | ``DamperParams``, YAML path or name in configs/damper |
    | ``road_classes``, ``speed_mps`` | A-D, 10-30 | road draw at reset (a speed or (low, high)) |
    | ``action_mode`` | "both" | "preload", "bleed" or "both" |
    | ``action_channels`` | "shared" | "shared" or "separate" (rebound/compression) |
    | ``obs_mode`` | "full" | "full" or "sensors" |
    | ``control_rate_hz`` | 200 | control steps per second |
    | ``physics_step_s`` | 2.5e-4 | physics substep (must divide the control period) |
    | ``overrides=["solver_mode=..."]`` | "adaptive" | "adaptive": error-controlled ROS2 within each substep (``solver_rtol``, default 2e-2); "fixed": one ROS2 step per substep, at most 4e-4 s |
    | ``overrides=["solver_jacobian_reuse=..."]`` | 0 | adaptive steps that may reuse one factorised Jacobian (0 to 64; 16: 1.16x faster, cars with entrained air excepted) |
    | ``reward_weights`` | see Rewards | mapping term -> weight |
    | ``overrides`` | None | dotted ``"key=value"`` strings applied to the EnvConfig |
    | ``render_mode`` | None | "rgb_array" |

    ## Rendering
    ``render_mode="rgb_array"`` returns a 640x480 frame of the car on the road with a cut-away
    damper (chambers coloured by pressure, valve openings, warnings). ``RecordVideo`` works
    (with moviepy installed); at the default 200 Hz and ``render_fps = 50`` its video plays at a
    quarter of real time, which suits the fast damper motions.

    ## Version History
    * v0: initial release.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, config: EnvConfig | str | Path | Mapping | None = None, render_mode: str | None = None,
                 **kwargs: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}: must be None or one of {self.metadata['render_modes']}")
        self.config = make_config(config, **kwargs)
        self.render_mode = render_mode
        self._core = SimCore(self.config, 1)
        n_act = self._core.n_act
        self.action_space = spaces.Box(-1.0, 1.0, (n_act,), dtype=np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (self._core.n_obs,), dtype=np.float32)
        self._active = np.ones(1, dtype=bool)
        self._action_shape = self.action_space.shape
        # the step's buffers: the checked action (one row), and the core's reward and truncation
        # (no view of them is kept: a pickled copy would have it as an array of its own)
        self._actions = np.zeros((1, n_act))
        self._outcome = (np.zeros(1), np.zeros(1, dtype=bool))
        self._renderer = None
        self._needs_reset = True

    @property
    def core(self) -> SimCore:
        return self._core

    @property
    def observation_labels(self) -> tuple[tuple[str, str, float], ...]:
        """(name, unit, scale) of each observation entry."""
        return self._core.obs_labels

    def nominal_action(self) -> np.ndarray:
        """The action that holds the damper's own (passive nominal) valve setting."""
        return self._core.nominal_action()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._core.reset_car(0, self.np_random, options)
        self._needs_reset = False
        return self._core.observation(0), self._core.info(0)

    def step(self, action):
        if self._needs_reset:
            raise RuntimeError("call reset() before step()")
        check_action(action, self._action_shape, "action", self._actions[0])
        try:
            rewards, truncated = self._core.step(self._actions, self._active, self._outcome)
        except SolverError:
            self._needs_reset = True  # the state is that of the failed step: start a new episode
            raise
        return self._core.observation(0), float(rewards[0]), False, bool(truncated[0]), self._core.info(0)

    def __getstate__(self) -> dict:
        """The whole state (pickle, ``copy.deepcopy``): a copy continues the episode exactly as the
        original would; only the renderer is left out (rebuilt on the next ``render()``)."""
        state = self.__dict__.copy()
        state["_renderer"] = None
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from .render import Renderer
        if self._renderer is None:
            self._renderer = Renderer(640, 480)
        return self._renderer.draw(frame_data(self._core, 0))

    def close(self) -> None:
        if getattr(self, "_renderer", None) is not None:
            self._renderer.close()
            self._renderer = None


def check_action(action, shape: tuple[int, ...], name: str, out: np.ndarray | None = None) -> np.ndarray:
    """The action as float64, clipped to [-1, 1] (written into ``out``, a float64 array of
    ``shape``, if given); wrong shapes and NaN/inf raise ``ValueError``.

    A single env's action (a 1-D float array of a few entries) is checked as Python floats,
    cheaper than numpy reductions: a finite sum means no NaN or inf, and the range check decides
    the clip. Other input (larger arrays, other dtypes, lists) is converted to float64 first and
    takes one min and one max (finite min + max: no NaN or inf)."""
    if (type(action) is np.ndarray and action.ndim == 1 and action.dtype.kind == "f" and action.shape == shape
            and action.size <= 8):
        values = action.tolist()
        if math.isfinite(sum(values)) and -1.0 <= min(values) and max(values) <= 1.0:
            if out is None:
                return np.array(values)
            out[:] = values
            return out
    a = np.asarray(action, dtype=np.float64)
    if a.shape != shape:
        raise ValueError(f"{name} has shape {np.shape(action)}, expected {shape}")
    lo, hi = a.min(), a.max()
    if not math.isfinite(lo + hi) and not np.isfinite(a).all():
        raise ValueError(f"{name} = {np.asarray(action)!r}: contains NaN or infinite values")
    if not (-1.0 <= lo and hi <= 1.0):
        a = a.clip(-1.0, 1.0)
    if out is None:
        return a
    out[...] = a
    return out


def frame_data(core: SimCore, i: int):
    """The renderer's view of car ``i``."""
    from . import kernel as kn
    from .render import FrameData
    r = core.reports[i]
    cfg = core.config
    x_now = core.speeds[i] * core.ks[i] * core.h
    road_x = np.linspace(-2.0, 4.0, 121)
    road_z = core.profiles[i].height(x_now + road_x) if core.profiles[i] is not None else np.zeros_like(road_x)
    bs = cfg.vehicle.bump_stops
    return FrameData(
        time_s=float(core.ks[i] * core.h), speed_mps=float(core.speeds[i]), road_x_m=road_x, road_z_m=road_z,
        z_road_m=float(r[kn.R_ZR]), z_sprung_m=float(r[kn.R_ZS]), z_unsprung_m=float(r[kn.R_ZU]),
        stroke_m=float(r[kn.R_X]), stroke_limits_m=bs.contact_strokes_m,
        p_rod_pa=float(r[kn.R_PR]), p_head_pa=float(r[kn.R_PH]), p_gas_pa=float(r[kn.R_PG]),
        p_vapour_pa=cfg.damper.fluid.vapour_pressure_pa,
        cavitating_rod=bool(core.ys[i, 4] < cfg.damper.fluid.vapour_pressure_pa),
        cavitating_head=bool(core.ys[i, 5] < cfg.damper.fluid.vapour_pressure_pa),
        valve_command=tuple(float(c) for c in core.cs[i]), valve_labels=cfg.action.labels,
        blowoff_open_rebound=bool(r[kn.R_BO_R]), blowoff_open_compression=bool(r[kn.R_BO_C]),
        tyre_force_n=float(r[kn.R_FT]), static_tyre_force_n=cfg.vehicle.static_tyre_force_n,
        damper_force_n=float(r[kn.R_FD]), sprung_acc_mps2=float(r[kn.R_AS]), lift_off=bool(r[kn.R_ANY_LIFT]),
        bump_stop=bool(r[kn.R_ANY_BUMP]))


__all__ = ["MonoShockEnv", "Scenario", "check_action", "make_config"]
