"""Batched MonoShock-v0: N cars stepped in one compiled call, in parallel over the cores.

``gymnasium.make_vec("MonoShock-v0", num_envs=N, vectorization_mode="vector_entry_point")``
creates it. An episode lasts ``episode_duration_s`` or ``max_episode_steps`` steps, whichever is
shorter, exactly as a single env under its TimeLimit. Autoreset is ``NEXT_STEP``
(``metadata["autoreset_mode"]`` and ``autoreset_mode``, as Gymnasium's own vector envs): the step
after an episode's end returns the first observation of the next one, with zero reward, and
ignores its action. The info has the single env's flat keys (``shockenv.envs.info``) as arrays
over the cars, each with its ``_key`` mask, after ``reset`` and ``step`` alike. Sub-environment ``i``
is seeded with ``seed + i`` (or the i-th of a list of seeds), so it follows exactly the
trajectory of a single ``MonoShock-v0`` reset with that seed and given the same actions.

Physics failures (the health guard, see ``MonoShockEnv``'s "Physics Failures") never raise
here and never reach the observations, rewards or infos: the failed car is flagged
(``info["physics_failure"]``, ``info["failure_reason"]``), truncated (reward 0, its observation
and info those of its last good step) and autoreset on the next step; the other cars step on
untouched and in sync. Every reset initialises every car: ``options["reset_mask"]`` selects the
cars to reset only once all have been reset (the first reset resets all and marks all).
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
        self._core = SimCore(cfg, num_envs, failures="flag")
        self.num_envs = self._core.n
        self.single_action_space = spaces.Box(-1.0, 1.0, (self._core.n_act,), dtype=np.float32)
        self.single_observation_space = spaces.Box(-np.inf, np.inf, (self._core.n_obs,), dtype=np.float32)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self.autoreset_mode = self.metadata["autoreset_mode"]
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
        """Reset every car. ``options`` apply to all; ``options["reset_mask"]`` resets only some
        (on the first reset every car is reset, whatever the mask, and the info marks all)."""
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        mask = np.ones(self.num_envs, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
        if mask.shape != (self.num_envs,):
            raise ValueError(f"options['reset_mask'] has shape {mask.shape}, expected ({self.num_envs},)")
        if not self._started:  # no car has a state yet: every one starts an episode
            mask = np.ones(self.num_envs, dtype=bool)
        seeds = seeds_for(seed, self.num_envs)
        for i in np.flatnonzero(mask):
            self._core.reset_car(int(i), self._rng(int(i), seeds[i]), options)
        self._autoreset[mask] = False
        self._started = True
        return self._core.observations(), self._core.infos(mask)

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        a = check_action(actions, (self.num_envs, self._core.n_act), "actions")
        core = self._core
        active = ~self._autoreset
        for i in np.flatnonzero(self._autoreset):
            core.reset_car(int(i), self._rng(int(i), None), None)
        rewards, truncations = core.step(a, active)
        terminations = np.zeros(self.num_envs, dtype=bool)
        self._autoreset = truncations.copy()
        infos = core.infos(np.ones(self.num_envs, dtype=bool))
        return core.observations(), rewards, terminations, truncations, infos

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
