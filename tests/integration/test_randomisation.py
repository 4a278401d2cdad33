"""Domain randomisation and pinned cars (EnvConfig.randomisation, Scenario.car, shockenv.envs.cars).

A car drawn at reset, or pinned by a scenario, must be exactly the env configured with that car:
the trajectories are compared bit for bit with an env built from hand-made ``VehicleParams`` and
``DamperParams`` (and, for absolute valve ranges, the worn valve's scaled ranges).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import shockenv  # noqa: F401  (registers MonoShock-v0)
from shockenv.config import ConfigError
from shockenv.envs import EnvConfig, MonoShockEnv, RandomisationConfig, make_config
from shockenv.envs.cars import CAR_KEYS, car_config
from shockenv.resources import config_file
from shockenv.scenario import CAR_BOUNDS, CarVariant, Scenario

ENV_ID = "MonoShock-v0"
ROAD = {"road_class": "C", "road_seed": 7, "speed_mps": 20.0}
#: the training ranges of configs/env/monoshock_randomised.yaml
RANGES = {"sprung_mass": (0.7, 1.3), "tyre_stiffness": (0.85, 1.15), "gas_charge": (0.6, 1.1),
          "valve_wear": (0.75, 1.25), "entrained_air_fraction": (0.0, 0.05)}
PRODUCTION = "production_suv_front"  # asymmetric valves: relative action ranges


def bitwise(a, b, where: str = "") -> None:
    """Same keys and bitwise-identical values (dicts, tuples, arrays, scalars)."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            bitwise(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            bitwise(x, y, f"{where}[{i}]")
    else:
        x, y = np.asarray(a), np.asarray(b)
        assert x.dtype == y.dtype and x.shape == y.shape, where
        if x.dtype == object:
            assert x.tolist() == y.tolist(), where
        else:
            assert x.tobytes() == y.tobytes(), f"{where}: {x!r} != {y!r}"


def run(env, n: int, seed: int, options: dict | None, action_seed: int = 3) -> list:
    """(obs, info) at reset, then (obs, reward, terminated, truncated, info) of ``n`` random steps."""
    out = [env.reset(seed=seed, options=options)]
    actions = np.random.default_rng(action_seed).uniform(-1, 1, (n, *env.action_space.shape)).astype(np.float32)
    for a in actions:
        out.append(env.step(a))
    return out


def direct_env(base: EnvConfig, info: dict, **kwargs) -> MonoShockEnv:
    """The env configured directly with the car ``info`` reports: sprung mass, tyre stiffness, gas
    charge and air as given, each valve's blow-off pressure times the wear factor and its bleed
    slots divided by it, and (absolute valve ranges) the command ranges scaled alike."""
    v, d, a = base.vehicle, base.damper, base.action
    w = info["car_valve_wear"]
    vehicle = replace(v, sprung_mass_kg=info["car_sprung_mass_kg"], tyre_stiffness_npm=info["car_tyre_stiffness_npm"])
    valves = {name: replace(getattr(d, name), blow_off_pressure_pa=getattr(d, name).blow_off_pressure_pa * w,
                            bleed_slot_area_m2=getattr(d, name).bleed_slot_area_m2 / w)
              for name in ("rebound_valve", "compression_valve")}
    damper = replace(d, gas=replace(d.gas, pressure_pa=info["car_gas_pressure_pa"]),
                     fluid=replace(d.fluid, entrained_air_fraction=info["car_entrained_air_fraction"]), **valves)
    action = a
    if base.resolved_action_ranges == "absolute":
        action = replace(a, blow_off_range_pa=(a.blow_off_range_pa[0] * w, a.blow_off_range_pa[1] * w),
                         bleed_area_range_m2=(a.bleed_area_range_m2[0] / w, a.bleed_area_range_m2[1] / w))
    cfg = replace(base, vehicle=vehicle, damper=damper, action=action, randomisation=RandomisationConfig())
    assert not cfg.randomisation.enabled
    return MonoShockEnv(cfg, **kwargs)


def randomised(damper: str | None = None, **kwargs) -> MonoShockEnv:
    base = {} if damper is None else {"damper": damper}
    return MonoShockEnv(randomisation=RANGES, **base, **kwargs)


def drop_car_keys(step) -> tuple:
    """A step's outputs without the info's car_* entries (a directly configured car reports itself
    as the configured car: valve wear 1)."""
    *rest, info = step
    return (*rest, {k: v for k, v in info.items() if k not in CAR_KEYS})


