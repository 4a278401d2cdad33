"""The sensors observation's optional rows: valve positions and velocity estimates.

``observation.sensor_estimates`` adds body, wheel and stroke-rate estimates made from the rows
the agent sees (delayed, noisy): checked step by step against the classic laws' own estimator
(``VelocityEstimator``) fed with those rows, against the true velocities on a noise-free road,
and for their signal classes. ``observation.sensor_valves`` adds the valves' positions.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import shockenv  # noqa: F401
from shockenv.agents.estimators import VelocityEstimator
from shockenv.envs import kernel as kn
from shockenv.envs import make_config
from shockenv.envs.observation import ESTIMATE_ROWS, obs_signals

OPTIONS = {"road_class": "C", "speed_mps": 20.0, "road_seed": 11}


def _env(*extra: str, **kwargs) -> gym.Env:
    return gym.make("MonoShock-v0", obs_mode="sensors",
                    overrides=["observation.sensor_estimates=true", *extra], **kwargs)


def _actions(n: int, seed: int = 2) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1, 1, (n, 2)).astype(np.float32)


@pytest.mark.parametrize("extra", [(), ("observation.accel_noise_std_mps2=0.05", "observation.height_noise_std_m=0.0005",
                                        "observation.delay_steps=2", "observation.sensor_pressures=true")],
                         ids=["clean", "noisy-delayed"])
def test_estimates_are_the_velocity_estimator_on_the_rows_the_agent_sees(extra):
    env = _env(*extra)
    names = [n for n, _, _ in env.unwrapped.observation_labels]
    assert names[-3:] == list(ESTIMATE_ROWS) and env.observation_space.shape == (len(names),)
    scale = {n: s for n, _, s in env.unwrapped.observation_labels}
    col = {n: names.index(n) for n in ("acc_sprung", "acc_unsprung", "ride_height", *ESTIMATE_ROWS)}
    obs, _ = env.reset(seed=0, options=OPTIONS)
    est = VelocityEstimator(1.0 / env.unwrapped.config.control_rate_hz)
    est.update(0.0, 0.0, float(obs[col["ride_height"]]) * scale["ride_height"])  # primes the last height
    est.body_velocity = est.wheel_velocity = est.relative_velocity = 0.0
    assert np.all(obs[[col[n] for n in ESTIMATE_ROWS]] == 0.0)
    for a in _actions(300):
        obs, *_ = env.step(a)
        seen = [float(obs[col[n]]) * scale[n] for n in ("acc_sprung", "acc_unsprung", "ride_height")]
        est.update(*seen)
        want = (est.body_velocity, est.wheel_velocity, est.relative_velocity)
        got = obs[[col[n] for n in ESTIMATE_ROWS]]
        # the env filters its float64 rows; the agent sees them as float32
        np.testing.assert_allclose(got, want, rtol=1e-4, atol=2e-5)


def test_estimates_follow_the_true_velocities_without_noise():
    """On a clean sensor the estimates track the true body velocity and stroke rate (the
    integrator's 0.1 Hz leak costs little at the body and wheel modes; the differentiated ride
    height lags by the 40 Hz low-pass and half a step, which random valve actions at 200 Hz feel)."""
    env = _env()
    names = [n for n, _, _ in env.unwrapped.observation_labels]
    env.reset(seed=0, options=OPTIONS)
    core = env.unwrapped.core
    est, true = [], []
    for a in _actions(1000):
        obs, *_ = env.step(a)
        est.append(obs[[names.index(n) for n in ESTIMATE_ROWS]])
        true.append(core.reports[0, [kn.R_VS, kn.R_VU, kn.R_V]])
    est, true = np.array(est[200:]), np.array(true[200:])  # after the integrator's start
    for j, name in enumerate(ESTIMATE_ROWS):
        r = np.corrcoef(est[:, j], true[:, j])[0, 1]
        assert r > (0.9 if name == "est_stroke_rate" else 0.95), f"{name}: correlation {r:.3f} with the true velocity"


def test_estimate_and_valve_rows_declare_their_signals():
    cfg = make_config(obs_mode="sensors", overrides=["observation.sensor_estimates=true",
                                                     "observation.sensor_valves=true"])
    assert obs_signals(cfg) == ("accelerometers", "ride_height", "valve_position")
    plain = make_config(obs_mode="sensors")
    assert obs_signals(plain) == ("accelerometers", "ride_height")


def test_valve_rows_are_the_valve_positions():
    env = _env("observation.sensor_valves=true")
    names = [n for n, _, _ in env.unwrapped.observation_labels]
    rows = [names.index(f"valve_{lab}") for lab in env.unwrapped.config.action.labels]
    env.reset(seed=0, options=OPTIONS)
    for a in _actions(50):
        obs, _, _, _, info = env.step(a)
        np.testing.assert_allclose(obs[rows], 2.0 * info["valve_position"] - 1.0, rtol=0, atol=1e-6)


@pytest.mark.parametrize("memory", [(), ("observation.sensor_wk=true", "observation.sensor_previous=true")],
                         ids=["estimates", "with-memory-rows"])
def test_vector_env_estimates_equal_the_single_envs(memory):
    """Also with the memory rows (tests/unit/test_sensor_memory.py), which are made beside the estimates."""
    n = 3
    extra = ("observation.accel_noise_std_mps2=0.05", *memory)
    venv = gym.make_vec("MonoShock-v0", num_envs=n, vectorization_mode="vector_entry_point", obs_mode="sensors",
                        overrides=["observation.sensor_estimates=true", *extra])
    singles = [_env(*extra) for _ in range(n)]
    obs, _ = venv.reset(seed=[0, 1, 2], options=OPTIONS)
    for i, e in enumerate(singles):
        np.testing.assert_array_equal(obs[i], e.reset(seed=i, options=OPTIONS)[0])
    for a in np.random.default_rng(4).uniform(-1, 1, (100, n, 2)).astype(np.float32):
        obs = venv.step(a)[0]
        for i, e in enumerate(singles):
            np.testing.assert_array_equal(obs[i], e.step(a[i])[0])


@pytest.mark.parametrize("flag", ["sensor_estimates", "sensor_valves", "sensor_pressures", "sensor_speed"])
def test_sensor_rows_outside_the_sensors_mode_are_refused(flag):
    with pytest.raises(ValueError, match=flag):
        make_config(overrides=[f"observation.{flag}=true"])


def test_speed_row_reads_the_episode_speed_and_is_no_signal_class():
    env = _env("observation.sensor_speed=true", "observation.delay_steps=2")
    names = [n for n, _, _ in env.unwrapped.observation_labels]
    assert names[-4:] == ["speed", *ESTIMATE_ROWS]
    assert obs_signals(env.unwrapped.config) == ("accelerometers", "ride_height")
    for speed in (12.5, 27.0):
        obs, _ = env.reset(seed=0, options={**OPTIONS, "speed_mps": speed})
        assert obs[names.index("speed")] * 30.0 == pytest.approx(speed, rel=1e-6)
        obs = env.step(np.zeros(2, np.float32))[0]
        assert obs[names.index("speed")] * 30.0 == pytest.approx(speed, rel=1e-6)
