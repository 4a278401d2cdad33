"""Gymnasium API contract of MonoShock-v0: spaces, registration, determinism, vector env,
pickling, bad input, info and reward, rendering.

The whole file runs in well under a minute (the first env creation loads the cached numba
kernels). Tests marked ``xfail(strict=True)`` document env bugs; each reason says what is wrong.
"""

from __future__ import annotations

import copy
import pickle
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers import TimeLimit

import shockenv  # noqa: F401  (registers MonoShock-v0)
from shockenv.envs import MonoShockEnv
from shockenv.envs.vector import MonoShockVectorEnv

ENV_ID = "MonoShock-v0"
PREVIEW = ["observation.preview_distances_m=[0.5, 1.0, 2.0]"]
SENSORS = ["observation.accel_noise_std_mps2=0.05", "observation.delay_steps=2",
           "observation.sensor_pressures=true"]

# (kwargs, action size, observation size)
VARIANTS = [
    pytest.param({}, 2, 10, id="default"),
    pytest.param(dict(action_mode="preload", action_channels="shared"), 1, 9, id="preload-shared"),
    pytest.param(dict(action_mode="preload", action_channels="separate"), 2, 10, id="preload-separate"),
    pytest.param(dict(action_mode="bleed", action_channels="shared"), 1, 9, id="bleed-shared"),
    pytest.param(dict(action_mode="bleed", action_channels="separate"), 2, 10, id="bleed-separate"),
    pytest.param(dict(action_mode="both", action_channels="shared"), 2, 10, id="both-shared"),
    pytest.param(dict(action_mode="both", action_channels="separate"), 4, 12, id="both-separate"),
    # sensors: body acc, wheel acc, ride height + rod and head pressures
    pytest.param(dict(obs_mode="sensors", overrides=SENSORS), 2, 5, id="sensors"),
    pytest.param(dict(fidelity="reduced"), 2, 10, id="reduced"),
    pytest.param(dict(overrides=PREVIEW), 2, 13, id="preview"),
]

DOCUMENTED_INFO_KEYS = ("damper_force_n", "p_rod_pa", "p_head_pa", "p_gas_pa", "valve_command_blow_off_rebound_pa",
                        "valve_command_blow_off_compression_pa", "valve_command_bleed_area_rebound_m2",
                        "valve_command_bleed_area_compression_m2", "valve_position", "blowoff_open_rebound",
                        "blowoff_open_compression", "tyre_force_n", "travel_m", "cavitation", "bump_stop", "lift_off",
                        "solver_steps", "solver_rejected_steps", "solver_factorisations", "solver_steps_at_minimum")
REWARD_TERMS = ("comfort", "road_holding", "travel", "action_rate")


def make(**kwargs) -> gym.Env:
    return gym.make(ENV_ID, **kwargs)


def actions_for(n_steps: int, shape: tuple[int, ...], seed: int = 1234) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (n_steps, *shape)).astype(np.float32)


def rollout(env: gym.Env, actions: np.ndarray, seed: int | None, options: dict | None = None):
    """Observations, rewards and infos of one reset followed by ``actions``."""
    obs, info = env.reset(seed=seed, options=options)
    observations, rewards, infos = [obs], [], [info]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
    return np.array(observations), np.array(rewards), infos


