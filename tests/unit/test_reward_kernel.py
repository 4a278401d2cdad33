"""The compiled reward (``RewardModel.step``) is its NumPy definition (``reference_terms`` and
``total``) bit for bit, for whole batches and subsets, with and without the passive reference."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shockenv.envs import kernel as kn
from shockenv.envs.config import make_config
from shockenv.envs.reward import RewardModel


@pytest.mark.parametrize("overrides", [[], ["reward.relative_to_passive=true"], ["reward.comfort_weighting=none"],
                                       ["action.mode=preload", "action.channels=separate"]])
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 6), subset=st.booleans())
def test_compiled_reward_is_the_numpy_definition(overrides, seed, n, subset):
    cfg = make_config(overrides=overrides)
    rng = np.random.default_rng(seed)
    compiled, reference = RewardModel(cfg, n), RewardModel(cfg, n)
    gain = rng.uniform(0.1, 10.0, (n, 2))
    passive = rng.uniform(0.0, 2.0, compiled.passive_terms.shape)
    for model in (compiled, reference):
        model.gain[:], model.passive_terms[:] = gain, passive
    reports = rng.uniform(0.0, 5.0, (n, kn.N_REPORT))
    actions = rng.uniform(-1.0, 1.0, (n, cfg.action.size))
    last = rng.uniform(-1.0, 1.0, (n, cfg.action.size))
    all_steps = rng.integers(1, cfg.max_episode_steps + 5, n)
    cars = np.flatnonzero(rng.random(n) < 0.5) if subset else slice(None)
    if subset and cars.size == 0:
        cars = np.array([0])
    steps = all_steps[cars]
    rewards = compiled.step(cars, reports, actions, last, steps)
    terms = reference.reference_terms(cars, reports, actions, last, steps)
    assert rewards.tobytes() == reference.total(terms).tobytes()
    assert compiled.terms.tobytes() == reference.terms.tobytes()
