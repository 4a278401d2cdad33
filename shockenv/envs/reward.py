"""Reward model: the named reward terms of each car's control step and their weighted sum.

``RewardModel`` owns the per-road gains (``RewardConfig.normalise_by``), the passive reference
series (``RewardConfig.relative_to_passive``) and each car's terms of its last step (zero after a
reset). It reads the stepping core's report rows; the passive damper's series on a road is
computed by the core (it steps a car) and handed to ``start``. Cars are addressed by an index
array or a slice, with the same arithmetic either way, so a car in a batch is rewarded bitwise
as it would be alone.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .._jit import NJIT_EXACT
from ..road.iso8608 import ISO8608_GD_N0, gd_n0
from . import kernel as kn
from .config import EnvConfig
from .observation import Cars
from .scenario import Scenario

#: the reward terms, in the order of ``RewardModel.terms``' columns
TERMS = ("comfort", "road_holding", "travel", "action_rate")
# RewardConfig.normalise_by: reference road of "road_intensity" (ISO 8608 class C at 20 m/s), and
# the floors of the passive means of "passive"
_REFERENCE_ROAD_INTENSITY = ISO8608_GD_N0["C"] * 20.0
_PASSIVE_FLOOR_ACC2 = 1e-6  # (m/s^2)^2
_PASSIVE_FLOOR_TYRE2 = 1e-6


class RewardModel:
    """Reward terms and rewards of ``n`` cars under one configuration (see module docstring)."""

    def __init__(self, config: EnvConfig, n: int) -> None:
        rc = self.config = config.reward
        self.weights = np.array([rc.weights[k] for k in TERMS])
        self.comfort_column = kn.R_AW2 if rc.comfort_weighting == "wk" else kn.R_AS2
        self.needs_passive = rc.normalise_by == "passive" or rc.relative_to_passive
        self.gain = np.ones((n, 2))  # per car: factors on comfort, road holding (normalise_by)
        # per car and step: the passive car's comfort and road-holding terms, gain applied
        # (relative_to_passive; zero otherwise)
        self.passive_terms = np.zeros((n, config.max_episode_steps if rc.relative_to_passive else 1, 2))
        self.terms = np.zeros((n, len(TERMS)))  # each car's terms of its last step
        self._every = np.arange(n)  # the rows of a whole-batch step
        self._rewards = np.zeros(n)
        # the kernel's constants (_reward_rows): comfort column and scale^2, travel scale^2
        self._consts = (self.comfort_column, rc.comfort_scale_mps2 ** 2, rc.travel_scale_m ** 2,
                        bool(rc.relative_to_passive))

    def start(self, i: int, sc: Scenario, passive: np.ndarray | None) -> None:
        """A new episode of car ``i`` on scenario ``sc``; ``passive`` is the passive damper's
        (comfort mean square, squared relative tyre load) per step on its road, if needed."""
        rc = self.config
        self.gain[i] = self._gain(sc, passive)
        if rc.relative_to_passive:
            self.passive_terms[i, :, 0] = self.gain[i, 0] * passive[:, 0] / rc.comfort_scale_mps2 ** 2
            self.passive_terms[i, :, 1] = self.gain[i, 1] * passive[:, 1]
        self.terms[i] = 0.0

    def _gain(self, sc: Scenario, passive: np.ndarray | None) -> tuple[float, float]:
        how = self.config.normalise_by
        if how == "road_intensity" and sc.profile is None and sc.road_class is not None:
            g = _REFERENCE_ROAD_INTENSITY / (gd_n0(sc.road_class) * sc.speed_mps)
            return g, g
        if how == "passive":
            acc2, tyre2 = passive.mean(axis=0)
            return (self.config.comfort_scale_mps2 ** 2 / max(acc2, _PASSIVE_FLOOR_ACC2),
                    1.0 / max(tyre2, _PASSIVE_FLOOR_TYRE2))
        return 1.0, 1.0

    def step(self, cars: Cars, reports: np.ndarray, actions: np.ndarray, last_actions: np.ndarray,
             steps: np.ndarray) -> np.ndarray:
        """Store the terms of ``cars`` after their step ``steps`` (>= 1, one per addressed car) and
        return their rewards (rows), minus the weighted sum of the terms (``_reward_rows``)."""
        ids = self._every if isinstance(cars, slice) else cars
        out = self._rewards[:ids.shape[0]]
        col, comfort2, travel2, relative = self._consts
        _reward_rows(ids, reports, actions, last_actions, steps, self.gain, self.passive_terms, self.weights, col,
                     comfort2, travel2, relative, self.terms, out)
        return out.copy()


@njit(**NJIT_EXACT)
def _reward_rows(ids: np.ndarray, reports: np.ndarray, actions: np.ndarray, last_actions: np.ndarray,
                 steps: np.ndarray, gain: np.ndarray, passive_terms: np.ndarray, weights: np.ndarray, comfort_col: int,
                 comfort2: float, travel2: float, relative: bool, terms: np.ndarray, rewards: np.ndarray) -> None:
    """The reward terms of the cars ``ids`` (row k: car ``ids[k]`` after its step ``steps[k]``)
    into ``terms[ids]`` and their rewards, minus the weighted sum added in the order of ``TERMS``,
    into ``rewards[:len(ids)]``. Per car one fixed order of operations, so a car in a batch is
    rewarded bitwise as it would be alone."""
    n_passive = passive_terms.shape[1]
    for k in range(ids.shape[0]):
        i = ids[k]
        da = actions[i, 0] - last_actions[i, 0]
        action_rate = da * da
        for j in range(1, actions.shape[1]):
            da = actions[i, j] - last_actions[i, j]
            action_rate += da * da
        t0 = gain[i, 0] * reports[i, comfort_col] / comfort2
        t1 = gain[i, 1] * reports[i, kn.R_TYRE2]
        if relative:
            s = min(steps[k], n_passive) - 1
            t0 -= passive_terms[i, s, 0]
            t1 -= passive_terms[i, s, 1]
        terms[i, 0], terms[i, 1] = t0, t1
        terms[i, 2] = reports[i, kn.R_BUMP2] / travel2
        terms[i, 3] = action_rate
        acc = weights[0] * terms[i, 0]
        for j in range(1, terms.shape[1]):
            acc += weights[j] * terms[i, j]
        rewards[k] = -acc
