"""The road-preview task: the noisy preview sensor, MonoShockPreview-v0, and the skyhook_preview law.

Checks: the preview rows are the profile's heights ahead when the sensor is noise-free; the noise
has the configured standard deviation (tolerance from the sample size), is seeded and touches only
the preview rows; bad values are named; the registered variant passes Gymnasium's and SB3's
checkers and takes kwargs on top of its defaults; the preview law's feed-forward responds to a
step in the road before the tyre reaches it, is plain skyhook without feed-forward, and is held to
its signals declaration.
"""

from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import shockenv
from shockenv.agents.base import SignalError, rollout
from shockenv.agents.controllers import SkyhookPreview, make_controller
from shockenv.agents.estimators import PreviewRoadVelocity
from shockenv.config import ConfigError
from shockenv.envs import MonoShockEnv, make_config
from shockenv.envs.config import ObservationConfig
from shockenv.envs.observation import ROAD_SCALE_M, obs_signals
from shockenv.road import RoadProfile

ENV_ID = "MonoShockPreview-v0"
DISTANCES = shockenv.PREVIEW_OBSERVATION["preview_distances_m"]
NOISE_FREE = ["observation.preview_noise_std_m=0.0"]
ISO = {"road_class": "C", "speed_mps": 20.0, "road_seed": 7}


def _flat(length_m: float = 400.0) -> RoadProfile:
    return RoadProfile(np.array([0.0, length_m]), np.zeros(2))


def _step_road(x0_m: float, height_m: float = 0.05, ramp_m: float = 1.0) -> RoadProfile:
    """Level road, then a ramp up by ``height_m`` over ``ramp_m`` starting at ``x0_m``."""
    return RoadProfile(np.array([0.0, x0_m, x0_m + ramp_m, 400.0]), np.array([0.0, 0.0, height_m, height_m]))


def _preview_rows(env) -> np.ndarray:
    return np.array([i for i, (lab, _, _) in enumerate(env.unwrapped.observation_labels)
                     if lab.startswith("road_ahead_")])


# --- the sensor ------------------------------------------------------------------------------------
def test_noise_free_preview_rows_are_the_profile_heights_ahead():
    env = gym.make(ENV_ID, overrides=NOISE_FREE)
    rows = _preview_rows(env)
    assert len(rows) == len(DISTANCES)
    obs, info = env.reset(seed=0, options=ISO)
    profile = env.unwrapped.core.profiles[0]
    d = np.asarray(DISTANCES)
    for k in range(60):
        x = info["speed_mps"] * info["time_s"]
        expected = (profile.height(x + d) - profile.height(x)) / ROAD_SCALE_M
        assert np.abs(expected).max() > 0.05  # a rough road: the rows are not trivially zero
        np.testing.assert_allclose(obs[rows], expected, rtol=1e-6, atol=1e-6)
        obs, _, _, _, info = env.step(env.action_space.sample())
    env.close()


def test_preview_noise_has_the_configured_std_and_only_on_the_preview_rows():
    std_m = 0.003
    cfg = dict(episode_duration_s=2.0, overrides=[f"observation.preview_noise_std_m={std_m}"])
    noisy = gym.make(ENV_ID, **cfg)
    clean = gym.make(ENV_ID, episode_duration_s=2.0, overrides=NOISE_FREE)
    rows = _preview_rows(noisy)
    opts = {"road_profile": _flat(), "speed_mps": 20.0}
    a, _ = noisy.reset(seed=3, options=opts)
    b, _ = clean.reset(seed=3, options=opts)
    noise, others = [a[rows] * ROAD_SCALE_M], []
    others.append((a, b))
    action = np.zeros(noisy.action_space.shape, dtype=np.float32)
    for _ in range(399):
        a = noisy.step(action)[0]
        b = clean.step(action)[0]
        noise.append(a[rows] * ROAD_SCALE_M)
        others.append((a, b))
    e = np.asarray(noise, dtype=float)  # a flat road: the rows hold the noise alone
    n = e.size  # 4000 samples: the sample std's relative standard error is 1/sqrt(2 n) = 1.1 %
    assert abs(e.std() / std_m - 1.0) < 5.0 / np.sqrt(2 * n)
    assert abs(e.mean()) < 5.0 * std_m / np.sqrt(n)
    # white: neither neighbouring rows nor consecutive steps correlate (|r| < 5 / sqrt(n) each)
    assert abs(np.corrcoef(e[:, :-1].ravel(), e[:, 1:].ravel())[0, 1]) < 5.0 / np.sqrt(n)
    assert abs(np.corrcoef(e[:-1].ravel(), e[1:].ravel())[0, 1]) < 5.0 / np.sqrt(n)
    # the other rows (accelerometers, ride height) are exactly those of the noise-free sensor
    keep = np.setdiff1d(np.arange(a.size), rows)
    for x, y in others:
        assert x[keep].tobytes() == y[keep].tobytes()
    noisy.close()
    clean.close()