_P_INFO = {"p_rod": "p_rod_pa", "p_head": "p_head_pa", "p_gas": "p_gas_pa"}


def assert_same_car(drawn: list, direct: list, env: MonoShockEnv) -> None:
    """``drawn`` (a drawn or pinned car) and ``direct`` (that car configured directly) agree bit for
    bit, except the observation's pressure rows: those are offset by the *configured* gas charge in
    ``drawn`` (a fixed sensor calibration) and by the car's own in ``direct``; they must equal the
    reported pressures minus the configured charge."""
    names = [name for name, _, _ in env.core.obs_labels]
    rows = [i for i, name in enumerate(names) if name in _P_INFO]
    keep = [i for i in range(len(names)) if i not in rows]
    p0 = env.config.damper.gas.pressure_pa
    for t, (a, b) in enumerate(zip(drawn, direct)):
        bitwise(drop_car_keys(a)[1:], drop_car_keys(b)[1:], f"step {t}")
        bitwise(a[0][keep], b[0][keep], f"step {t} obs")
        info = a[-1]
        for i in rows:
            assert a[0][i] == np.float32((info[_P_INFO[names[i]]] - p0) * (1.0 / 1e6)), (t, names[i])
    assert len(drawn) == len(direct)


# --- off: MonoShock-v0 unchanged -----------------------------------------------------------------
def test_off_by_default_and_the_default_yaml_says_so():
    assert not EnvConfig().randomisation.enabled
    assert make_config(config_file("env", "monoshock_default")) == EnvConfig()
    cfg = make_config(config_file("env", "monoshock_randomised"))
    assert cfg.randomisation.enabled and cfg.vehicle == EnvConfig().vehicle


def test_off_draws_nothing_and_the_nominal_car_path_is_bit_for_bit_the_configured_car():
    """With randomisation off the reset takes no number from the generator beyond the road's and
    the noise's (the env's generator ends where a bare road and noise draw end), and building the
    configured car through the car path (CarVariant() pinned) changes no bit of the trajectory."""
    noisy = ["observation.mode=sensors", "observation.accel_noise_std_mps2=0.1"]
    env = MonoShockEnv(overrides=noisy)
    env.reset(seed=5)
    core = env.core
    from gymnasium.utils import seeding

    rng, _ = seeding.np_random(5)  # the env's np_random after reset(seed=5), before any draw
    core.scenario_source.sample(rng, None)
    core.observation_model.draw_noise(0, rng)
    assert rng.bit_generator.state == env.np_random.bit_generator.state
    plain = run(MonoShockEnv(overrides=noisy), 40, 5, None)
    pinned = run(MonoShockEnv(overrides=noisy), 40, 5, {"car": CarVariant()})
    bitwise(plain, pinned)


def test_switching_randomisation_on_keeps_each_seeds_road():
    """The car is drawn after the road and the noise: the same seed drives the same road."""
    off, on = MonoShockEnv(), randomised()
    for seed in (0, 1, 2):
        a, b = run(off, 5, seed, None), run(on, 5, seed, None)
        assert [s[-1]["road_height_m"] for s in a[1:]] == [s[-1]["road_height_m"] for s in b[1:]]
        assert a[0][1]["speed_mps"] == b[0][1]["speed_mps"]