def assert_bitwise_equal(a, b, where: str = "") -> None:
    """Same structure and bitwise-identical values (dicts, tuples, arrays, scalars)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for k in a:
            assert_bitwise_equal(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)) and not isinstance(a, np.ndarray):
        assert isinstance(b, (list, tuple)) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_bitwise_equal(x, y, f"{where}[{i}]")
    else:
        x, y = np.asarray(a), np.asarray(b)
        assert x.dtype == y.dtype and x.shape == y.shape, where
        if x.dtype == object:  # e.g. failure_reason: strings, compared by value
            assert x.tolist() == y.tolist(), f"{where}: {x!r} != {y!r}"
        else:
            assert x.tobytes() == y.tobytes(), f"{where}: {x!r} != {y!r}"


# --- spaces and the Gymnasium checker ---------------------------------------------------------
@pytest.mark.parametrize("kwargs, n_act, n_obs", VARIANTS)
def test_check_env_and_spaces(kwargs, n_act, n_obs):
    env = make(**kwargs)
    with warnings.catch_warnings():
        # the observation box is unbounded by design (-inf, inf)
        warnings.filterwarnings("ignore", message=".*Box observation space m.*infinity")
        check_env(env.unwrapped, skip_render_check=True)
    for space, n in ((env.action_space, n_act), (env.observation_space, n_obs)):
        assert isinstance(space, gym.spaces.Box)
        assert space.shape == (n,) and space.dtype == np.float32
    assert np.all(env.action_space.low == -1.0) and np.all(env.action_space.high == 1.0)
    obs, _ = env.reset(seed=0)
    assert obs.dtype == np.float32 and obs.shape == (n_obs,)
    obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
    assert obs.dtype == np.float32 and obs.shape == (n_obs,) and env.observation_space.contains(obs)
    assert isinstance(reward, float) and terminated is False and truncated is False
    env.close()


# --- registration and episode length ------------------------------------------------------------
def test_make_with_module_prefix_in_fresh_interpreter():
    code = ("import sys, gymnasium as gym\n"
            "assert 'shockenv' not in sys.modules\n"
            "env = gym.make('shockenv:MonoShock-v0')\n"
            "obs, _ = env.reset(seed=0)\n"
            "env.step(env.action_space.sample())\n"
            "print('OK', env.spec.max_episode_steps, obs.shape)\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=180)
    assert res.returncode == 0, res.stderr
    assert "OK 2000 (10,)" in res.stdout


def test_time_limit_truncates_at_2000_steps():
    env = make()
    assert env.spec.max_episode_steps == 2000
    wrapper = env
    while not isinstance(wrapper, TimeLimit):
        assert isinstance(wrapper, gym.Wrapper), "no TimeLimit wrapper"
        wrapper = wrapper.env
    env.reset(seed=0)
    a = env.unwrapped.nominal_action()
    for k in range(1, 2001):
        _, _, terminated, truncated, _ = env.step(a)
        assert terminated is False
        assert truncated is (k == 2000), k
    env.close()


def test_episode_length_is_the_shorter_of_duration_and_max_episode_steps():
    """Documented rule (env docstring, Episode End): the shorter of the two limits wins."""
    env = make(episode_duration_s=20.0, max_episode_steps=4000)
    assert env.unwrapped.core.max_steps == 4000 and env.spec.max_episode_steps == 4000
    assert make(episode_duration_s=20.0).spec.max_episode_steps == 2000  # the registration's cap
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", episode_duration_s=0.1)
    assert venv.unwrapped.core.max_steps == 20, venv.unwrapped.core.max_steps
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", max_episode_steps=50)
    assert venv.unwrapped.core.max_steps == 50


def test_single_and_vector_episode_lengths_agree_at_100hz():
    single = make(control_rate_hz=100.0).unwrapped.core.max_steps
    vector = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point",
                          control_rate_hz=100.0).unwrapped.core.max_steps
    assert single == vector, (single, vector)


# --- determinism -------------------------------------------------------------------------------
def test_same_seed_is_bitwise_reproducible_and_seeds_differ():
    actions = actions_for(300, (2,))
    o1, r1, i1 = rollout(make(), actions, seed=42)
    o2, r2, i2 = rollout(make(), actions, seed=42)
    assert_bitwise_equal(o1, o2, "obs")
    assert_bitwise_equal(r1, r2, "rewards")
    assert_bitwise_equal(i1, i2, "infos")
    o3, r3, _ = rollout(make(), actions, seed=43)
    assert not np.array_equal(o1, o3) and not np.array_equal(r1, r3)


def test_reset_without_seed_continues_the_generator():
    actions = actions_for(100, (2,))
    env = make()
    o1, r1, i1 = rollout(env, actions, seed=5)
    o2, r2, i2 = rollout(env, actions, seed=None)
    assert not np.array_equal(o1, o2)
    assert [i["road_height_m"] for i in i1] != [i["road_height_m"] for i in i2]
    # ... and the continuation itself is reproducible
    other = make()
    rollout(other, actions[:3], seed=5)
    o3, r3, _ = rollout(other, actions, seed=None)
    assert_bitwise_equal(o2, o3, "obs")
    assert_bitwise_equal(r2, r3, "rewards")


def test_road_seed_option_fixes_the_road_regardless_of_env_seed():
    actions = actions_for(200, (2,))
    opts = {"road_class": "C", "speed_mps": 20.0, "road_seed": 7}
    roads = []
    for seed in (0, 1, 999):
        _, _, infos = rollout(make(), actions, seed=seed, options=opts)
        assert all(i["speed_mps"] == 20.0 for i in infos)
        roads.append(np.array([i["road_height_m"] for i in infos]))
    assert np.ptp(roads[0]) > 1e-3  # a real road, not a flat one
    assert_bitwise_equal(roads[0], roads[1])
    assert_bitwise_equal(roads[0], roads[2])
    _, _, infos = rollout(make(), actions, seed=0, options={**opts, "road_seed": 8})
    assert not np.array_equal(roads[0], [i["road_height_m"] for i in infos])


def test_sensor_delay_shifts_observations():
    actions = actions_for(50, (2,))

    def sensors(delay: int) -> np.ndarray:
        env = make(obs_mode="sensors", overrides=[f"observation.delay_steps={delay}"])
        return rollout(env, actions, seed=1)[0]

    now, late = sensors(0), sensors(2)
    assert_bitwise_equal(late[2:], now[:-2])
    assert_bitwise_equal(late[1], now[0])


# --- vector env --------------------------------------------------------------------------------
def test_vector_env_matches_single_envs_bitwise():
    n, steps = 4, 100
    venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped, MonoShockVectorEnv)
    actions = actions_for(steps, (n, 2), seed=99)
    obs, _ = venv.reset(seed=10)
    v_obs, v_rew = [obs], []
    for a in actions:
        obs, rew, term, trunc, _ = venv.step(a)
        assert obs.dtype == np.float32 and obs.shape == (n, 10)
        assert not term.any() and not trunc.any()
        v_obs.append(obs)
        v_rew.append(rew)
    v_obs, v_rew = np.array(v_obs), np.array(v_rew)
    for i in range(n):
        s_obs, s_rew, _ = rollout(make(), actions[:, i], seed=10 + i)
        assert_bitwise_equal(s_obs, v_obs[:, i], f"obs car {i}")
        assert_bitwise_equal(s_rew, v_rew[:, i], f"rewards car {i}")
    venv.close()


COMPILED_STEP_VARIANTS = [
    pytest.param({}, id="default"),
    pytest.param(dict(fidelity="reduced"), id="reduced"),
    pytest.param(dict(obs_mode="sensors", overrides=SENSORS), id="sensors-noise-delay"),
    pytest.param(dict(action_mode="both", action_channels="separate"), id="separate"),
    pytest.param(dict(overrides=["reward.relative_to_passive=true"]), id="relative-reward"),
]


@pytest.mark.parametrize("kwargs", COMPILED_STEP_VARIANTS)
def test_the_compiled_control_step_is_the_python_step_bit_for_bit(kwargs):
    """``shockenv.envs.stepper.control_step`` (one compiled call per step) against SimCore's
    Python path, which the preview and the velocity estimates still take: observations,
    rewards, truncations and infos bit for bit, over an episode's end and a reset."""
    envs = [MonoShockEnv(episode_duration_s=0.2, **kwargs) for _ in range(2)]
    assert envs[0].core._compiled_step
    envs[1].core._compiled_step = False  # the Python path
    out = [env.reset(seed=5) for env in envs]
    assert_bitwise_equal(out[0], out[1], "reset")
    for k, a in enumerate(actions_for(90, envs[0].action_space.shape, seed=2)):
        out = [env.step(a) for env in envs]
        assert_bitwise_equal(out[0], out[1], f"step {k}")
        if out[0][3]:
            out = [env.reset() for env in envs]
            assert_bitwise_equal(out[0], out[1], f"reset after step {k}")
    assert k >= 40 and envs[0].core.steps[0] == 90 - 40 - 40  # two episode ends crossed


def test_the_compiled_vector_step_is_the_python_step_with_cars_out_of_step():
    """The batched compiled step with some cars inactive (one car reset mid-episode, so the cars'
    episodes end at different steps and NEXT_STEP autoreset steps only some of them) against the
    Python path: bit for bit."""
    venvs = [MonoShockVectorEnv(3, episode_duration_s=0.1) for _ in range(2)]
    venvs[1].core._compiled_step = False
    outs = [v.reset(seed=7) for v in venvs]
    for k, a in enumerate(actions_for(60, (3, 2), seed=4)):
        if k == 7:
            outs = [v.reset(options={"reset_mask": np.array([False, True, False])}) for v in venvs]
            assert_bitwise_equal(outs[0], outs[1], "masked reset")
        outs = [v.step(a) for v in venvs]
        assert_bitwise_equal(outs[0], outs[1], f"step {k}")
    assert venvs[0].core.steps.tolist() != [venvs[0].core.steps[0]] * 3  # out of step
    for v in venvs:
        v.close()


def test_vector_env_next_step_autoreset():
    n, horizon = 2, 20
    venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point",
                        max_episode_steps=horizon, overrides=PREVIEW)  # preview: reset obs depends on the road
    assert venv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    actions = actions_for(2 * horizon + 2, (n, 2), seed=3)
    first_obs, _ = venv.reset(seed=10)
    out = [venv.step(a) for a in actions]
    for k, (obs, rew, term, trunc, _) in enumerate(out, start=1):
        assert not term.any()
        if k in (horizon, 2 * horizon + 1):
            assert trunc.all(), k
        elif k in (horizon + 1, 2 * horizon + 2):  # the autoreset step
            assert not trunc.any() and np.all(rew == 0.0), k
        else:
            assert not trunc.any() and np.all(rew != 0.0), k
    # the single env with the same seed, continuing its generator into episode 2
    for i in range(n):
        env = make(episode_duration_s=horizon / 200.0, overrides=PREVIEW)
        s_obs, _, _ = rollout(env, actions[:horizon, i], seed=10 + i)
        assert_bitwise_equal(s_obs[0], first_obs[i])
        obs2, _ = env.reset()
        assert_bitwise_equal(obs2, out[horizon][0][i], f"autoreset obs car {i}")
        assert not np.array_equal(obs2, first_obs[i])  # a fresh road
        # the action given at the autoreset step is ignored: the next step follows the single env
        obs3, rew3, *_ = env.step(actions[horizon + 1, i])
        assert_bitwise_equal(obs3, out[horizon + 1][0][i])
        assert_bitwise_equal(np.float64(rew3), out[horizon + 1][1][i])
    venv.close()


