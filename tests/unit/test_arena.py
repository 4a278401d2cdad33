"""The arena behind the compiled control step: packed arrays keep their values and shapes, the
Python views and the compiled views are the same memory, and bad input is refused."""

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from shockenv.envs import arena


@njit
def _add_one(f64, i64, layout, kinds):
    """Add 1 to every entry of every packed array through its compiled view (kind: 1-3 axes,
    negative for int64)."""
    for k in range(kinds.shape[0]):
        if kinds[k] == 1:
            arena.view1(f64, layout, k)[:] += 1.0
        elif kinds[k] == 2:
            arena.view2(f64, layout, k)[:] += 1.0
        elif kinds[k] == 3:
            arena.view3(f64, layout, k)[:] += 1.0
        elif kinds[k] == -1:
            arena.view1(i64, layout, k)[:] += 1
        elif kinds[k] == -2:
            arena.view2(i64, layout, k)[:] += 1
        else:
            arena.view3(i64, layout, k)[:] += 1


@njit
def _read_as_two_axes(f64, layout, k):
    return arena.view2(f64, layout, k).shape[0]


shapes = st.lists(st.integers(0, 4), min_size=1, max_size=3).map(tuple)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(shapes, st.booleans()), min_size=1, max_size=8), st.integers(0, 2**32 - 1))
def test_packed_views_hold_the_arrays_and_share_memory_with_the_compiled_views(specs, seed):
    rng = np.random.default_rng(seed)
    arrays = [rng.integers(-9, 9, shape).astype(np.int64) if is_int else rng.standard_normal(shape)
              for shape, is_int in specs]
    packed, views = arena.pack(arrays)
    for a, v in zip(arrays, views):
        assert v.dtype == a.dtype and v.shape == a.shape and v.flags.c_contiguous
        np.testing.assert_array_equal(v, a)
        assert a.size == 0 or np.shares_memory(v, packed.i64 if a.dtype == np.int64 else packed.f64)
    kinds = np.array([(-1 if a.dtype == np.int64 else 1) * a.ndim for a in arrays], dtype=np.int64)
    _add_one(*packed.args, kinds)
    for a, v in zip(arrays, views):
        np.testing.assert_array_equal(v, a + 1)  # each compiled view wrote exactly its own array


def test_a_view_read_with_the_wrong_axes_raises():
    packed, _ = arena.pack([np.zeros(3), np.zeros((2, 2, 2))])
    with pytest.raises(ValueError, match="wrong number of axes"):
        _read_as_two_axes(packed.f64, packed.layout, 1)


@pytest.mark.parametrize("bad", [np.zeros(3, dtype=np.float32), np.zeros(3, dtype=bool), np.zeros((1, 1, 1, 1)),
                                 np.float64(1.0), [1.0, 2.0]])
def test_only_float64_and_int64_arrays_of_one_to_three_axes_pack(bad):
    with pytest.raises(ValueError, match=r"arrays\[1\]"):
        arena.pack([np.zeros(2), bad])


@pytest.mark.parametrize("duplicate", [copy.deepcopy, lambda env: pickle.loads(pickle.dumps(env))])
def test_a_copied_env_steps_its_own_packed_arrays(duplicate):
    """After a copy the core's attributes are views of the copy's buffers again (a pickled view
    is an array of its own), so the compiled step and Python read the same state."""
    env = gym.make("MonoShock-v0").unwrapped
    env.reset(seed=3)
    env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    twin = duplicate(env)
    core = twin._core
    for a in core.packed_arrays():
        assert a.size == 0 or np.shares_memory(a, core._packed.i64 if a.dtype == np.int64 else core._packed.f64)
    for a, b in zip(env._core.packed_arrays(), core.packed_arrays()):
        assert not np.shares_memory(a, b)
    action = np.full(env.action_space.shape, 0.3, dtype=np.float32)
    for _ in range(3):
        obs, reward, *_ = env.step(action)
        obs_twin, reward_twin, *_ = twin.step(action)
        assert reward_twin == reward
        np.testing.assert_array_equal(obs_twin, obs)
    np.testing.assert_array_equal(core.ys, env._core.ys)