# --- draws -----------------------------------------------------------------------------------------
def test_draws_are_reproducible_by_seed_inside_the_ranges_and_vary():
    env = randomised()
    cfg = env.config
    base = {"car_sprung_mass_kg": cfg.vehicle.sprung_mass_kg, "car_tyre_stiffness_npm": cfg.vehicle.tyre_stiffness_npm,
            "car_gas_pressure_pa": cfg.damper.gas.pressure_pa, "car_valve_wear": 1.0, "car_entrained_air_fraction": 1.0}
    field = {"car_sprung_mass_kg": "sprung_mass", "car_tyre_stiffness_npm": "tyre_stiffness",
             "car_gas_pressure_pa": "gas_charge", "car_valve_wear": "valve_wear",
             "car_entrained_air_fraction": "entrained_air_fraction"}
    cars = []
    for seed in range(40):
        _, info = env.reset(seed=seed)
        _, again = env.reset(seed=seed)
        car = {k: info[k] for k in CAR_KEYS}
        assert car == {k: again[k] for k in CAR_KEYS}, seed
        for key, name in field.items():
            lo, hi = RANGES[name]
            factor = info[key] / base[key]
            assert lo * (1 - 1e-12) <= factor <= hi * (1 + 1e-12), (seed, key, factor)
        assert info["car_static_tyre_force_n"] == pytest.approx(
            (info["car_sprung_mass_kg"] + cfg.vehicle.unsprung_mass_kg) * cfg.vehicle.gravity_mps2, rel=1e-12)
        cars.append(car)
    for key in field:  # every quantity is drawn, and spreads over its range
        values = np.array([c[key] for c in cars]) / base[key]
        lo, hi = RANGES[field[key]]
        assert values.min() < lo + 0.25 * (hi - lo) and values.max() > hi - 0.25 * (hi - lo), key
    # an unset range is not drawn: the configured value
    only_mass = MonoShockEnv(randomisation={"sprung_mass": (0.7, 1.3)})
    _, info = only_mass.reset(seed=3)
    assert info["car_valve_wear"] == 1.0 and info["car_gas_pressure_pa"] == cfg.damper.gas.pressure_pa
    assert info["car_sprung_mass_kg"] != cfg.vehicle.sprung_mass_kg


def test_valve_wear_is_log_uniform():
    """log w is uniform: over many draws its mean sits at the middle of log(range)."""
    rng = np.random.default_rng(0)
    from shockenv.envs.cars import draw_variant

    r = RandomisationConfig(valve_wear=(0.5, 2.0))
    logs = np.log([draw_variant(r, rng).valve_wear for _ in range(4000)])
    assert abs(logs.mean()) < 0.02 and abs(np.median(logs)) < 0.04  # uniform on [-ln 2, ln 2]
    assert logs.std() == pytest.approx(2 * math.log(2.0) / math.sqrt(12.0), rel=0.05)


# --- a drawn car is the env configured with that car -------------------------------------------------
@pytest.mark.parametrize("damper", [None, PRODUCTION], ids=["thesis-absolute", "production-relative"])
@pytest.mark.parametrize("seed", [1, 4])
def test_a_drawn_car_follows_the_directly_configured_env_exactly(damper, seed):
    env = randomised(damper)
    first = run(env, 60, seed, ROAD)
    info = first[0][1]
    assert info["car_valve_wear"] != 1.0 and info["car_sprung_mass_kg"] != env.config.vehicle.sprung_mass_kg
    ref = run(direct_env(env.config, info), 60, seed, ROAD)
    assert_same_car(first, ref, env)
    # the worn valve is what the valves are sent: the damper's own command at reset, scaled
    w = info["car_valve_wear"]
    nominal = MonoShockEnv(damper=damper) if damper else MonoShockEnv()
    _, info0 = nominal.reset(seed=seed, options=ROAD)
    assert info["valve_command_blow_off_rebound_pa"] == pytest.approx(info0["valve_command_blow_off_rebound_pa"] * w,
                                                                      rel=1e-12)
    assert info["valve_command_bleed_area_compression_m2"] == pytest.approx(
        info0["valve_command_bleed_area_compression_m2"] / w, rel=1e-12)
    np.testing.assert_allclose(info["valve_position"], info0["valve_position"], rtol=1e-12)  # same actuator position


def test_the_passive_reward_reference_is_that_of_the_drawn_car():
    over = ["reward.normalise_by=passive", "reward.relative_to_passive=true"]
    env = MonoShockEnv(randomisation=RANGES, overrides=over)
    first = run(env, 30, 2, ROAD)
    ref = run(direct_env(env.config, first[0][1]), 30, 2, ROAD)
    assert_same_car(first, ref, env)


def test_vector_env_cars_differ_per_index_and_each_is_its_directly_configured_env():
    n, steps = 3, 25
    venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", randomisation=RANGES)
    cfg = make_config(randomisation=RANGES)
    obs, info = venv.reset(seed=11, options=ROAD)
    masses = info["car_sprung_mass_kg"]
    assert len(set(masses.tolist())) == n and len(set(info["car_valve_wear"].tolist())) == n
    actions = np.random.default_rng(8).uniform(-1, 1, (steps, n, 2)).astype(np.float32)
    outs = [venv.step(a) for a in actions]
    for k in range(n):
        car = {key: float(info[key][k]) for key in CAR_KEYS}
        single = direct_env(cfg, car)
        single.reset(options=ROAD)
        stroke = [name for name, _, _ in single.core.obs_labels].index("stroke")
        for t, a in enumerate(actions):
            o, r, _, _, inf = single.step(a[k])
            vo, vr, _, _, vinf = outs[t]
            assert o[stroke] == vo[k, stroke] and r == vr[k], (k, t)
            for key in ("tyre_force_n", "p_gas_pa", "p_rod_pa", "acc_sprung_mps2", "valve_command_bleed_area_rebound_m2"):
                assert inf[key] == vinf[key][k], (k, t, key)
        assert vinf["car_sprung_mass_kg"][k] == car["car_sprung_mass_kg"]  # the car stays for the episode
    venv.close()