def test_vector_infos_have_the_single_env_keys():
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    _, _, _, _, vinfo = venv.step(np.zeros((2, 2), np.float32))
    env = make()
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(2, np.float32))
    assert set(info) <= set(vinfo), sorted(set(info) - set(vinfo))


@pytest.mark.parametrize("overrides", [
    pytest.param([], id="default"),
    pytest.param(["action.channels=separate"], id="separate"),  # 4 action entries
    pytest.param(["reward.normalise_by=road_intensity"], id="road_intensity"),
    pytest.param(["reward.normalise_by=passive", "road.events_per_km=20.0"], id="passive"),
    pytest.param(["reward.relative_to_passive=true"], id="relative"),
    pytest.param(SENSORS + ["observation.mode=sensors"] + PREVIEW, id="sensors-preview"),
])
def test_vector_and_single_env_rewards_are_bitwise_identical(overrides):
    """Every reward configuration: the vector env's rewards, observations and infos are bitwise
    the single envs' (one step code for both; its per-car arithmetic does not depend on the batch)."""
    n, steps = 3, 150
    kwargs = dict(overrides=overrides, episode_duration_s=1.0, fidelity="reduced")
    venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)
    n_act = venv.unwrapped.single_action_space.shape[0]
    actions = actions_for(steps, (n, n_act), seed=17)
    v_obs, v_info = venv.reset(seed=30)
    rows = [(v_obs, None, v_info)]
    for a in actions:
        obs, rew, _, _, info = venv.step(a)
        rows.append((obs, rew, info))
    for i in range(n):
        s_obs, s_rew, s_infos = rollout(make(**kwargs), actions[:, i], seed=30 + i)
        for k, (obs, rew, info) in enumerate(rows):
            assert_bitwise_equal(s_obs[k], obs[i], f"obs car {i} step {k}")
            if rew is not None:
                assert_bitwise_equal(np.float64(s_rew[k - 1]), rew[i], f"reward car {i} step {k}")
            assert_bitwise_equal(s_infos[k], {key: info[key][i] for key in s_infos[k]}, f"info car {i} step {k}")
    venv.close()


def test_vector_env_declares_next_step_autoreset():
    """As Gymnasium 1.x vector envs: ``metadata["autoreset_mode"]`` and ``autoreset_mode``, both an
    ``AutoresetMode``; ``make_vec`` and the vector wrappers take it without a warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", max_episode_steps=5)
        wrapped = gym.wrappers.vector.RecordEpisodeStatistics(venv)
    assert venv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert venv.unwrapped.autoreset_mode is AutoresetMode.NEXT_STEP
    assert MonoShockVectorEnv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    wrapped.reset(seed=0)
    for k in range(1, 6):
        *_, trunc, info = wrapped.step(np.zeros((2, 2), np.float32))
        assert bool(trunc.all()) is (k == 5)
    assert info["_episode"].all() and np.all(info["episode"]["l"] == 5)
    venv.close()


def _layout(info: dict) -> dict[str, tuple[str, tuple[int, ...]]]:
    """key -> (dtype, shape) of a single env's info; nested containers fail."""
    out = {}
    for key, value in info.items():
        assert isinstance(value, (bool, int, float, str, np.ndarray)), (key, type(value))
        out[key] = ("str", ()) if isinstance(value, str) else (np.asarray(value).dtype.str, np.shape(value))
    return out


@pytest.mark.parametrize("kwargs", [
    pytest.param({}, id="default"),
    pytest.param(dict(action_mode="both", action_channels="separate"), id="separate"),
    pytest.param(dict(obs_mode="sensors", overrides=SENSORS), id="sensors"),
])
def test_info_is_flat_with_the_same_keys_dtypes_and_shapes_at_reset_and_step(kwargs):
    from shockenv.envs.info import KEYS

    env = make(**kwargs)
    n_act = env.action_space.shape[0]
    _, info = env.reset(seed=2)
    layout = _layout(info)
    assert tuple(info) == KEYS
    assert {k: v for k, v in info.items() if k.startswith("reward_")} == {f"reward_{k}": 0.0 for k in REWARD_TERMS}
    assert layout["valve_position"] == (np.dtype(np.float64).str, (n_act,))
    assert layout["time_s"] == (np.dtype(float).str, ()) and layout["lift_off"] == (np.dtype(bool).str, ())
    for a in actions_for(30, (n_act,), seed=2):
        *_, truncated, info = env.step(a)
        assert _layout(info) == layout
    assert info["reward_comfort"] > 0.0
    env.close()


@pytest.mark.parametrize("overrides", [[], ["fidelity=reduced"], ["solver_mode=fixed"],
                                       ["solver_jacobian_reuse=16"]], ids=["default", "reduced", "fixed", "reuse"])
def test_info_counts_the_solvers_steps_rejections_and_factorisations(overrides):
    """Fixed steps: one accepted step and one factorisation per physics substep, none rejected.
    Error-controlled: at least one step per substep (each ends on one); every trial factorises
    W unless it reuses an earlier one, so fresh factors count steps + rejections and reuse fewer.
    A reset reports no work."""
    env = make(road_classes=["D"], overrides=overrides)
    substeps = env.unwrapped.config.substeps
    _, info = env.reset(seed=3)
    assert (info["solver_steps"], info["solver_rejected_steps"], info["solver_factorisations"]) == (0, 0, 0)
    totals = np.zeros(3, dtype=np.int64)
    for a in actions_for(200, (2,), seed=3):
        *_, info = env.step(a)
        steps, rejected, factors = info["solver_steps"], info["solver_rejected_steps"], info["solver_factorisations"]
        assert all(type(c) is int for c in (steps, rejected, factors))
        if "solver_mode=fixed" in overrides:
            assert (steps, rejected, factors) == (substeps, 0, substeps)
        else:
            assert steps >= substeps and rejected >= 0
            if "solver_jacobian_reuse=16" in overrides:
                assert 1 <= factors <= steps + rejected
            else:
                assert factors == steps + rejected
        totals += (steps, rejected, factors)
    if "solver_jacobian_reuse=16" in overrides:
        assert totals[2] < 0.5 * (totals[0] + totals[1])  # most steps reuse on a class-D road
    elif "solver_mode=fixed" not in overrides:
        assert totals[1] > 0  # class D rejects some steps: the counts are live, not a constant
    env.close()


