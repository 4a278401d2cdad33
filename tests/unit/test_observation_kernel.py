"""The compiled observation step (``ObservationModel.measure_push``, and ``measure`` at reset) is
the observation's NumPy definition bit for bit: full and sensors layouts, noise, delay, preview,
whole batches and subsets. The definition, the test's oracle: report entries offset (pressures
by the gas charge) and scaled, valve positions ``2 c - 1`` (full mode), the preview rows, then
each row's noise over its scale; the delay line moves on by one step and takes the new row."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shockenv.envs import kernel as kn
from shockenv.envs.config import make_config
from shockenv.envs.observation import ROAD_SCALE_M, ObservationModel

LAYOUTS = [[], ["observation.mode=sensors"],
           ["observation.mode=sensors", "observation.sensor_pressures=true", "observation.accel_noise_std_mps2=0.3",
            "observation.height_noise_std_m=0.001", "observation.pressure_noise_std_pa=2e4", "observation.delay_steps=3"],
           ["action.channels=separate"],
           ["observation.mode=sensors", "observation.preview_distances_m=[0.5, 1.0, 2.5]",
            "observation.preview_noise_std_m=0.002", "observation.delay_steps=2"]]


class WavyRoad:
    def height(self, x):
        return 0.01 * np.sin(np.asarray(x))


def numpy_measure(model: ObservationModel, cars, reports, cs, x_m, profiles, steps):
    r = reports[cars]
    obs = np.empty((r.shape[0], model.size))
    m = model._index.size
    obs[:, :m] = (r[:, model._index] - model._offset) * model._gain
    k = m
    if model._valves:
        obs[:, k:k + model.n_act] = 2.0 * cs[cars] - 1.0
        k += model.n_act
    ids = np.arange(reports.shape[0])[cars]
    for row, i in enumerate(ids):
        obs[row, k:] = (profiles[i].height(x_m[row] + model.preview_m) - r[row, kn.R_ZR]) / ROAD_SCALE_M
    if model.has_noise:
        obs += model.noise[ids, np.minimum(steps, model.max_steps)] / model._scales
    return obs


def numpy_push(model: ObservationModel, cars, obs):
    if model.delay:
        model.history[cars, :-1] = model.history[cars, 1:]
    model.history[cars, -1] = obs


@pytest.mark.parametrize("overrides", LAYOUTS)
@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 5), subset=st.booleans(), pushes=st.integers(1, 6))
def test_compiled_observation_is_the_numpy_definition(overrides, seed, n, subset, pushes):
    cfg = make_config(overrides=overrides)
    rng = np.random.default_rng(seed)
    compiled, reference = ObservationModel(cfg, n), ObservationModel(cfg, n)
    profiles = [WavyRoad()] * n
    for i in range(n):
        compiled.draw_noise(i, np.random.default_rng(seed + i))
        reference.draw_noise(i, np.random.default_rng(seed + i))
        first = rng.normal(size=compiled.size)
        compiled.start(i, first, 20.0)
        reference.start(i, first, 20.0)
    for _ in range(pushes):
        reports = rng.uniform(0.0, 3e6, (n, kn.N_REPORT))
        cs = rng.uniform(0.0, 1.0, (n, cfg.action.size))
        cars = np.flatnonzero(rng.random(n) < 0.5) if subset else slice(None)
        if subset and cars.size == 0:
            cars = np.array([n - 1])
        ids = np.arange(n)[cars]
        steps = rng.integers(0, cfg.max_episode_steps + 3, ids.size)
        x_m = rng.uniform(0.0, 100.0, ids.size)
        expected = numpy_measure(reference, cars, reports, cs, x_m, profiles, steps)
        assert compiled.measure(cars, reports, cs, x_m, profiles, steps).tobytes() == expected.tobytes()
        compiled.measure_push(ids, reports, cs, x_m, profiles, steps)
        numpy_push(reference, cars, expected)
        assert compiled.history.tobytes() == reference.history.tobytes()