# --- pinned cars --------------------------------------------------------------------------------------
def test_a_scenario_pins_its_car_whatever_the_randomisation():
    car = CarVariant(sprung_mass=1.25, tyre_stiffness=0.9, gas_charge=0.8, valve_wear=0.85,
                     entrained_air_fraction=0.02)
    sc = Scenario(name="pinned", speed_mps=20.0, road_class="C", road_seed=7, car=car)
    assert sc.options["car"] is car and Scenario(**{**sc.to_mapping(), "car": CarVariant(**sc.to_mapping()["car"])}) == sc
    runs = []
    for env in (MonoShockEnv(), randomised()):
        out = run(env, 30, 0, {"scenario": sc})
        info = out[0][1]
        v, d = env.config.vehicle, env.config.damper
        assert info["car_sprung_mass_kg"] == v.sprung_mass_kg * 1.25
        assert info["car_tyre_stiffness_npm"] == v.tyre_stiffness_npm * 0.9
        assert info["car_gas_pressure_pa"] == d.gas.pressure_pa * 0.8 == info["p_gas_pa"]
        assert info["car_valve_wear"] == 0.85 and info["car_entrained_air_fraction"] == 0.02
        runs.append(out)
        # the same pinned car by the road options and 'car'
        bitwise(out, run(env, 30, 0, {**ROAD, "car": car.to_mapping()}))
    bitwise(runs[0], runs[1])  # a pin draws nothing, randomisation or not
    assert_same_car(runs[0], run(direct_env(EnvConfig(), runs[0][0][1]), 30, 0, ROAD), MonoShockEnv())


def test_after_a_pinned_car_the_next_reset_drives_the_configured_car_again():
    env = MonoShockEnv()
    run(env, 10, 0, {**ROAD, "car": {"sprung_mass": 1.3, "valve_wear": 0.8}})
    bitwise(run(env, 20, 1, ROAD), run(MonoShockEnv(), 20, 1, ROAD))


def test_the_heldout_suite_pins_cars_outside_the_training_ranges():
    from shockenv.agents.benchmark import load_suite
    import importlib.util
    from pathlib import Path

    spec = importlib.util.spec_from_file_location("_ms", Path(__file__).resolve().parents[2] / "scripts" / "make_suites.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    suite = load_suite("heldout_cars")
    assert suite.splits == ("tuning", "validation", "test")
    train = make_config(config_file("env", "monoshock_randomised")).randomisation
    assert {k: getattr(train, k) for k in mod.TRAINING_RANGES} == mod.TRAINING_RANGES
    test_cars = {s.car for s in suite.scenarios if s.split == "test"}
    seen = {s.car for s in suite.scenarios if s.split != "test"}
    assert len(test_cars) >= 5 and not test_cars & seen  # held out from tuning and validation
    nominal = CarVariant()
    for car in test_cars:  # each has a factor at or beyond a training range's edge
        changed = [k for k in mod.TRAINING_RANGES if getattr(car, k) != getattr(nominal, k)]
        assert any(not (mod.TRAINING_RANGES[k][0] < getattr(car, k) < mod.TRAINING_RANGES[k][1]) for k in changed), car
    full = load_suite("full")
    for s in suite.scenarios:  # the roads are full's, same split and seed: paired with the configured car
        twin = [f for f in full.scenarios if f.road_seed == s.road_seed]
        assert len(twin) == 1 and twin[0].split == s.split and twin[0].road_class == s.road_class
        assert twin[0].speed_mps == s.speed_mps and s.car is not None
        car_config(EnvConfig(), s.car)  # a valid car of the default env
    roads = load_suite("heldout_roads")  # the same roads with the configured car, full's own scenarios
    assert [(s.split, s.road_seed) for s in roads.scenarios] == [(s.split, s.road_seed) for s in suite.scenarios]
    assert all(s.car is None and full[s.name] == s for s in roads.scenarios)


# --- bad input -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("ranges, match", [
    ({"sprung_mass": (0.1, 1.3)}, r"RandomisationConfig\.sprung_mass = \(0\.1, 1\.3\)"),
    ({"tyre_stiffness": (1.2, 0.8)}, r"RandomisationConfig\.tyre_stiffness = \(1\.2, 0\.8\)"),
    ({"gas_charge": (0.5, math.inf)}, r"randomisation\.gas_charge\[1\]: expected a finite float, got inf"),
    ({"entrained_air_fraction": (0.0, 0.3)}, r"RandomisationConfig\.entrained_air_fraction = \(0\.0, 0\.3\)"),
    ({"valve_wear": (1.0, 4.0)}, r"randomisation\.valve_wear = \(1\.0, 4\.0\): the end 4\.0 makes an invalid car"
                                 r".*bleed_hydraulic_diameter_m"),
])
def test_invalid_ranges_raise_naming_the_key_and_value(ranges, match):
    with pytest.raises(ValueError, match=match):
        make_config(randomisation=ranges)


