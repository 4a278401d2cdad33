"""The compiled reward (``RewardModel.step``) is the reward's NumPy definition bit for bit, for
whole batches and subsets, with and without the passive reference. The definition, written here
as the test's oracle: per car the comfort term (gain x comfort mean square / comfort scale^2),
the tyre term (gain x squared relative tyre load), each less the passive car's at that step when
``relative_to_passive``, the travel term (bump-stop mean square / travel scale^2) and the action
rate (sum of squared action changes); the reward is minus their weighted sum."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shockenv.envs import kernel as kn
from shockenv.envs.config import make_config
from shockenv.envs.reward import TERMS, RewardModel


def numpy_definition(model: RewardModel, cars, reports, actions, last_actions, steps):
    """(terms, rewards) of ``cars`` in NumPy, whole-column arithmetic."""
    rc = model.config
    r, g = reports[cars], model.gain[cars]
    da = actions[cars] - last_actions[cars]
    action_rate = da[:, 0] * da[:, 0]
    for j in range(1, da.shape[1]):
        action_rate += da[:, j] * da[:, j]
    terms = np.empty((r.shape[0], len(TERMS)))
    terms[:, 0] = g[:, 0] * r[:, model.comfort_column] / rc.comfort_scale_mps2 ** 2
    terms[:, 1] = g[:, 1] * r[:, kn.R_TYRE2]
    if rc.relative_to_passive:
        ids = np.arange(reports.shape[0])[cars]
        terms[:, :2] -= model.passive_terms[ids, np.minimum(steps, model.passive_terms.shape[1]) - 1]
    terms[:, 2] = r[:, kn.R_BUMP2] / rc.travel_scale_m ** 2
    terms[:, 3] = action_rate
    acc = model.weights[0] * terms[:, 0]
    for j in range(1, len(TERMS)):
        acc += model.weights[j] * terms[:, j]
    return terms, -acc


@pytest.mark.parametrize("overrides", [[], ["reward.relative_to_passive=true"], ["reward.comfort_weighting=none"],
                                       ["action.mode=preload", "action.channels=separate"]])
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 6), subset=st.booleans())
def test_compiled_reward_is_the_numpy_definition(overrides, seed, n, subset):
    cfg = make_config(overrides=overrides)
    rng = np.random.default_rng(seed)
    model = RewardModel(cfg, n)
    model.gain[:] = rng.uniform(0.1, 10.0, (n, 2))
    model.passive_terms[:] = rng.uniform(0.0, 2.0, model.passive_terms.shape)
    reports = rng.uniform(0.0, 5.0, (n, kn.N_REPORT))
    actions = rng.uniform(-1.0, 1.0, (n, cfg.action.size))
    last = rng.uniform(-1.0, 1.0, (n, cfg.action.size))
    all_steps = rng.integers(1, cfg.max_episode_steps + 5, n)
    cars = np.flatnonzero(rng.random(n) < 0.5) if subset else slice(None)
    if subset and cars.size == 0:
        cars = np.array([0])
    steps = all_steps[cars]
    expected_terms, expected_rewards = numpy_definition(model, cars, reports, actions, last, steps)
    rewards = model.step(cars, reports, actions, last, steps)
    assert rewards.tobytes() == expected_rewards.tobytes()
    assert model.terms[cars].tobytes() == expected_terms.tobytes()
    others = np.ones(n, dtype=bool)
    others[cars] = False
    assert not model.terms[others].any()  # cars not addressed keep their (zero) terms
