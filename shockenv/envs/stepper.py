"""One compiled call per control step: valve targets, physics, health, observation rows, rewards.

``SimCore.step`` spends one dispatch here instead of a dozen Python-level operations (the valve
targets, the step counters, the observation and reward kernels' wrappers, the truncation test):
at the single env's rate that Python was over a third of a step. The call composes the kernels
that own each part (``kernel.advance_serial`` / ``advance_batch``,
``observation._observation_rows``, ``reward._reward_rows``, and ``valve_targets``, which maps the
actions for both paths) and adds no arithmetic of its own, so a step taken here is bit for bit the step of
the Python path that remains for the observations that need Python between physics and
observation (the road preview, whose profiles are Python objects, and the velocity estimates).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .._jit import NJIT
from . import kernel as kn
from .observation import _observation_rows
from .reward import _reward_rows


@njit(**NJIT)
def valve_targets(active: np.ndarray, actions: np.ndarray, targets: np.ndarray) -> None:
    """The valve targets (0 soft .. 1 firm) of the ``active`` cars from their actions in [-1, 1];
    both step paths set them here."""
    for i in range(actions.shape[0]):
        if active[i]:
            for j in range(actions.shape[1]):
                targets[i, j] = 0.5 * (actions[i, j] + 1.0)


@njit(**NJIT)
def control_step(parallel: bool, full: bool, active: np.ndarray, actions: np.ndarray, steps: np.ndarray,
                 last_actions: np.ndarray, max_steps: int, rewards: np.ndarray, truncated: np.ndarray,
                 ys: np.ndarray, ks: np.ndarray, n_sub: int, h: float, roads: np.ndarray, ps: np.ndarray,
                 targets: np.ndarray, cs: np.ndarray, act: np.ndarray, cmd_maps: np.ndarray, sos: np.ndarray,
                 wk_zs: np.ndarray, us: np.ndarray, fs: np.ndarray, jacs: np.ndarray, ws: np.ndarray,
                 pivs: np.ndarray, k1s: np.ndarray, k2s: np.ndarray, ytmps: np.ndarray, reports: np.ndarray,
                 status: np.ndarray, tol: np.ndarray, inps: np.ndarray,
                 obs_index: np.ndarray, obs_offset: np.ndarray, obs_gain: np.ndarray, valves: bool,
                 has_noise: bool, noise: np.ndarray, obs_scales: np.ndarray, history: np.ndarray,
                 reward_gain: np.ndarray, passive_terms: np.ndarray, weights: np.ndarray, comfort_col: int,
                 comfort2: float, travel2: float, relative: bool, terms: np.ndarray) -> int:
    """One control step of the ``active`` cars under ``actions`` (rows in [-1, 1]).

    The physics of every active car (in parallel over the cores if ``parallel``), then for each
    car that stepped healthily: its step count, its observation row pushed into its delay line
    ``history``, its reward terms into ``terms`` and reward into ``rewards`` (0 for the others),
    its action kept in ``last_actions``, and ``truncated`` set at ``max_steps``. Cars that failed
    keep their counters, delay line and last terms (the caller flags or raises). Returns how
    many active cars failed (their ``status`` says why)."""
    valve_targets(active, actions, targets)
    args = (ys, ks, n_sub, h, roads, ps, targets, cs, act, cmd_maps, sos, wk_zs, us, fs, jacs, ws, pivs, k1s, k2s,
            ytmps, reports, status, tol, inps)
    bad = kn.advance_batch(full, active, *args) if parallel else kn.advance_serial(full, active, *args)
    ids = np.flatnonzero(active & (status == kn.OK))  # the cars that stepped healthily
    m = ids.shape[0]
    stepped = np.empty(m, dtype=np.int64)
    for k in range(m):
        steps[ids[k]] += 1
        stepped[k] = steps[ids[k]]
    _observation_rows(ids, reports, cs, stepped, np.empty((m, 0)), obs_index, obs_offset, obs_gain, valves,
                      has_noise, noise, obs_scales, max_steps, history, ids)
    out = np.empty(m)
    _reward_rows(ids, reports, actions, last_actions, stepped, reward_gain, passive_terms, weights, comfort_col,
                 comfort2, travel2, relative, terms, out)
    rewards[:] = 0.0
    truncated[:] = False
    for k in range(m):
        i = ids[k]
        rewards[i] = out[k]
        truncated[i] = steps[i] >= max_steps
        for j in range(actions.shape[1]):
            last_actions[i, j] = actions[i, j]
    return bad