def test_invalid_ranges_built_in_code_name_the_field():
    with pytest.raises(ValueError, match=r"RandomisationConfig\.gas_charge = \(0\.5, inf\): must be None or"):
        RandomisationConfig(gas_charge=(0.5, math.inf))
    with pytest.raises(ValueError, match=r"RandomisationConfig\.valve_wear = 0\.9: must be None or \(low, high\)"):
        RandomisationConfig(valve_wear=0.9)


def test_invalid_ranges_from_yaml_and_overrides_name_the_key(tmp_path):
    with pytest.raises(ConfigError, match=r"randomisation\.valve_wer.*did you mean.*valve_wear"):
        make_config(randomisation={"valve_wer": (0.9, 1.1)})
    with pytest.raises(ConfigError, match=r"gas_charge"):
        make_config(overrides=["randomisation.gas_charge=[0.01, 1.0]"])
    path = tmp_path / "env.yaml"
    path.write_text("randomisation:\n  sprung_mass: [0.7, 1.3, 1.5]\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"randomisation\.sprung_mass"):
        make_config(path)
    assert make_config(overrides=["randomisation.sprung_mass=[0.7, 1.3]"]).randomisation.sprung_mass == (0.7, 1.3)


def test_invalid_pinned_cars_raise_before_the_reset_changes_anything():
    with pytest.raises(ValueError, match=r"CarVariant\.gas_charge = 0\.0"):
        CarVariant(gas_charge=0.0)
    with pytest.raises(ValueError, match=r"scenario 'x': car = "):
        Scenario(name="x", speed_mps=20.0, road_class="C", road_seed=1, car={"sprung_mass": 1.2})
    env = MonoShockEnv()
    before = run(env, 5, 0, ROAD)
    with pytest.raises(ValueError, match=r"options\['car'\] = CarVariant\(.*valve_wear=4\.0.*bleed_hydraulic_diameter_m"):
        env.reset(seed=0, options={**ROAD, "car": {"valve_wear": 4.0}})
    with pytest.raises(ValueError, match=r"options\['car'\].*unknown key.*sprung_mas\b"):
        env.reset(seed=0, options={**ROAD, "car": {"sprung_mas": 1.2}})
    with pytest.raises(TypeError, match=r"options\['car'\] must be"):
        env.reset(seed=0, options={**ROAD, "car": 1.2})
    sc = Scenario(speed_mps=20.0, road_class="C", road_seed=7)
    with pytest.raises(ValueError, match=r"\['car'\]: not allowed besides 'scenario'"):
        env.reset(seed=0, options={"scenario": sc, "car": CarVariant()})
    bitwise(before, run(env, 5, 0, ROAD))


# --- checkers and a space of cars --------------------------------------------------------------------
def test_gymnasium_and_sb3_checkers_pass_with_randomisation_on():
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*Box observation space m.*infinity")
        check_env(randomised(), skip_render_check=True)
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(gym.make(ENV_ID, randomisation=RANGES))


_ENV = None


def _shared_env() -> MonoShockEnv:
    global _ENV
    if _ENV is None:
        _ENV = MonoShockEnv()
    return _ENV


def _factor(name: str):
    lo, hi = CAR_BOUNDS[name]
    if name == "valve_wear":  # the thesis bleed slots' hydraulic diameter bounds w at ~3.2
        hi = 3.0
    return st.floats(lo, hi, allow_nan=False)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.fixed_dictionaries({name: _factor(name) for name in CAR_BOUNDS}), st.integers(0, 3))
