"""Soak of MonoShock-v0: 100,000 random bang-bang steps per fidelity on ISO 8608 class H at 40 m/s.

Every action entry is randomly -1 or +1 each step; every episode starts on a class H road at
40 m/s (episodes of 500 steps, so each of the 16 cars sees a dozen roads). The vector env
(16 cars) makes it fast: about 10 s in all on two cores with the numba cache warm (a cold
cache adds the kernel compilation, about a minute). The per-fidelity statistics are
collected once (module-scoped fixture) and checked by the tests below.
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np
import pytest

import shockenv  # noqa: F401
from shockenv.envs import kernel as kn

pytestmark = pytest.mark.slow

N_ENVS = 16
STEPS = {"full": 100_000, "reduced": 100_000}  # env steps (N_ENVS per vector step)
EPISODE_STEPS = 500
OPTIONS = {"road_class": "H", "speed_mps": 40.0}
P_MAX_PA = 0.1 * 1.52e9  # the linearised oil state equation (2.18) needs P << bulk modulus


def _finite_infos(infos: dict, where: str = "info") -> None:
    for key, value in infos.items():
        if isinstance(value, dict):
            _finite_infos(value, f"{where}[{key!r}]")
        else:
            a = np.asarray(value)
            if a.dtype.kind == "f":
                assert np.isfinite(a).all(), f"{where}[{key!r}] = {a}"


def _soak(fidelity: str) -> dict:
    venv = gym.make_vec("MonoShock-v0", num_envs=N_ENVS, vectorization_mode="vector_entry_point",
                        fidelity=fidelity, max_episode_steps=EPISODE_STEPS)
    core = venv.unwrapped.core
    rng = np.random.default_rng(2024)
    signs = np.array([-1.0, 1.0], dtype=np.float32)
    obs, infos = venv.reset(seed=0, options=OPTIONS)
    stats = dict(p_chamber_min=np.inf, p_chamber_max=0.0, p_peak_max=0.0, p_gas_min=np.inf, travel_max=0.0,
                 tyre_min=np.inf, cavitation=0, bump_stop=0, lift_off=0, episodes=N_ENVS, steps=0)
    t0 = time.perf_counter()
    while stats["steps"] < STEPS[fidelity]:
        actions = rng.choice(signs, size=venv.action_space.shape)
        obs, rewards, terminated, truncated, infos = venv.step(actions)
        stats["steps"] += N_ENVS
        assert np.isfinite(obs).all() and np.isfinite(rewards).all()
        _finite_infos(infos)
        assert np.isfinite(core.ys).all()
        assert not terminated.any()
        assert not infos["physics_failure"].any(), infos["failure_reason"][infos["physics_failure"]]
        p = np.concatenate([infos["p_rod_pa"], infos["p_head_pa"]])
        stats["p_chamber_min"] = min(stats["p_chamber_min"], p.min())
        stats["p_chamber_max"] = max(stats["p_chamber_max"], p.max())
        stats["p_peak_max"] = max(stats["p_peak_max"], core.reports[:, kn.R_PEAK_P].max())  # within the step
        stats["p_gas_min"] = min(stats["p_gas_min"], infos["p_gas_pa"].min())
        stats["travel_max"] = max(stats["travel_max"], np.abs(infos["travel_m"]).max())
        stats["tyre_min"] = min(stats["tyre_min"], infos["tyre_force_n"].min())
        for flag in ("cavitation", "bump_stop", "lift_off"):
            stats[flag] += int(infos[flag].sum())
        if truncated.any():  # every new episode on class H at 40 m/s (instead of the default autoreset)
            obs, infos = venv.reset(options={**OPTIONS, "reset_mask": truncated})
            assert np.isfinite(obs).all()
            stats["episodes"] += int(truncated.sum())
    stats["seconds"] = time.perf_counter() - t0
    venv.close()
    print(f"\nsoak {fidelity}: " + ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                           for k, v in stats.items()))
    return stats


@pytest.fixture(scope="module", params=["full", "reduced"])
def soak(request):
    return request.param, _soak(request.param)


def test_soak_is_finite_and_within_physical_bounds(soak):
    fidelity, s = soak
    assert s["steps"] >= STEPS[fidelity]
    assert s["p_chamber_min"] >= 0.0
    assert s["p_gas_min"] > 0.0
    assert s["travel_max"] < 0.3
    assert s["tyre_min"] >= 0.0
    # the scenario is as harsh as intended: the stops and lift-off are hit all the time
    assert s["bump_stop"] > 0 and s["lift_off"] > 0


def test_soak_chamber_pressure_stays_where_the_oil_model_holds(soak):
    # class H at 40 m/s drives stroke rates of 15-20 m/s and chamber pressures up to ~120 MPa
    _, s = soak
    assert s["p_chamber_max"] < P_MAX_PA and s["p_peak_max"] < P_MAX_PA, (s["p_chamber_max"], s["p_peak_max"])