def test_vector_info_has_the_single_env_layout_and_matches_sync_vector_env():
    """The batched env's info is what Gymnasium's own SyncVectorEnv makes of the single env's
    (keys, ``_key`` masks, dtypes, shapes and values, bitwise), at reset, step and autoreset."""
    n, horizon = 2, 6
    kwargs = dict(episode_duration_s=horizon / 200.0, overrides=PREVIEW)
    venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)
    sync = gym.vector.SyncVectorEnv([lambda: make(**kwargs) for _ in range(n)])
    assert sync.metadata["autoreset_mode"] is venv.metadata["autoreset_mode"]
    single_keys = set(make(**kwargs).reset(seed=0)[1])
    out_v, out_s = [venv.reset(seed=4)], [sync.reset(seed=4)]
    for a in actions_for(2 * horizon + 2, (n, 2), seed=6):
        out_v.append(venv.step(a))
        out_s.append(sync.step(a))
    for k, (v, s) in enumerate(zip(out_v, out_s)):
        info_v, info_s = v[-1], s[-1]
        assert set(info_v) == single_keys | {"_" + key for key in single_keys}, k
        for key in info_v:
            assert info_v[key].dtype == info_s[key].dtype and info_v[key].shape == info_s[key].shape, (k, key)
        assert_bitwise_equal(v[:-1], s[:-1], f"step {k}")
        assert_bitwise_equal(info_v, info_s, f"info at step {k}")
    venv.close()
    sync.close()


def test_reset_mask_marks_the_reset_cars_in_the_info():
    venv = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    _, first = venv.step(np.zeros((3, 2), np.float32))[::4]
    _, info = venv.reset(options={"reset_mask": np.array([True, False, True])})
    assert set(info) == set(first)
    for key in info:
        if not key.startswith("_"):
            assert info["_" + key].tolist() == [True, False, True], key
            assert info[key].dtype == first[key].dtype and info[key].shape == first[key].shape, key
    assert info["time_s"].tolist() == [0.0, 1.0 / 200.0, 0.0] and info["reward_comfort"][[0, 2]].tolist() == [0, 0]


# --- pickling and multiprocess vectorisation -----------------------------------------------------
def test_pickle_roundtrip_reproduces_trajectory():
    env = make()
    env.reset(seed=3)
    for a in actions_for(5, (2,), seed=0):
        env.step(a)
    clone = pickle.loads(pickle.dumps(env))
    actions = actions_for(100, (2,), seed=8)
    o1, r1, i1 = rollout(env, actions, seed=21)
    o2, r2, i2 = rollout(clone, actions, seed=21)
    assert_bitwise_equal(o1, o2, "obs")
    assert_bitwise_equal(r1, r2, "rewards")
    assert_bitwise_equal(i1, i2, "infos")


@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
@pytest.mark.parametrize("wrapped", [True, False], ids=["make", "raw"])
def test_mid_episode_copy_continues_the_episode_exactly(how, wrapped):
    """A copy taken mid-episode is that env, not a fresh one: the same future steps (bitwise),
    the same truncation step, and the same generator for the next reset's road."""
    kwargs = dict(episode_duration_s=0.5, overrides=SENSORS + PREVIEW, obs_mode="sensors")
    env = make(**kwargs) if wrapped else MonoShockEnv(**kwargs)
    env.reset(seed=11)
    for a in actions_for(40, (2,), seed=1):
        *_, info = env.step(a)
    clone = copy.deepcopy(env) if how == "deepcopy" else pickle.loads(pickle.dumps(env))
    assert clone.unwrapped is not env.unwrapped and clone.unwrapped.core is not env.unwrapped.core

    def future(e):
        rows, truncated, k = [], False, 0
        actions = actions_for(120, (2,), seed=2)
        while not truncated:  # the rest of this episode (60 more steps), then a fresh road
            out = e.step(actions[k])
            truncated = out[3]
            rows.append(out)
            k += 1
        assert k == 60
        rows.append(e.reset())
        rows += [e.step(a) for a in actions[k:k + 20]]
        return rows

    original = future(env)
    assert original[0][-1]["time_s"] == pytest.approx(41 / 200.0)  # the clone's first step was step 41
    assert_bitwise_equal(future(clone), original, "future")


def test_pickled_rendering_env_renders_the_same_frame():
    pytest.importorskip("shockenv.envs.render")
    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    for a in actions_for(5, (2,)):
        env.step(a)
    frame = env.render()  # the renderer now exists; it is not part of the pickled state
    clone = pickle.loads(pickle.dumps(env))
    assert_bitwise_equal(clone.render(), frame)
    env.close()
    clone.close()


def test_async_vector_env_steps():
    venv = gym.vector.AsyncVectorEnv([lambda: gym.make(f"shockenv:{ENV_ID}") for _ in range(2)],
                                     shared_memory=False)
    try:
        obs, _ = venv.reset(seed=0)
        assert obs.shape == (2, 10)
        for _ in range(10):
            obs, rew, term, trunc, info = venv.step(venv.action_space.sample())
            assert np.isfinite(obs).all() and np.isfinite(rew).all()
    finally:
        venv.close()


def test_stable_baselines3_check_env_and_subproc_vec_env():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env as sb3_check_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # SB3 warns on anything it dislikes
        sb3_check_env(make())
    # forkserver workers do not inherit the registry: the "module:" prefix imports shockenv there
    venv = SubprocVecEnv([lambda: gym.make(f"shockenv:{ENV_ID}") for _ in range(2)])
    try:
        venv.seed(0)
        obs = venv.reset()
        assert obs.shape == (2, 10)
        for _ in range(10):
            obs, rew, done, info = venv.step(np.stack([venv.action_space.sample() for _ in range(2)]))
            assert np.isfinite(obs).all() and np.isfinite(rew).all() and not done.any()
    finally:
        venv.close()


def test_sb3_vec_env_steps_as_the_vector_env_with_the_single_env_infos():
    """SB3's VecEnv over the same core: the vector env's observations and (float32) rewards, one
    flat single-env info per car, SB3's same-step reset with the terminal observation."""
    pytest.importorskip("stable_baselines3")
    from shockenv.envs.sb3 import MonoShockSB3VecEnv

    n, horizon = 2, 5
    sb3 = MonoShockSB3VecEnv(n, max_episode_steps=horizon)
    venv = MonoShockVectorEnv(n, max_episode_steps=horizon)
    sb3.seed(3)
    obs = sb3.reset()
    v_obs, v_info = venv.reset(seed=3)
    assert_bitwise_equal(obs, v_obs)
    keys = list(MonoShockEnv().reset(seed=0)[1])
    assert all(list(info) == keys for info in sb3.reset_infos)
    for k, a in enumerate(actions_for(horizon, (n, 2), seed=4), start=1):
        obs, rew, done, infos = sb3.step(a)
        v_obs, v_rew, _, v_trunc, v_info = venv.step(a)
        assert_bitwise_equal(rew, v_rew.astype(np.float32), f"rewards step {k}")
        assert_bitwise_equal(done, v_trunc)
        for i, info in enumerate(infos):
            assert list(info)[:len(keys)] == keys
            assert_bitwise_equal({key: info[key] for key in keys},
                                 {key: v_info[key][i] if v_info[key].dtype == object else v_info[key][i].item()
                                  if v_info[key].ndim == 1 else v_info[key][i] for key in keys})
        if k < horizon:
            assert_bitwise_equal(obs, v_obs)
    assert done.all() and all(info["TimeLimit.truncated"] for info in infos)
    assert_bitwise_equal(np.stack([info["terminal_observation"] for info in infos]), v_obs)
    assert all(info["time_s"] == 0.0 for info in sb3.reset_infos)
    sb3.close()