def test_any_car_inside_the_bounds_is_valid_and_runs(factors, seed):
    """Every car with factors inside the bounds (valve wear below the bleed slots' limit) builds
    and steps: finite observations and rewards, the reported car, no physics failure."""
    car = CarVariant(**factors)
    env = _shared_env()
    cfg = car_config(env.config, car)
    obs, info = env.reset(seed=seed, options={**ROAD, "car": car})
    assert info["car_sprung_mass_kg"] == cfg.vehicle.sprung_mass_kg
    assert info["car_static_tyre_force_n"] == cfg.vehicle.static_tyre_force_n
    for a in np.random.default_rng(seed).uniform(-1, 1, (8, 2)).astype(np.float32):
        obs, r, _, _, info = env.step(a)
        assert np.isfinite(obs).all() and math.isfinite(r)
    assert info["car_valve_wear"] == car.valve_wear


# --- the benchmark on pinned cars ----------------------------------------------------------------------
def test_the_benchmark_runs_each_scenario_and_its_passive_front_on_the_scenarios_car(tmp_path):
    """Two scenarios on one road, the configured car and a held-out one: every job (the lineup and
    the front's passive settings) drives the scenario's car, and its metrics are those of a rollout
    on the env configured with that car directly, normalised by that car's static tyre load."""
    from shockenv.agents.base import rollout
    from shockenv.agents.benchmark import FrontSpec, Suite, episode_metrics, run_benchmark
    from shockenv.agents.controllers import Passive

    car = CarVariant(sprung_mass=1.3, valve_wear=0.8, gas_charge=0.7)
    road = dict(split="test", road_class="D", road_seed=5, speed_mps=20.0, duration_s=1.0)
    suite = Suite(name="pinned", scenarios=(Scenario(name="configured", **road), Scenario(name="held_out", car=car, **road)))
    env_kwargs = {"fidelity": "reduced"}
    result = run_benchmark(["passive_nominal"], suite, env_kwargs=env_kwargs, workers=1, progress=False, use_cache=False,
                           front=FrontSpec(firmness_points=2, grid_points=0), n_resamples=50)
    base = make_config(**env_kwargs)
    direct_cfg = car_config(base, car)
    for setting, ctrl in (("firmness_0.00", Passive(name="s", firmness=0.0)), ("firmness_1.00", Passive(name="f", firmness=1.0))):
        got = result.front_metrics[setting]
        assert got["configured"]["wk_rms_mps2"] != got["held_out"]["wk_rms_mps2"]
        env = MonoShockEnv(direct_cfg)
        sc = suite["held_out"]
        ep = rollout(env, ctrl, seed=sc.seed, options={k: v for k, v in sc.options.items() if k != "car"},
                     max_steps=sc.n_steps(base.control_rate_hz))
        want = episode_metrics(ep, direct_cfg.vehicle.static_tyre_force_n)
        for key in ("wk_rms_mps2", "tyre_load_rms_rel", "tyre_load_peak_rel"):
            assert got["held_out"][key] == want[key], (setting, key)
    nominal = result.metrics["passive_nominal"]["held_out"]
    env = MonoShockEnv(direct_cfg)
    ep = rollout(env, Passive(), seed=0, options=dict(road_class="D", road_seed=5, speed_mps=20.0), max_steps=200)
    assert nominal["tyre_load_rms_rel"] == episode_metrics(ep, direct_cfg.vehicle.static_tyre_force_n)["tyre_load_rms_rel"]


def test_the_vector_env_draws_a_new_car_at_each_autoreset():
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", randomisation=RANGES,
                        episode_duration_s=4 / 200.0)
    _, info = venv.reset(seed=1)
    masses = [info["car_sprung_mass_kg"].copy()]
    for _ in range(15):  # three episodes of 4 steps, each followed by its autoreset step (next-step mode)
        *_, truncated, info = venv.step(np.zeros((2, 2), np.float32))
        masses.append(info["car_sprung_mass_kg"].copy())
    per_car = np.array(masses).T
    for row in per_car:
        assert np.flatnonzero(np.diff(row)).tolist() == [4, 9, 14], row  # a new car per episode, kept within it
    venv.close()