def test_preview_noise_is_seeded_through_reset_and_applies_in_full_mode_too():
    env = MonoShockEnv(episode_duration_s=0.5, overrides=["observation.preview_distances_m=[1.0, 2.0]",
                                                          "observation.preview_noise_std_m=0.01"])
    assert env.config.observation.mode == "full"
    opts = {"road_profile": _flat(), "speed_mps": 10.0}
    first = env.reset(seed=11, options=opts)[0]
    again = env.reset(seed=11, options=opts)[0]
    other = env.reset(seed=12, options=opts)[0]
    assert first.tobytes() == again.tobytes()
    assert not np.array_equal(first[-2:], other[-2:]) and np.all(first[-2:] != 0.0)
    assert np.array_equal(first[:-2], other[:-2])  # the full mode's states carry no noise


@pytest.mark.parametrize("value", [-0.001, float("nan"), float("inf"), 2.0])
def test_bad_preview_noise_is_named(value):
    with pytest.raises(ValueError, match="preview_noise_std_m"):
        ObservationConfig(preview_noise_std_m=value)
    with pytest.raises(ConfigError, match="preview_noise_std_m"):
        make_config(overrides=[f"observation.preview_noise_std_m={value}"])


# --- the registered variant --------------------------------------------------------------------------
def test_registered_variant_defaults_and_kwargs_on_top():
    env = gym.make(ENV_ID)
    ob = env.unwrapped.config.observation
    assert ob.mode == "sensors" and ob.preview_distances_m == DISTANCES
    assert ob.preview_noise_std_m == shockenv.PREVIEW_OBSERVATION["preview_noise_std_m"] > 0
    assert env.spec.max_episode_steps == 2000
    assert env.observation_space.shape == (3 + len(DISTANCES) + 4,)  # + speed and three estimates
    assert obs_signals(env.unwrapped.config) == ("accelerometers", "ride_height", "preview")
    # kwargs change the defaults, they do not replace them
    two = gym.make(ENV_ID, overrides=["observation.preview_distances_m=[1.0, 3.0]"], fidelity="reduced")
    assert two.unwrapped.config.observation.preview_distances_m == (1.0, 3.0)
    assert two.unwrapped.config.observation.mode == "sensors" and two.unwrapped.config.fidelity == "reduced"
    assert two.observation_space.shape == (3 + 2 + 4,)
    # the plain env is untouched, and the vector entry point gives the same layout
    assert gym.make("MonoShock-v0").unwrapped.config.observation.preview_distances_m == ()
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    assert venv.single_observation_space.shape == (3 + len(DISTANCES) + 4,)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (2, 3 + len(DISTANCES) + 4) and np.isfinite(obs).all()
    venv.close()


def test_registered_variant_passes_gymnasium_and_sb3_checkers():
    from gymnasium.utils.env_checker import check_env

    env = gym.make(ENV_ID)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*Box observation space m.*infinity")
        check_env(env.unwrapped, skip_render_check=True)
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3.check_env(gym.make(ENV_ID))