# --- bad input ---------------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_actions_raise_and_leave_the_state_alone(bad):
    env, ref = make(), make()
    env.reset(seed=0)
    ref.reset(seed=0)
    with pytest.raises(ValueError, match="NaN or infinite"):
        env.step(np.array([bad, 0.0], np.float32))
    a = np.array([0.3, -0.2], np.float32)
    assert_bitwise_equal(env.step(a)[:2], ref.step(a)[:2])


def test_checked_actions_are_float64_whatever_their_dtype():
    """The single env's fast path (a few float entries as Python floats) and the general one
    (anything else, converted first) give the same float64 action; text raises ValueError."""
    from shockenv.envs.monoshock import check_action

    for action in ([1, 0], np.array([1, 0]), np.array([True, False]), np.array([1.0, 0.0], np.float32),
                   np.array([1.0, 0.0]), np.array([3.0, 0.0], np.float16)):
        checked = check_action(action, (2,), "action")
        assert checked.dtype == np.float64
        np.testing.assert_array_equal(checked, [1.0, 0.0])
    with pytest.raises(ValueError, match="could not convert"):
        check_action(np.array(["a", "b"]), (2,), "action")


@pytest.mark.parametrize("shape", [(3,), (1,), (), (2, 2)])
def test_wrong_size_action_raises(shape):
    env = make()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(shape, np.float32))


@pytest.mark.parametrize("shape", [(1, 2), (2, 1)])
def test_same_size_wrong_shape_action_raises(shape):
    env = make()
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(np.zeros(shape, np.float32))


def test_vector_env_rejects_transposed_actions():
    venv = gym.make_vec(ENV_ID, num_envs=4, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    with pytest.raises(ValueError):
        venv.step(np.zeros((2, 4), np.float32))


def test_out_of_range_actions_are_clipped():
    positions = {}
    for scale in (1.0, 5.0, -1.0, -5.0):
        env = make()
        env.reset(seed=0)
        a = np.full(2, scale, np.float32)
        for _ in range(20):
            obs, reward, _, _, info = env.step(a)
        positions[scale] = (obs, reward, info["valve_position"])
    assert_bitwise_equal(positions[5.0], positions[1.0])
    assert_bitwise_equal(positions[-5.0], positions[-1.0])
    # after 20 steps (100 ms, 10 ms lag) the valve sits at its end stops
    np.testing.assert_allclose(positions[1.0][2], 1.0, atol=1e-3)
    np.testing.assert_allclose(positions[-1.0][2], 0.0, atol=1e-3)


def test_step_before_reset_raises():
    with pytest.raises(RuntimeError, match="reset"):
        MonoShockEnv().step(np.zeros(2, np.float32))
    with pytest.raises(gym.error.ResetNeeded):
        make().step(np.zeros(2, np.float32))
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((2, 2), np.float32))


@pytest.mark.parametrize("kwargs, names", [
    pytest.param(dict(fidelity="medium"), ["fidelity", "medium"], id="fidelity"),
    pytest.param(dict(action_mode="force"), ["action_mode", "force"], id="action_mode"),
    pytest.param(dict(action_channels="both"), ["action_channels"], id="action_channels"),
    pytest.param(dict(obs_mode="pixels"), ["obs_mode"], id="obs_mode"),
    pytest.param(dict(control_rate_hz=-1), ["control_rate_hz"], id="control_rate_hz"),
    pytest.param(dict(physics_step_s=3e-4), ["physics_step_s", "divide"], id="physics_step_s"),
    pytest.param(dict(reward_weights={"speed": 1}), ["reward_weights", "speed"], id="reward_weights"),
    pytest.param(dict(speed_mps=-5), ["speed_mps"], id="speed_mps"),
    pytest.param(dict(vehicle="no_such_vehicle"), ["vehicle", "no_such_vehicle"], id="vehicle"),
    pytest.param(dict(overrides=["nope=1"]), ["override", "nope"], id="overrides"),
])
def test_bad_kwargs_raise_naming_the_argument(kwargs, names):
    with pytest.raises(ValueError) as err:
        make(**kwargs)
    for name in names:
        assert name in str(err.value), f"{name!r} not in {str(err.value)!r}"


def test_bad_render_mode_raises():
    # gym.make itself would wrap an rgb_array env in HumanRendering for "human": construct directly
    with pytest.raises(ValueError, match="render_mode"):
        MonoShockEnv(render_mode="human")
    with pytest.raises(ValueError, match="render_mode"):
        gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", render_mode="human")


def test_unknown_reset_option_raises():
    env = make()
    with pytest.raises(ValueError, match="bogus"):
        env.reset(seed=0, options={"bogus": 1})
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match="bogus"):
        venv.reset(seed=0, options={"bogus": 1})


# --- info and reward ---------------------------------------------------------------------------
@pytest.mark.parametrize("reward_weights", [None, {"comfort": 2.0, "road_holding": 0.0, "action_rate": 0.5}])
def test_info_keys_and_reward_is_weighted_sum(reward_weights):
    env = make(reward_weights=reward_weights, road_classes=["D"])
    weights = env.unwrapped.config.reward.weights
    if reward_weights:
        assert all(weights[k] == v for k, v in reward_weights.items())
    assert set(weights) == set(REWARD_TERMS)
    _, info = env.reset(seed=1)
    for key in DOCUMENTED_INFO_KEYS:
        assert key in info, key
    seen_nonzero = dict.fromkeys(REWARD_TERMS, False)
    for a in actions_for(100, (2,), seed=4):
        _, reward, _, _, info = env.step(a)
        for key in DOCUMENTED_INFO_KEYS:
            assert key in info, key
        terms = {k: info[f"reward_{k}"] for k in REWARD_TERMS}
        assert all(np.isfinite(v) and v >= 0.0 for v in terms.values())
        expected = -sum(weights[k] * terms[k] for k in REWARD_TERMS)
        assert reward == pytest.approx(expected, rel=1e-12, abs=1e-300)
        for k in REWARD_TERMS:
            seen_nonzero[k] |= terms[k] > 0
        assert isinstance(info["cavitation"], bool) and isinstance(info["lift_off"], bool)
        assert info["valve_position"].shape == (2,)
    assert seen_nonzero["comfort"] and seen_nonzero["road_holding"] and seen_nonzero["action_rate"]


