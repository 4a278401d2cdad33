"""The sensors observation's memory rows: the Wk filter states and the previous step's rows.

``observation.sensor_wk`` adds the states of the ISO 2631-1 Wk weighting run on the body
accelerometer row the agent sees: checked against an independent discretisation of the Wk
transfer function driven by those rows, and for the balanced realisation's properties.
``observation.sensor_previous`` repeats every row as it was one step earlier. That a vector env's
rows equal the single envs' is checked with the estimates (test_sensor_estimates.py).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

import shockenv  # noqa: F401
from shockenv.envs import make_config
from shockenv.envs.observation import PREVIOUS_PREFIX, WK_OBS_ORDER, obs_signals, wk_filter
from shockenv.metrics import iso2631

OPTIONS = {"road_class": "C", "speed_mps": 20.0, "road_seed": 11}
MEMORY = ("observation.sensor_wk=true", "observation.sensor_previous=true")


def _env(*extra: str, **kwargs) -> gym.Env:
    return gym.make("MonoShock-v0", obs_mode="sensors", overrides=[*MEMORY, *extra], **kwargs)


def _actions(n: int, seed: int = 2) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1, 1, (n, 2)).astype(np.float32)


def _wk_transfer_function(dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(b, a) of the transition and upward-step factors of Wk, multiplied out as polynomials and
    discretised with a zero-order hold: a reference that shares no code with ``wk_filter``."""
    sections = {name: (num, den) for name, num, den, _ in iso2631._analog_sections()}
    num, den = np.array([1.0]), np.array([1.0])
    for name in ("transition", "step"):
        n, d = sections[name]
        num, den = np.polymul(num, n[::-1]), np.polymul(den, d[::-1])
    b, a, _ = signal.cont2discrete((np.trim_zeros(num, "f"), den), dt_s, method="zoh")
    return b[0], a


@settings(max_examples=20, deadline=None)
@given(dt_s=st.sampled_from([1e-3, 2.5e-3, 5e-3, 1e-2]))
def test_wk_filter_is_balanced_and_weighs_as_wk(dt_s):
    a, b, c, d = wk_filter(dt_s)
    wc = sla.solve_discrete_lyapunov(a, np.outer(b, b))
    wo = sla.solve_discrete_lyapunov(a.T, np.outer(c, c))
    hankel = np.diag(wc)
    np.testing.assert_allclose(wc, wo, atol=1e-9 * hankel.max())
    np.testing.assert_allclose(wc, np.diag(hankel), atol=1e-9 * hankel.max())
    assert np.all(np.diff(hankel) <= 0.0)
    # well below the sampling rate the sampled filter weighs as the analog Wk factors do
    for f_hz in (0.5, 1.0, 2.0, 5.0):
        if f_hz > 0.05 / dt_s:
            continue
        z = np.exp(2j * np.pi * f_hz * dt_s)
        h = c @ np.linalg.solve(z * np.eye(a.shape[0]) - a, b) + d
        factors = iso2631.wk_analog_factors(f_hz)
        want = complex(factors["transition"] * factors["step"])
        assert abs(h) == pytest.approx(abs(want), rel=0.02), f"{f_hz} Hz"


def test_wk_rows_are_the_wk_filter_of_the_accelerometer_row_the_agent_sees():
    env = _env("observation.accel_noise_std_mps2=0.05", "observation.delay_steps=1")
    names = [n for n, _, _ in env.unwrapped.observation_labels]
    scale = {n: s for n, _, s in env.unwrapped.observation_labels}
    rows = [names.index(f"wk_state_{k}") for k in range(WK_OBS_ORDER)]
    dt = 1.0 / env.unwrapped.config.control_rate_hz
    _, _, c, d = wk_filter(dt)
    obs, _ = env.reset(seed=0, options=OPTIONS)
    assert np.all(obs[rows] == 0.0)  # the filter starts at rest
    seen, weighted, state = [], [], np.zeros(WK_OBS_ORDER)
    for a in _actions(400):
        obs, *_ = env.step(a)
        acc = float(obs[names.index("acc_sprung")]) * scale["acc_sprung"]
        seen.append(acc)
        weighted.append(c @ state + d * acc)  # a_w from the state before this sample
        state = obs[rows].astype(float) * scale["wk_state_0"]
    b_ref, a_ref = _wk_transfer_function(dt)
    want = signal.lfilter(b_ref, a_ref, seen)
    # the agent sees float32 rows
    np.testing.assert_allclose(weighted, want, rtol=0, atol=2e-4 * np.abs(want).max())
    assert np.std(want) > 0.1  # the road excites the filter: the check is not of zeros


def test_previous_rows_repeat_the_last_steps_rows():
    env = _env("observation.sensor_estimates=true", "observation.sensor_speed=true",
               "observation.sensor_valves=true", "observation.delay_steps=2")
    names = [n for n, _, _ in env.unwrapped.observation_labels]
    n = len(names) // 2
    assert names[n:] == [PREVIOUS_PREFIX + name for name in names[:n]]
    assert "prev_wk_state_0" in names and "prev_est_zdot_sprung" in names and "prev_speed" in names
    obs, _ = env.reset(seed=3, options=OPTIONS)
    np.testing.assert_array_equal(obs[n:], obs[:n])  # nothing seen before: the first rows
    for a in _actions(100):
        new, *_ = env.step(a)
        np.testing.assert_array_equal(new[n:], obs[:n])
        obs = new
    assert np.any(obs[n:] != obs[:n])


def test_memory_rows_declare_the_signals_they_are_made_from():
    cfg = make_config(obs_mode="sensors", overrides=[*MEMORY, "observation.sensor_pressures=true"])
    assert obs_signals(cfg) == ("accelerometers", "ride_height", "pressures")
    wk_only = make_config(obs_mode="sensors", overrides=["observation.sensor_wk=true"])
    assert obs_signals(wk_only) == ("accelerometers", "ride_height")


@pytest.mark.parametrize("flag", ["sensor_wk", "sensor_previous"])
def test_memory_rows_outside_the_sensors_mode_are_refused(flag):
    with pytest.raises(ValueError, match=flag):
        make_config(overrides=[f"observation.{flag}=true"])

