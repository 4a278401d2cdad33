"""Batched MonoShock-v0: N cars stepped in one compiled call, in parallel over the cores.

``gymnasium.make_vec("MonoShock-v0", num_envs=N, vectorization_mode="vector_entry_point")``
creates it. An episode lasts ``episode_duration_s`` or ``max_episode_steps`` steps, whichever is
shorter, exactly as a single env under its TimeLimit. Autoreset is ``NEXT_STEP`` (the step after an episode's end returns the first
observation of the next one, with zero reward, and ignores its action). Sub-environment ``i``
is seeded with ``seed + i`` (or the i-th of a list of seeds), so it follows exactly the
trajectory of a single ``MonoShock-v0`` reset with that seed and given the same actions.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .config import EnvConfig
from .core import SimCore
from .monoshock import check_action, frame_data, make_config

INFO_KEYS = ("damper_force_n", "p_rod_pa", "p_head_pa", "p_gas_pa", "tyre_force_n", "travel_m", "acc_sprung_mps2",
             "road_height_m", "speed_mps", "time_s")
FLAG_KEYS = ("cavitation", "bump_stop", "lift_off")


def seeds_for(seed: int | Sequence[int | None] | None, n: int) -> list[int | None]:
    """Per-environment seeds: ``seed + i`` for an int, the list itself, or all None."""
    if seed is None:
        return [None] * n
    if isinstance(seed, (int, np.integer)):
        return [int(seed) + i for i in range(n)]
    seeds = list(seed)
    if len(seeds) != n:
        raise ValueError(f"seed: got {len(seeds)} seeds for {n} environments")
    return seeds


class MonoShockVectorEnv(VectorEnv):
    """``num_envs`` MonoShock-v0 cars in one batched, compiled step (see module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, config: EnvConfig | str | Path | Mapping | None = None,
                 render_mode: str | None = None, max_episode_steps: int | None = None, **kwargs: Any) -> None:
        cfg = make_config(config, **kwargs)
        if max_episode_steps is not None:  # as for the single env under TimeLimit: the shorter wins
            if not (isinstance(max_episode_steps, (int, np.integer)) and max_episode_steps >= 1):
                raise ValueError(f"max_episode_steps = {max_episode_steps!r}: must be an integer >= 1")
            if max_episode_steps < cfg.max_episode_steps:
                cfg = replace(cfg, episode_duration_s=max_episode_steps / cfg.control_rate_hz)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}: must be None or one of {self.metadata['render_modes']}")
        self.config = cfg
        self.render_mode = render_mode
        self._core = SimCore(cfg, num_envs)
        self.num_envs = self._core.n
        self.single_action_space = spaces.Box(-1.0, 1.0, (self._core.n_act,), dtype=np.float32)
        self.single_observation_space = spaces.Box(-np.inf, np.inf, (self._core.n_obs,), dtype=np.float32)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._started = False
        self._renderer = None

    @property
    def core(self) -> SimCore:
        return self._core

    def _rng(self, i: int, seed: int | None) -> np.random.Generator:
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)
        return self._rngs[i]

    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict | None = None):
        """Reset every car. ``options`` apply to all; ``options["reset_mask"]`` resets only some."""
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        mask = np.ones(self.num_envs, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
        if mask.shape != (self.num_envs,):
            raise ValueError(f"options['reset_mask'] has shape {mask.shape}, expected ({self.num_envs},)")
        seeds = seeds_for(seed, self.num_envs)
        for i in np.flatnonzero(mask):
            self._core.reset_car(int(i), self._rng(int(i), seeds[i]), options)
        self._autoreset[mask] = False
        self._started = True
        return self._observations(), self._infos(mask, None)

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        a = check_action(actions, (self.num_envs, self._core.n_act), "actions")
        core = self._core
        active = ~self._autoreset
        for i in np.flatnonzero(self._autoreset):
            core.reset_car(int(i), self._rng(int(i), None), None)
        core.set_actions(a, active)
        core.advance(active)
        rewards = np.zeros(self.num_envs)
        terms_all = {k: np.zeros(self.num_envs) for k in core.config.reward.weights}
        idx = np.flatnonzero(active)
        weights = core.config.reward.weights
        for k, v in core.reward_terms_batch(idx, a).items():
            terms_all[k][idx] = v
            rewards[idx] -= weights[k] * v
        core.last_action[idx] = a[idx]
        truncations = active & (core.steps >= core.max_steps)
        terminations = np.zeros(self.num_envs, dtype=bool)
        self._autoreset = truncations.copy()
        infos = self._infos(np.ones(self.num_envs, dtype=bool), terms_all, active)
        return self._observations(), rewards, terminations, truncations, infos

    def _observations(self) -> np.ndarray:
        return self._core.history[:, 0].astype(np.float32)

    def _infos(self, mask: np.ndarray, terms: dict | None, active: np.ndarray | None = None) -> dict:
        r = self._core.reports
        from . import kernel as kn
        cols = {"damper_force_n": kn.R_FD, "p_rod_pa": kn.R_PR, "p_head_pa": kn.R_PH, "p_gas_pa": kn.R_PG,
                "tyre_force_n": kn.R_FT, "travel_m": kn.R_X, "acc_sprung_mps2": kn.R_AS, "road_height_m": kn.R_ZR}
        infos: dict[str, Any] = {}
        for key, col in cols.items():
            infos[key], infos["_" + key] = r[:, col].copy(), mask.copy()
        infos["speed_mps"], infos["_speed_mps"] = self._core.speeds.copy(), mask.copy()
        infos["time_s"], infos["_time_s"] = self._core.ks * self._core.h, mask.copy()
        for key, col in (("cavitation", kn.R_ANY_CAV), ("bump_stop", kn.R_ANY_BUMP), ("lift_off", kn.R_ANY_LIFT)):
            infos[key], infos["_" + key] = r[:, col] > 0, mask.copy()
        infos["valve_position"], infos["_valve_position"] = self._core.cs.copy(), mask.copy()
        sums = {"acc_unsprung_mps2": kn.R_AU, "wk_acc_sq_mean_m2ps4": kn.R_AW2, "wk_acc_4th_mean_m4ps8": kn.R_AW4,
                "wk_acc_peak_mps2": kn.R_AWPEAK, "acc_sq_mean_m2ps4": kn.R_AS2, "tyre_load_rel_sq_mean": kn.R_TYRE2,
                "damper_work_j": kn.R_EDISS, "peak_pressure_pa": kn.R_PEAK_P}
        for key, col in sums.items():
            infos[key], infos["_" + key] = r[:, col].copy(), mask.copy()
        infos["valve_command"] = {
            "blow_off_rebound_pa": r[:, kn.R_U0].copy(), "blow_off_compression_pa": r[:, kn.R_U1].copy(),
            "bleed_area_rebound_m2": r[:, kn.R_U2].copy(), "bleed_area_compression_m2": r[:, kn.R_U3].copy(),
            **{f"_{k}": mask.copy() for k in ("blow_off_rebound_pa", "blow_off_compression_pa",
                                              "bleed_area_rebound_m2", "bleed_area_compression_m2")}}
        infos["_valve_command"] = mask.copy()
        infos["blowoff_open"], infos["_blowoff_open"] = np.stack([r[:, kn.R_BO_R] > 0, r[:, kn.R_BO_C] > 0], 1), mask.copy()
        if terms is not None:
            m = active if active is not None else mask
            infos["reward_terms"] = {**terms, **{"_" + k: m.copy() for k in terms}}
            infos["_reward_terms"] = m.copy()
        return infos

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from .render import Renderer
        if self._renderer is None:
            self._renderer = Renderer(640, 480)
        return self._renderer.draw(frame_data(self._core, 0))

    def close_extras(self, **kwargs) -> None:
        if getattr(self, "_renderer", None) is not None:  # also when __init__ raised early
            self._renderer.close()
            self._renderer = None