@pytest.mark.parametrize("road_class, speed", [("A", 10.0), ("D", 30.0), ("C", 20.0)])
def test_road_intensity_normalised_reward_divides_by_gd_times_speed(road_class, speed):
    """Same seed, same road, same actions: the normalised comfort and road-holding terms are the
    plain ones times Gd_C(n0) 20 m/s / (Gd(n0) v); travel and action rate are untouched; the
    vector env scales its terms the same way."""
    from shockenv.road import ISO8608_GD_N0

    gain = ISO8608_GD_N0["C"] * 20.0 / (ISO8608_GD_N0[road_class] * speed)
    options = {"road_class": road_class, "speed_mps": speed, "road_seed": 3}
    plain = make(road_classes=["D"])
    scaled = make(road_classes=["D"], overrides=["reward.normalise_by=road_intensity"])
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point",
                        overrides=["reward.normalise_by=road_intensity"])
    plain.reset(seed=0, options=options)
    scaled.reset(seed=0, options=options)
    venv.reset(seed=0, options=options)
    for a in actions_for(40, (2,), seed=5):
        _, r_plain, _, _, i_plain = plain.step(a)
        _, r_scaled, _, _, i_scaled = scaled.step(a)
        _, r_vec, _, _, i_vec = venv.step(np.stack([a, a]))
        p, s = ({k: i[f"reward_{k}"] for k in REWARD_TERMS} for i in (i_plain, i_scaled))
        for k in ("comfort", "road_holding"):
            assert s[k] == pytest.approx(gain * p[k], rel=1e-12)
            assert i_vec[f"reward_{k}"][0] == s[k]  # the vector env computes bitwise as the single env
        for k in ("travel", "action_rate"):
            assert s[k] == p[k]
        assert r_vec[0] == r_scaled
    assert p["comfort"] > 0 and (gain == 1.0 or r_scaled != pytest.approx(r_plain))


@pytest.mark.parametrize("road_class, speed, events", [("A", 10.0, 0.0), ("D", 30.0, 20.0)])
def test_passive_normalised_reward_is_the_ratio_to_the_passive_damper(road_class, speed, events):
    """normalise_by = passive: the gains are the reciprocal episode means of a passive run on the same
    road (checked against an episode driven at the damper's own setting in an un-normalised env),
    so holding the valve there gives comfort and road-holding terms of mean 1."""
    options = {"road_class": road_class, "speed_mps": speed, "road_seed": 4}
    roads = [f"road.events_per_km={events}"]
    plain = make(overrides=roads)
    ratio = make(overrides=roads + ["reward.normalise_by=passive"])
    plain.reset(seed=0, options=options)
    ratio.reset(seed=0, options=options)
    nominal = (2.0 * ratio.unwrapped.core.nominal_normalised() - 1.0).astype(np.float32)
    acc2, tyre2, terms = [], [], {"comfort": [], "road_holding": []}
    for _ in range(2000):
        *_, info = plain.step(nominal)
        acc2.append(info["wk_acc_sq_mean_m2ps4"])
        tyre2.append(info["tyre_load_rel_sq_mean"])
        *_, info = ratio.step(nominal)
        for k in terms:
            terms[k].append(info[f"reward_{k}"])
    gain = ratio.unwrapped.core.reward_gain[0]
    # not bitwise: the actions are float32, the passive reference holds the float64 setting
    assert gain[0] == pytest.approx(1.0 / np.mean(acc2), rel=1e-6)
    assert gain[1] == pytest.approx(1.0 / np.mean(tyre2), rel=1e-6)
    assert np.mean(terms["comfort"]) == pytest.approx(1.0, rel=1e-6)
    assert np.mean(terms["road_holding"]) == pytest.approx(1.0, rel=1e-6)


@pytest.mark.parametrize("normalise_by", ["none", "passive"])
def test_relative_to_passive_subtracts_a_series_fixed_by_the_road(normalise_by):
    """relative_to_passive: each step's comfort and road-holding terms are those of the plain
    env minus the passive car's at that step, the same series whatever the actions (so the best
    policy is unchanged), and about zero when the valve is held at the damper's own setting. The
    vector env subtracts the same series."""
    options = {"road_class": "C", "speed_mps": 25.0, "road_seed": 6}
    roads = ["road.events_per_km=20.0", f"reward.normalise_by={normalise_by}"]
    plain = make(overrides=roads)
    relative = make(overrides=roads + ["reward.relative_to_passive=true"])
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point",
                        overrides=roads + ["reward.relative_to_passive=true"])
    nominal = (2.0 * relative.unwrapped.core.nominal_normalised() - 1.0).astype(np.float32)
    n_steps = 300
    drives = {"random": list(actions_for(n_steps, (2,), seed=7)), "firm": [np.ones(2, np.float32)] * n_steps,
              "nominal": [nominal] * n_steps}
    subtracted = {}
    for drive, actions in drives.items():
        for env in (plain, relative):
            env.reset(seed=0, options=options)
        venv.reset(seed=0, options=options)
        rows = []
        for a in actions:
            *_, i_plain = plain.step(a)
            _, r_rel, _, _, i_rel = relative.step(a)
            _, r_vec, _, _, i_vec = venv.step(np.stack([a, a]))
            p, q = ({k: i[f"reward_{k}"] for k in REWARD_TERMS} for i in (i_plain, i_rel))
            rows.append([p["comfort"] - q["comfort"], p["road_holding"] - q["road_holding"]])
            for k in ("comfort", "road_holding"):
                assert i_vec[f"reward_{k}"][0] == q[k]  # bitwise, as the single env
            assert (q["travel"], q["action_rate"]) == (p["travel"], p["action_rate"])
            assert r_vec[0] == r_rel
            if drive == "nominal":  # float32 actions against the passive car's float64 setting
                assert abs(q["comfort"]) <= 1e-5 * p["comfort"] + 1e-12
                assert abs(q["road_holding"]) <= 1e-5 * p["road_holding"] + 1e-12
        subtracted[drive] = np.array(rows)
    assert np.all(subtracted["nominal"] > 0)
    np.testing.assert_allclose(subtracted["random"], subtracted["nominal"], rtol=1e-10)
    np.testing.assert_allclose(subtracted["firm"], subtracted["nominal"], rtol=1e-10)


def test_bad_relative_to_passive_is_named():
    with pytest.raises(ValueError, match="relative_to_passive"):
        make(overrides=["reward.relative_to_passive=3"])


def test_bad_normalise_by_is_named():
    with pytest.raises(ValueError, match="normalise_by"):
        make(overrides=["reward.normalise_by=passiv"])


# --- rendering ---------------------------------------------------------------------------------
def test_render_rgb_array():
    pytest.importorskip("shockenv.envs.render")
    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    for a in actions_for(5, (2,)):
        env.step(a)
    frame = env.render()
    assert isinstance(frame, np.ndarray) and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.dtype == np.uint8 and frame.shape[0] > 0 and frame.shape[1] > 0
    assert frame.std() > 0  # not a blank frame
    env.close()
    plain = make()
    plain.reset(seed=0)
    assert plain.render() is None


# --- physics failures: the health guard (issue 11) ----------------------------------------------
def _spike(height_m: float, width_m: float = 0.05) -> "shockenv.road.RoadProfile":
    """A flat road with a triangular spike at 20 m (a 20 m spike at 40 m/s drives the chamber
    pressures far past the model's validity bound within one control step)."""
    from shockenv.road import RoadProfile

    return RoadProfile(np.array([0.0, 20.0, 20.0 + width_m, 20.0 + 2 * width_m, 400.0]),
                       np.array([0.0, 0.0, height_m, 0.0, 0.0]))


