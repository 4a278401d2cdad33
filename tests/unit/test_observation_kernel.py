"""The compiled observation step (``ObservationModel.measure_push``) is ``push(measure(...))``
bit for bit: full and sensors layouts, noise, delay, whole batches and subsets."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shockenv.envs import kernel as kn
from shockenv.envs.config import make_config
from shockenv.envs.observation import ObservationModel

LAYOUTS = [[], ["observation.mode=sensors"],
           ["observation.mode=sensors", "observation.sensor_pressures=true", "observation.accel_noise_std_mps2=0.3",
            "observation.height_noise_std_m=0.001", "observation.pressure_noise_std_pa=2e4", "observation.delay_steps=3"],
           ["action.channels=separate"]]


@pytest.mark.parametrize("overrides", LAYOUTS)
@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 5), subset=st.booleans(), pushes=st.integers(1, 6))
def test_compiled_observation_is_measure_then_push(overrides, seed, n, subset, pushes):
    cfg = make_config(overrides=overrides)
    rng = np.random.default_rng(seed)
    compiled, reference = ObservationModel(cfg, n), ObservationModel(cfg, n)
    assert compiled.compiled
    for i in range(n):
        compiled.draw_noise(i, np.random.default_rng(seed + i))
        reference.draw_noise(i, np.random.default_rng(seed + i))
        first = rng.normal(size=compiled.size)
        compiled.start(i, first)
        reference.start(i, first)
    for _ in range(pushes):
        reports = rng.uniform(0.0, 3e6, (n, kn.N_REPORT))
        cs = rng.uniform(0.0, 1.0, (n, cfg.action.size))
        cars = np.flatnonzero(rng.random(n) < 0.5) if subset else slice(None)
        if subset and cars.size == 0:
            cars = np.array([n - 1])
        ids = np.arange(n)[cars]
        steps = rng.integers(0, cfg.max_episode_steps + 3, ids.size)
        compiled.measure_push(ids, reports, cs, steps)
        reference.push(cars, reference.measure(cars, reports, cs, None, [None] * n, steps))
        assert compiled.history.tobytes() == reference.history.tobytes()
