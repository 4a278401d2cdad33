"""Property-based fuzz of every way a user configures MonoShock-v0.

Each draw of env keyword arguments, reset options or a YAML config file must end in one of two
ways: a clear error (``ValueError``/``TypeError``, ``ConfigError`` included, whose message names
one of the keys that were drawn) raised before any physics runs, or a finite run of a few
steps (finite observations and rewards). Anything else (``ZeroDivisionError``,
``OverflowError``, ``IndexError``, ``UnicodeDecodeError``, a NaN reward, a reset that does not
return) fails. Kept cheap for CI: reduced fidelity, episodes of a few control steps, few examples
(``SHOCKENV_FUZZ_EXAMPLES`` and ``SHOCKENV_FUZZ_RUNS`` raise the counts for a longer local search).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

from hypothesis import HealthCheck, event, given, settings  # noqa: E402  (a dev dependency: CI runs this)
from hypothesis import strategies as st  # noqa: E402

import shockenv.envs  # noqa: E402,F401  (registers MonoShock-v0)
from shockenv.config import ConfigError  # noqa: E402
from shockenv.envs import make_config  # noqa: E402

ENV_ID = "MonoShock-v0"
FUZZ = settings(max_examples=int(os.environ.get("SHOCKENV_FUZZ_EXAMPLES", 60)), deadline=None, suppress_health_check=[HealthCheck.too_slow],
                derandomize=True, database=None)
RUN = settings(max_examples=int(os.environ.get("SHOCKENV_FUZZ_RUNS", 25)), deadline=None, suppress_health_check=[HealthCheck.too_slow],
               derandomize=True, database=None)

# --------------------------------------------------------------------------- strategies
_extreme = st.sampled_from([0.0, -1.0, 1e-300, 1e300, math.nan, math.inf, -math.inf])
_junk = st.builds(lambda x: x, st.one_of(  # one branch of a one_of, not five
    st.none(), st.booleans(), st.text(max_size=4), st.lists(st.integers(), max_size=2),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=1)))


def _number(lo: float, hi: float, *, integer: bool = False) -> st.SearchStrategy:
    """Values near a sensible range, extremes, numpy scalars, and values of the wrong type."""
    good = (st.integers(int(lo), int(hi)) if integer
            else st.floats(lo, hi, allow_nan=False, allow_infinity=False))
    numpy = good.map(np.int64 if integer else np.float32)
    return st.one_of(good, good, numpy, _extreme, _junk)


_classes = st.lists(st.sampled_from(["A", "B", "C", "D", "H", "Z", "a"]), min_size=0, max_size=3)

#: gym.make / make_config keyword arguments (an episode of 1..12 control steps when valid)
ENV_KWARGS = {
    "fidelity": st.sampled_from(["reduced", "reduced", "full", "medium", 3]),
    "road_classes": st.one_of(_classes, _junk),
    "speed_mps": st.one_of(_number(0.5, 60.0), st.tuples(_number(1.0, 20.0), _number(20.0, 60.0))),
    "action_mode": st.sampled_from(["preload", "bleed", "both", "none", None]),
    "action_channels": st.sampled_from(["shared", "separate", "many"]),
    "obs_mode": st.sampled_from(["full", "sensors", "camera"]),
    "control_rate_hz": st.sampled_from([100.0, 200.0, np.float32(200.0), np.int64(100), 0.5, 1e9, 300.0, True]),
    "physics_step_s": st.sampled_from([2.5e-4, 5e-4, 1e-4, 3e-4, 1e-9, 0.01, np.float64(2.5e-4)]),
    "episode_duration_s": st.one_of(st.floats(0.0, 0.06), _extreme, st.just(np.float32(0.03))),
    "reward_weights": st.one_of(
        st.dictionaries(st.sampled_from(["comfort", "road_holding", "travel", "action_rate", "speed"]),
                        _number(0.0, 10.0), max_size=3), _junk),
    "overrides": st.lists(st.sampled_from([
        "reward.comfort_scale_mps2=1e-300", "reward.travel_scale_m=1e300", "reward.comfort_scale_mps2=0.5",
        "reward.normalise_by=road_intensity", "reward.normalise_by=passive", "reward.relative_to_passive=true",
        "road.events_per_km=1e9", "road.events_per_km=50", "road.n_min_cycles_per_m=1e-300",
        "observation.mode=sensors", "observation.delay_steps=3", "observation.accel_noise_std_mps2=1e300",
        "observation.pressure_noise_std_pa=1e4", "observation.preview_distances_m=[0.5, 2.0]",
        "action.time_constant_firming_s=1e-300", "action.rate_limit_per_s=1e300",
        "action.bleed_area_range_m2=[1.0, 1e-6]", "damper.rebound_port.diameter_m=0.05",
        "damper.tube.rod_diameter_m=0.05", "damper.piston.radial_gap_m=0.01", "vehicle.sprung_mass_kg=1e-300",
        "vehicle.bump_stops.compression_clearance_m=0.9", "vehicle.gravity_mps2=1.6", "nope=1", "road.classes=[Z]",
        "reward.comfort=1e300", "damper.gas.pressure_pa=5e5"]), max_size=3),
}

_OPTION_VALUES = {
    "road_class": st.one_of(st.sampled_from(["A", "C", "D", "H", None]), st.just(np.str_("B")),
                            st.sampled_from(["Z", "c", 3])),
    "speed_mps": st.one_of(st.floats(0.1, 100.0), st.floats(0.1, 100.0), st.just(np.float32(25.0)), st.none(),
                           _number(0.5, 60.0)),
    "road_seed": st.one_of(st.integers(0, 2**40), st.just(np.int64(7)), st.none(), st.integers(-3, -1), _junk),
    "road_profile": st.one_of(st.none(), st.just("flat"), st.just("flat"), _junk),
}
_BAD_OPTION = st.one_of(st.just({}), st.just({}), st.just({}), st.just({"bogus": 1}), st.just({"scenario": 3}))


def _key_names(key: str) -> set[str]:
    """Names by which an error may point at a drawn key: the key and each dotted part."""
    return {key, *key.split(".")}


def _assert_clear(exc: BaseException, keys: set[str]) -> None:
    assert isinstance(exc, (ValueError, TypeError)), f"{type(exc).__name__}: {exc}"
    assert not isinstance(exc, UnicodeError), repr(exc)
    msg = str(exc)
    assert any(k in msg or repr(k) in msg for k in keys), f"the error does not name any of {sorted(keys)}: {msg}"
    event(f"clear {type(exc).__name__}")


def _run_few_steps(env, n: int = 3) -> None:
    obs, info = env.reset(seed=0)
    assert np.all(np.isfinite(obs)), obs
    for _ in range(n):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert np.all(np.isfinite(obs)), obs
        assert math.isfinite(reward), reward
        if terminated or truncated:
            break
    event("finite run")


# --------------------------------------------------------------------------- env kwargs
@FUZZ
@given(st.fixed_dictionaries({}, optional=ENV_KWARGS))
def test_make_config_gives_a_config_or_a_clear_error(kwargs: dict) -> None:
    names = set().union(*(_key_names(k) for k in kwargs)) | {
        name for o in kwargs.get("overrides", []) for name in _key_names(o.partition("=")[0])}
    try:
        cfg = make_config(**kwargs)
    except Exception as exc:  # noqa: BLE001 - the property is about the kind of exception
        _assert_clear(exc, names)
        return
    assert cfg.max_episode_steps >= 1


#: valid values across their whole accepted range (edges included): these must all run
GOOD_KWARGS = {
    "road_classes": st.lists(st.sampled_from("ABCDEFGH"), min_size=1, max_size=3),
    "speed_mps": st.one_of(st.floats(0.1, 100.0), st.just(np.float32(30.0)),
                           st.tuples(st.floats(0.1, 50.0), st.floats(50.0, 100.0))),
    "action_mode": st.sampled_from(["preload", "bleed", "both"]),
    "action_channels": st.sampled_from(["shared", "separate"]),
    "obs_mode": st.sampled_from(["full", "sensors"]),
    "control_rate_hz": st.sampled_from([100.0, 200.0, np.float32(400.0), np.int64(50), 1000.0]),
    "reward_weights": st.dictionaries(st.sampled_from(["comfort", "road_holding", "travel", "action_rate"]),
                                      st.one_of(st.floats(0.0, 1e6), st.just(np.float32(2.0))), max_size=4),
    "overrides": st.lists(st.sampled_from([
        "reward.comfort_scale_mps2=1e-3", "reward.comfort_scale_mps2=1e3", "reward.travel_scale_m=1e-4",
        "reward.travel_scale_m=1.0", "reward.normalise_by=road_intensity", "reward.normalise_by=passive",
        "reward.relative_to_passive=true", "reward.comfort_weighting=none", "road.events_per_km=100",
        "road.n_min_cycles_per_m=1e-3", "road.n_max_cycles_per_m=0.5", "observation.delay_steps=100",
        "observation.mode=sensors", "observation.sensor_pressures=true", "observation.accel_noise_std_mps2=1e3",
        "observation.height_noise_std_m=1.0", "observation.pressure_noise_std_pa=1e8",
        "observation.preview_distances_m=[0.0, 50.0]", "action.time_constant_firming_s=1e-9",
        "action.time_constant_softening_s=10.0", "action.rate_limit_per_s=1e6", "action.rate_limit_per_s=1e-6",
        "action.blow_off_range_pa=[0.0, 1e8]", "action.bleed_area_range_m2=[5e-4, 1e-9]",
        "damper.gas.pressure_pa=5e5", "vehicle.sprung_mass_kg=600", "vehicle.unsprung_mass_kg=30",
        "road.class_weights=[1e6, 0, 0, 0]"]), max_size=4, unique=True),
}


@RUN
@given(good=st.fixed_dictionaries({"fidelity": st.just("reduced"), "episode_duration_s": st.floats(0.005, 0.03)},
                                  optional=GOOD_KWARGS),
       bad=st.one_of(st.just({}), st.just({}), st.fixed_dictionaries({}, optional=ENV_KWARGS)))
def test_gym_make_gives_a_finite_run_or_a_clear_error(good: dict, bad: dict) -> None:
    kwargs = {**good, **bad}
    if bad.get("fidelity") == "full":
        kwargs["fidelity"] = "reduced"  # keep the fuzz cheap
    names = set().union(*(_key_names(k) for k in kwargs)) | {
        name for o in kwargs.get("overrides", []) for name in _key_names(o.partition("=")[0])}
    try:
        env = gym.make(ENV_ID, **kwargs)
    except Exception as exc:  # noqa: BLE001
        _assert_clear(exc, names)
        return
    try:
        _run_few_steps(env)
    finally:
        env.close()


# --------------------------------------------------------------------------- reset options
@pytest.fixture(scope="module")
def short_env():
    env = gym.make(ENV_ID, fidelity="reduced", episode_duration_s=0.02,
                   overrides=["reward.normalise_by=road_intensity", "road.events_per_km=20"])
    yield env
    env.close()


@RUN
@given(options=st.one_of(st.builds(lambda a, b: {**a, **b}, st.fixed_dictionaries({}, optional=_OPTION_VALUES),
                                    _BAD_OPTION), st.just(None), _junk))
def test_reset_options_give_a_finite_run_or_a_clear_error(short_env, options) -> None:
    from shockenv.road import flat

    if isinstance(options, dict) and options.get("road_profile") == "flat":
        options["road_profile"] = flat(50.0)
    keys = set(options) if isinstance(options, dict) else set()
    keys |= {f"options['{k}']" for k in keys} | {"reset options", "options"}
    try:
        obs, _ = short_env.reset(seed=1, options=options)
    except Exception as exc:  # noqa: BLE001
        _assert_clear(exc, keys)
        return
    assert np.all(np.isfinite(obs))
    for _ in range(2):
        obs, reward, *_ = short_env.step(short_env.action_space.sample())
        assert np.all(np.isfinite(obs)) and math.isfinite(reward)
    event("finite run")


# --------------------------------------------------------------------------- YAML files
_yaml_value = st.one_of(st.floats(allow_nan=False, width=32), st.integers(-5, 10**6), st.booleans(), st.none(),
                        st.sampled_from(["reduced", "full", "wk", "1e-300", "yes"]),
                        st.lists(st.floats(-1, 100, allow_nan=False), max_size=3))
_YAML_KEYS = st.sampled_from([
    "fidelity", "control_rate_hz", "physics_step_s", "episode_duration_s", "reward.comfort_scale_mps2",
    "reward.travel_scale_m", "reward.normalise_by", "road.events_per_km", "road.speed_range_mps",
    "road.classes", "road.class_weights", "observation.delay_steps", "action.blow_off_range_pa",
    "damper.rebound_port.count", "damper.tube.rod_diameter_m", "vehicle.unsprung_mass_kg", "vehicle",
    "damper", "bogus", "road.bogus"])


def _nest(pairs: list[tuple[str, object]]) -> dict:
    data: dict = {}
    for key, value in pairs:
        node, parts = data, key.split(".")
        for part in parts[:-1]:
            child = node.get(part)
            if not isinstance(child, dict):
                child = node[part] = {}
            node = child
        node[parts[-1]] = value
    return data


@FUZZ
@given(pairs=st.lists(st.tuples(_YAML_KEYS, _yaml_value), max_size=4))
def test_yaml_configs_give_a_config_or_a_clear_error(tmp_path_factory, pairs) -> None:
    path: Path = tmp_path_factory.mktemp("yaml") / "env.yaml"
    path.write_text(yaml.safe_dump(_nest(pairs)), encoding="utf-8")
    names = set().union(*(_key_names(k) for k, _ in pairs)) if pairs else set()
    try:
        cfg = make_config(path)
    except Exception as exc:  # noqa: BLE001
        _assert_clear(exc, names | {str(path)})
        return
    assert cfg.max_episode_steps >= 1


@FUZZ
@given(raw=st.binary(max_size=60))
def test_arbitrary_bytes_as_yaml_give_a_config_or_an_error_naming_the_file(tmp_path_factory, raw: bytes) -> None:
    path: Path = tmp_path_factory.mktemp("bytes") / "env.yaml"
    path.write_bytes(raw)
    try:
        make_config(path)
    except Exception as exc:  # noqa: BLE001
        assert isinstance(exc, (ValueError, TypeError)) and not isinstance(exc, UnicodeError), repr(exc)
        assert isinstance(exc, ConfigError) or "env.yaml" in str(exc), repr(exc)