SPIKE = {"speed_mps": 40.0}


def _all_finite(*values) -> bool:
    for v in values:
        if isinstance(v, dict):
            if not _all_finite(*v.values()):
                return False
        else:
            a = np.asarray(v)
            if a.dtype.kind == "f" and not np.isfinite(a).all():
                return False
    return True


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
@pytest.mark.parametrize("height_m", [0.3, 5.0, 20.0])
def test_a_road_spike_gives_a_solver_error_or_finite_steps_never_nan(fidelity, height_m):
    from shockenv.solvers import SolverError

    env = make(fidelity=fidelity)
    _, info = env.reset(seed=0, options={**SPIKE, "road_profile": _spike(height_m)})
    raised = None
    for _ in range(150):  # the spike is passed at 0.5 s (step 100)
        try:
            obs, reward, _, _, info = env.step(np.ones(2, np.float32))
        except SolverError as e:
            raised = e
            break
        assert _all_finite(obs, reward, info) and not info["physics_failure"]
    if height_m >= 20.0:
        assert raised is not None and "validity bound" in str(raised) and raised.t == pytest.approx(0.505)
        assert "z_s=" in str(raised) and np.isfinite(raised.state).all()
        with pytest.raises(RuntimeError, match="reset"):
            env.step(np.ones(2, np.float32))  # a failed episode needs a reset
        obs, info = env.reset(seed=1)
        assert _all_finite(obs, info) and info["time_s"] == 0.0
    elif height_m >= 5.0:  # the head side peaks near the validity bound (0.1 x bulk modulus, 152 MPa)
        assert raised is None or "validity bound" in str(raised)
    else:
        assert raised is None


def test_vector_env_flags_a_failed_car_and_keeps_the_others_in_sync():
    """Car 1 hits the spike and fails; cars 0 and 2 go on exactly as single envs would, the
    failed car is truncated with reward 0, flagged with its reason, and autoresets."""
    n, options = 3, {**SPIKE, "road_class": "A"}
    venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point")
    singles = [make() for _ in range(n)]
    venv.reset(seed=0, options=options)
    for i in (0, 2):
        singles[i].reset(seed=i, options=options)
    venv.reset(options={**SPIKE, "road_profile": _spike(20.0), "reset_mask": np.array([False, True, False])})
    core = venv.unwrapped.core
    actions = actions_for(110, (n, 2), seed=8)
    failed_at = None
    for k, a in enumerate(actions, start=1):
        obs, rewards, terminated, truncated, info = venv.step(a)
        assert _all_finite(obs, rewards, info) and np.isfinite(core.ys).all()
        assert not terminated.any()
        for i in (0, 2):
            s_obs, s_rew, _, s_trunc, s_info = singles[i].step(a[i])
            assert_bitwise_equal(obs[i], s_obs, f"car {i} obs at step {k}")
            assert_bitwise_equal(float(rewards[i]), s_rew, f"car {i} reward at step {k}")
            assert info["time_s"][i] == s_info["time_s"] == pytest.approx(k / 200.0)
        if failed_at is None and info["physics_failure"][1]:
            failed_at = k
            assert truncated.tolist() == [False, True, False] and rewards[1] == 0.0
            assert info["physics_failure"].tolist() == [False, True, False]
            assert info["failure_reason"][1].startswith("validity bound") and info["failure_reason"][0] == ""
            assert info["time_s"][1] == pytest.approx((k - 1) / 200.0)  # the failed step is not counted
            assert info["reward_comfort"][1] == 0.0
        elif failed_at is not None and k == failed_at + 1:  # NEXT_STEP autoreset of the failed car
            assert rewards[1] == 0.0 and info["time_s"][1] == 0.0 and not info["physics_failure"][1]
    assert failed_at == 101
    venv.close()


def test_sb3_vec_env_flags_and_resets_a_failed_car_in_the_same_step():
    pytest.importorskip("stable_baselines3")
    from shockenv.envs.sb3 import MonoShockSB3VecEnv

    sb3 = MonoShockSB3VecEnv(2)
    sb3.seed(0)
    sb3.set_options({**SPIKE, "road_profile": _spike(20.0)})
    sb3.reset()
    for k in range(1, 103):
        obs, rewards, dones, infos = sb3.step(np.zeros((2, 2), np.float32))
        assert np.isfinite(obs).all() and np.isfinite(rewards).all()
        if dones.any():
            break
    assert k == 101 and dones.all()
    for info in infos:
        assert info["physics_failure"] and info["TimeLimit.truncated"]
        assert info["failure_reason"].startswith("validity bound")
        assert np.isfinite(info["terminal_observation"]).all()
    assert all(info["time_s"] == 0.0 for info in sb3.reset_infos)


def test_a_fixed_road_the_passive_reference_cannot_ride_raises_at_reset():
    """The reward's passive run on a road the caller fixed fails: the reset raises, saying the
    road is fixed (it is never swapped for another)."""
    from shockenv.solvers import SolverError

    env = make(overrides=["reward.relative_to_passive=true"])
    with pytest.raises(SolverError, match=r"passive reference of car 0.*\(its road is fixed\)"):
        env.reset(seed=0, options={**SPIKE, "road_profile": _spike(20.0)})


def test_a_drawn_road_the_passive_reference_cannot_ride_is_drawn_again(monkeypatch):
    """An autoreset must not end a training run on one bad draw: when the passive run fails on a
    road drawn from the car's generator, the whole draw (road, noise, car) is made again, up to
    PASSIVE_REDRAWS times, reproducibly; then the reset raises, naming the redraws."""
    from shockenv.envs import core as core_mod
    from shockenv.solvers import SolverError

    real = core_mod.SimCore.passive_series
    failures = {"left": 0, "roads": []}

    def flaky(self, i):
        failures["roads"].append(self.roads[i].copy())
        if failures["left"] > 0:
            failures["left"] -= 1
            raise SolverError("validity bound (test)", 0.1, np.zeros(2), ("a", "b"))
        return real(self, i)

    monkeypatch.setattr(core_mod.SimCore, "passive_series", flaky)
    kwargs = {"overrides": ["reward.relative_to_passive=true"], "randomisation": {"sprung_mass": (0.8, 1.2)}}
    env = make(**kwargs)
    failures["left"] = 1
    _, info = env.reset(seed=3)
    first, second = failures["roads"]
    assert not np.array_equal(first, second)  # a new road
    np.testing.assert_array_equal(env.unwrapped.core.roads[0], second)
    steps = [env.step(a)[:2] for a in actions_for(20, (2,), seed=3)]
    again = make(**kwargs)  # the same seed and the same failure give the same episode
    failures.update(left=1, roads=[])
    _, info_again = again.reset(seed=3)
    assert info_again["car_sprung_mass_kg"] == info["car_sprung_mass_kg"]
    for (obs, rew), a in zip(steps, actions_for(20, (2,), seed=3)):
        obs2, rew2 = again.step(a)[:2]
        assert_bitwise_equal(obs, obs2)
        assert rew == rew2
    failures.update(left=core_mod.PASSIVE_REDRAWS + 1, roads=[])
    with pytest.raises(SolverError, match=f"after {core_mod.PASSIVE_REDRAWS} redraw"):
        env.reset(seed=4)
    assert len(failures["roads"]) == core_mod.PASSIVE_REDRAWS + 1


