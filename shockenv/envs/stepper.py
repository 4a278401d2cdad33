"""One compiled call per control step: valve targets, physics, health, observation rows, rewards.

``SimCore.step`` spends one dispatch here instead of a dozen Python-level operations (the valve
targets, the step counters, the observation and reward kernels' wrappers, the truncation test):
at the single env's rate that Python was over a third of a step. The call composes the kernels
that own each part (``kernel.advance_serial`` / ``advance_batch``,
``observation._observation_rows``, ``reward._reward_rows``, and ``valve_targets``, which maps the
actions for both paths) and adds no arithmetic of its own, so a step taken here is bit for bit the step of
the Python path that remains for the observations that need Python between physics and
observation (the road preview, whose profiles are Python objects, and the velocity estimates).

The call's 34 arrays (``PACKED``) reach it as two buffers and a layout table
(``shockenv.envs.arena``): numba unboxes each array argument on every call, and passing them
one by one cost 4-5 µs of the single env's ~55 µs step.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .._jit import NJIT
from . import kernel as kn
from .arena import view1, view2, view3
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


#: the arrays of a control step, packed into two buffers (``shockenv.envs.arena``) so that its
#: compiled call takes three arguments for all of them: (owner, attribute) with owner ``core``
#: (the ``SimCore``), ``obs`` (its ``ObservationModel``) or ``reward`` (its ``RewardModel``)
PACKED = (("core", "ys"), ("core", "ks"), ("core", "roads"), ("core", "ps"), ("core", "targets"), ("core", "cs"),
          ("core", "act"), ("core", "cmd_maps"), ("core", "sos"), ("core", "wk_zs"), ("core", "us"), ("core", "fs"),
          ("core", "jacs"), ("core", "ws_"), ("core", "pivs"), ("core", "k1s"), ("core", "k2s"), ("core", "ytmps"),
          ("core", "reports"), ("core", "status"), ("core", "solver_tol"), ("core", "inps"), ("core", "steps"),
          ("core", "last_action"), ("obs", "_index"), ("obs", "_offset"), ("obs", "_gain"), ("obs", "noise"),
          ("obs", "_scales"), ("obs", "history"), ("reward", "gain"), ("reward", "passive_terms"),
          ("reward", "weights"), ("reward", "terms"))
(YS, KS, ROADS, PS, TARGETS, CS, ACT, CMD_MAPS, SOS, WK_ZS, US, FS, JACS, WS, PIVS, K1S, K2S, YTMPS, REPORTS, STATUS,
 TOL, INPS, STEPS, LAST_ACTIONS, OBS_INDEX, OBS_OFFSET, OBS_GAIN, NOISE, OBS_SCALES, HISTORY, REWARD_GAIN,
 PASSIVE_TERMS, WEIGHTS, TERMS) = range(len(PACKED))


@njit(**NJIT)
def control_step(parallel: bool, full: bool, active: np.ndarray, actions: np.ndarray, max_steps: int,
                 rewards: np.ndarray, truncated: np.ndarray, f64: np.ndarray, i64: np.ndarray, layout: np.ndarray,
                 n_sub: int, h: float, valves: bool, has_noise: bool, comfort_col: int, comfort2: float,
                 travel2: float, relative: bool) -> int:
    """One control step of the ``active`` cars under ``actions`` (rows in [-1, 1]).

    The physics of every active car (in parallel over the cores if ``parallel``), then for each
    car that stepped healthily: its step count, its observation row pushed into its delay line
    ``history``, its reward terms into ``terms`` and reward into ``rewards`` (0 for the others),
    its action kept in ``last_actions``, and ``truncated`` set at ``max_steps``. Cars that failed
    keep their counters, delay line and last terms (the caller flags or raises). Returns how
    many active cars failed (their ``status`` says why). The arrays named in ``PACKED`` are
    read from the buffers ``f64`` and ``i64`` at their rows of ``layout``."""
    ks = view1(i64, layout, KS)
    pivs = view2(i64, layout, PIVS)
    status = view1(i64, layout, STATUS)
    steps = view1(i64, layout, STEPS)
    obs_index = view1(i64, layout, OBS_INDEX)
    ys = view2(f64, layout, YS)
    roads = view3(f64, layout, ROADS)
    ps = view2(f64, layout, PS)
    targets = view2(f64, layout, TARGETS)
    cs = view2(f64, layout, CS)
    act = view1(f64, layout, ACT)
    cmd_maps = view3(f64, layout, CMD_MAPS)
    sos = view2(f64, layout, SOS)
    wk_zs = view3(f64, layout, WK_ZS)
    us = view2(f64, layout, US)
    fs = view2(f64, layout, FS)
    jacs = view3(f64, layout, JACS)
    ws = view3(f64, layout, WS)
    k1s = view2(f64, layout, K1S)
    k2s = view2(f64, layout, K2S)
    ytmps = view2(f64, layout, YTMPS)
    reports = view2(f64, layout, REPORTS)
    tol = view1(f64, layout, TOL)
    inps = view3(f64, layout, INPS)
    last_actions = view2(f64, layout, LAST_ACTIONS)
    obs_offset = view1(f64, layout, OBS_OFFSET)
    obs_gain = view1(f64, layout, OBS_GAIN)
    noise = view3(f64, layout, NOISE)
    obs_scales = view1(f64, layout, OBS_SCALES)
    history = view3(f64, layout, HISTORY)
    reward_gain = view2(f64, layout, REWARD_GAIN)
    passive_terms = view3(f64, layout, PASSIVE_TERMS)
    weights = view1(f64, layout, WEIGHTS)
    terms = view2(f64, layout, TERMS)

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