def test_registered_variant_with_module_prefix_in_fresh_interpreter():
    code = ("import sys, gymnasium as gym\n"
            "assert 'shockenv' not in sys.modules\n"
            f"env = gym.make('shockenv:{ENV_ID}')\n"
            "obs, _ = env.reset(seed=0)\n"
            "print('OK', obs.shape)\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=180)
    assert res.returncode == 0, res.stderr
    assert f"OK ({3 + len(DISTANCES) + 4},)" in res.stdout


# --- the preview law -----------------------------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(slope=st.floats(-0.2, 0.2), speed=st.floats(0.5, 60.0), lead=st.floats(0.0, 0.5), window=st.floats(0.0, 0.3))
def test_preview_road_velocity_of_a_ramp_is_speed_times_slope(slope, speed, lead, window):
    """On a road of constant slope every finite difference is exact: V s, whatever the window."""
    est = PreviewRoadVelocity(DISTANCES, lead, window)
    assert est.estimate(slope * np.asarray(DISTANCES), speed) == pytest.approx(speed * slope, rel=1e-9, abs=1e-12)


def test_preview_road_velocity_rejects_bad_rows():
    with pytest.raises(ValueError, match="distances_m"):
        PreviewRoadVelocity((2.0, 1.0))
    with pytest.raises(ValueError, match="lead_s"):
        PreviewRoadVelocity((1.0,), lead_s=-0.1)


class _Recording(SkyhookPreview):
    """skyhook_preview keeping, per step, its previewed road velocity and feed-forward force."""

    def reset(self, env, dt_s):
        super().reset(env, dt_s)
        self.trace = []

    def act(self, obs, info):
        action = super().act(obs, info)
        self.trace.append((info["time_s"], self.road_velocity_ahead_mps, self.feed_forward_force_n))
        return action


def test_feed_forward_responds_to_a_step_before_the_tyre_reaches_it():
    speed, x0, height, ramp = 10.0, 8.0, 0.05, 1.0
    env = MonoShockEnv(episode_duration_s=1.2, overrides=[*SkyhookPreview.env_overrides, *NOISE_FREE])
    ctrl = _Recording(c_sky_nspm=1500.0, c_ff_nspm=-1000.0, preview_lead_s=0.03, preview_window_s=0.03)
    ep = rollout(env, ctrl, seed=0, options={"road_profile": _step_road(x0, height, ramp), "speed_mps": speed})
    t, w, f = (np.array(c) for c in zip(*ctrl.trace))
    x = speed * t  # the tyre's position when each action was chosen
    # lead 30 ms and window 30 ms at 10 m/s: the window [0, 0.45] m lies between the rows at 0
    # and 0.5 m, so the estimate is 0 until the 0.5 m row reaches the ramp, then the ramp's velocity
    before = x + DISTANCES[0] <= x0
    assert np.all(w[before] == 0.0) and np.all(f[before] == 0.0)
    sees = (x + DISTANCES[0] > x0 + 1e-9) & (x < x0)  # the tyre still on the level road
    assert sees.sum() >= 8  # 0.5 m at 10 m/s: 50 ms, 10 control steps of 5 ms
    assert np.all(w[sees] > 0.0) and np.all(f[sees] < 0.0)
    assert np.all(np.asarray(ep.series["road_height_m"])[: int(sees.nonzero()[0][-1])] == 0.0)
    on_ramp = (x >= x0) & (x + DISTANCES[0] <= x0 + ramp)  # the 0 .. 0.5 m segment inside the ramp
    np.testing.assert_allclose(w[on_ramp], speed * height / ramp, rtol=1e-6)


def test_without_feed_forward_the_preview_law_is_skyhook():
    sky = make_controller("skyhook")
    prev = make_controller("skyhook_preview", {"c_sky_nspm": sky.c_sky_nspm, "min_firmness": sky.min_firmness,
                                               "c_ff_nspm": 0.0})
    opts = {"road_class": "C", "speed_mps": 20.0, "road_seed": 3}
    a = rollout(MonoShockEnv(episode_duration_s=1.0), sky, seed=0, options=opts)
    b = rollout(MonoShockEnv(episode_duration_s=1.0, overrides=list(prev.env_overrides)), prev, seed=0, options=opts)
    assert a.actions.tobytes() == b.actions.tobytes()


def test_preview_law_declares_its_signals_and_needs_the_preview():
    assert SkyhookPreview.signals == ("accelerometers", "ride_height", "preview")
    env = MonoShockEnv(episode_duration_s=0.1, overrides=list(SkyhookPreview.env_overrides))
    rollout(env, make_controller("skyhook_preview"), seed=0, options=ISO)  # declared: the observation is open

    class Undeclared(SkyhookPreview):
        signals = ("accelerometers", "ride_height")  # reads the preview rows without declaring them

    with pytest.raises(SignalError, match="preview"):
        rollout(env, Undeclared(), seed=0, options=ISO)
    with pytest.raises(ValueError, match="no road preview"):
        rollout(MonoShockEnv(obs_mode="sensors", episode_duration_s=0.1), make_controller("skyhook_preview"),
                seed=0, options=ISO)


def test_benchmark_worker_gives_the_preview_law_its_preview_env():
    from shockenv.agents.benchmark.runner import Worker

    worker = Worker({"episode_duration_s": 1.0})
    env = worker.env_for(tuple(SkyhookPreview.env_overrides))
    assert worker.env.config.observation.preview_distances_m == ()
    assert env.config.observation.preview_distances_m == DISTANCES
    assert env.config.vehicle == worker.env.config.vehicle and env.config.damper == worker.env.config.damper


def test_preview_law_runs_beside_a_policy_whose_env_has_more_sensor_rows():
    """A policy's env may carry valve, pressure, speed and estimate rows; the law's own env keeps
    the declared ones (estimates come from accelerometers and ride height) and drops the others."""
    from shockenv.agents.benchmark.runner import Worker

    policy_env = make_config(obs_mode="sensors", episode_duration_s=0.1, overrides=[
        "observation.sensor_valves=true", "observation.sensor_pressures=true", "observation.sensor_speed=true",
        "observation.sensor_estimates=true"])
    worker = Worker({"config": policy_env})
    env = worker.env_for(tuple(SkyhookPreview.env_overrides))
    ob = env.config.observation
    assert not ob.sensor_valves and not ob.sensor_pressures and ob.sensor_speed and ob.sensor_estimates
    rollout(env, make_controller("skyhook_preview"), seed=0, options=ISO)