def test_first_vector_reset_with_a_mask_initialises_every_car():
    venv = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point")
    ref = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point")
    obs, info = venv.reset(seed=5, options={"reset_mask": np.array([True, False, False])})
    ref_obs, ref_info = ref.reset(seed=5)
    assert info["_time_s"].all() and info["_physics_failure"].all()
    assert_bitwise_equal(obs, ref_obs)
    core = venv.unwrapped.core
    assert (core.ys == core.y0).all()
    for a in actions_for(20, (3, 2), seed=5):
        out, ref_out = venv.step(a), ref.step(a)
        assert_bitwise_equal(out[:-1], ref_out[:-1])
        assert not out[-1]["physics_failure"].any()
    venv.close()
    ref.close()


def _failing_core(fidelity: str = "full"):
    from shockenv.envs.config import make_config
    from shockenv.envs.core import SimCore

    core = SimCore(make_config(fidelity=fidelity), 1)
    core.reset_car(0, np.random.default_rng(0))
    return core


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
def test_failure_reasons_say_what_happened(fidelity):
    from shockenv.envs import kernel as kn
    from shockenv.solvers import fast

    core = _failing_core(fidelity)
    y0, report0 = core.ys[0].copy(), core.reports[0].copy()
    lo, hi = core.config.damper.stroke_limits_m

    def reason(status: int, y=None, ytmp=None, report=None) -> str:
        core.status[0] = status
        core.ys[0] = y0 if y is None else y
        core.ytmps[0] = y0 if ytmp is None else ytmp
        core.reports[0] = report0 if report is None else report
        return core.failure_reason(0)

    beyond = y0.copy()
    beyond[0] = beyond[2] + hi + 0.01  # extended past the rod-side chamber
    assert reason(kn.H_VOLUME, y=beyond).startswith("stroke limit")
    assert reason(fast.BAD_VOLUME, ytmp=beyond).startswith("stroke limit")
    no_gas = y0.copy()
    no_gas[-1] = -1e-6  # the gas volume through zero at mid-stroke
    assert reason(kn.H_VOLUME, y=no_gas).startswith("numerical blow-up: gas volume")
    assert reason(fast.BAD_VOLUME, y=no_gas).startswith("numerical blow-up: gas volume")
    assert reason(fast.SINGULAR).startswith("step rejected")
    assert reason(fast.NON_FINITE).startswith("numerical blow-up")
    assert reason(kn.H_NON_FINITE).startswith("numerical blow-up")
    hot = report0.copy()
    hot[kn.R_PEAK_P] = 200e6
    assert reason(kn.H_PRESSURE, report=hot).startswith("validity bound: pressure 200 MPa")
    # the kernel's guard classifies the same states
    assert kn.car_health(beyond, report0, core.p) == kn.H_VOLUME
    assert kn.car_health(no_gas, report0, core.p) == kn.H_VOLUME
    assert kn.car_health(y0, hot, core.p) == kn.H_PRESSURE
    nan_report = report0.copy()
    nan_report[kn.R_PG] = np.nan
    assert kn.car_health(y0, nan_report, core.p) == kn.H_NON_FINITE
    assert kn.car_health(y0, report0, core.p) == kn.OK


def test_an_unhealthy_step_raises_in_the_single_env_naming_time_and_state():
    """A state the solver accepts but the guard refuses (the gas volume pushed through zero)
    raises before anything of the step is returned."""
    from shockenv.solvers import SolverError

    env = make()
    env.reset(seed=0)
    core = env.unwrapped.core
    for _ in range(3):
        env.step(np.zeros(2, np.float32))
    core.ys[0, -1] = -1e-9  # the kernel's first stage refuses it: a volume through zero
    with pytest.raises(SolverError, match=r"numerical blow-up: gas volume .* at t = 0.02 s, state: z_s="):
        env.step(np.zeros(2, np.float32))


# --- threading layer (issue 11) ----------------------------------------------------------------
_THREADS_SCRIPT = """
import threading, numpy as np, gymnasium as gym, numba
{first}
import shockenv
venvs = [gym.make_vec("MonoShock-v0", num_envs=4, vectorization_mode="vector_entry_point") for _ in range(3)]
for v in venvs:
    v.reset(seed=0)
def run(v):
    for _ in range(200):  # without the lock, workqueue aborts within ~100 concurrent steps here
        v.step(np.zeros((4, 2), np.float32))
threads = [threading.Thread(target=run, args=(v,)) for v in venvs]
[t.start() for t in threads]
[t.join() for t in threads]
print(numba.threading_layer())
"""


@pytest.mark.parametrize("first", ["", "import numba", "import torch"])
def test_threading_layer_is_chosen_whatever_the_import_order_and_threads_may_share_it(first):
    """shockenv picks tbb (workqueue without the tbb package; no OpenMP wait policy to depend on)
    with numba or torch imported first; three vector envs stepped from three threads at once do
    not abort (the workqueue layer aborts the process on concurrent launches: shockenv's launches
    take turns)."""
    if first == "import torch":
        pytest.importorskip("torch")
    env = {k: v for k, v in __import__("os").environ.items() if not k.startswith("NUMBA_THREADING_LAYER")}
    res = subprocess.run([sys.executable, "-c", _THREADS_SCRIPT.format(first=first)], capture_output=True, text=True,
                         env=env, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.strip().splitlines()[-1] == _EXPECTED_LAYER


def _tbb_installed() -> bool:
    from importlib import metadata

    try:
        metadata.distribution("tbb")
    except metadata.PackageNotFoundError:
        return False
    return True


#: tbb where its package is installed (a dependency on x86-64): in a virtualenv numba alone does not
#: find pip's TBB runtime and quietly takes workqueue (shockenv._load_pip_tbb); workqueue otherwise
_EXPECTED_LAYER = "tbb" if _tbb_installed() else "workqueue"


def test_tbb_is_a_dependency_where_its_wheels_exist():
    """On x86-64 (the only machines pip's tbb has wheels for) the tbb layer must be there to choose."""
    import platform

    if platform.machine() in ("x86_64", "AMD64"):
        assert _tbb_installed()


def test_one_car_vector_env_autoresets_like_sync_vector_env():
    kwargs = dict(episode_duration_s=3 / 200.0)
    venv = gym.make_vec(ENV_ID, num_envs=1, vectorization_mode="vector_entry_point", **kwargs)
    sync = gym.vector.SyncVectorEnv([lambda: make(**kwargs)])
    out_v, out_s = [venv.reset(seed=1)], [sync.reset(seed=1)]
    for a in actions_for(9, (1, 2), seed=3):
        out_v.append(venv.step(a))
        out_s.append(sync.step(a))
    for k, (v, s) in enumerate(zip(out_v, out_s)):
        assert_bitwise_equal(v, s, f"step {k}")
    venv.close()
    sync.close()
