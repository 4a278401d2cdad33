"""Checks of the baseline controllers on the default car, ISO 8608 class C at 20 m/s.

Roads of seeds 2-4, none of them a road the gains were tuned on (scripts/tune_baselines.py tunes
on the tuning split of configs/benchmark/full.yaml, seeds 10000 and up).
Measured margins are quoted next to each assertion.
"""

import numpy as np
import pytest

from shockenv.agents import rollout
from shockenv.agents.controllers import make_controller  # noqa: F401
from shockenv.agents.estimators import VelocityEstimator
from shockenv.agents.inverse import force_map
from shockenv.damper.characteristic import steady_force
from shockenv.envs import MonoShockEnv
from shockenv.envs import kernel as kn

SEEDS = (2, 3, 4)


@pytest.fixture(scope="module")
def scores():
    env = MonoShockEnv()
    out = {}
    for name in ("passive_soft", "passive_nominal", "passive_firm", "skyhook", "groundhook"):
        wk, tyre = [], []
        for seed in SEEDS:
            s = rollout(env, make_controller(name), seed=0,
                        options={"road_class": "C", "speed_mps": 20.0, "road_seed": seed}).series
            wk.append(np.sqrt(np.mean(s["wk_acc_sq_mean_m2ps4"])))
            tyre.append(np.sqrt(np.mean(s["tyre_load_rel_sq_mean"])))
        out[name] = (float(np.mean(wk)), float(np.mean(tyre)))
    return out


def test_skyhook_beats_passive_nominal_on_comfort_by_10_percent(scores):
    assert scores["skyhook"][0] <= 0.9 * scores["passive_nominal"][0], scores


def test_groundhook_lowers_dynamic_tyre_load(scores):
    assert scores["groundhook"][1] < scores["passive_nominal"][1], scores


def test_firm_holds_the_road_better_and_soft_rides_better(scores):
    assert scores["passive_firm"][1] < scores["passive_soft"][1], scores
    assert scores["passive_soft"][0] < scores["passive_firm"][0], scores


def test_inverse_map_inverts_the_steady_characteristic():
    env = MonoShockEnv()
    fmap = force_map(env.config.damper, env.config)
    core = env.core
    for v in (0.05, 0.3, -0.2, -0.8):
        for s in (0.1, 0.5, 0.9):
            u = np.zeros(4)
            kn._command(np.full(core.n_act, s), core.cmd_map, u)
            f = abs(steady_force(env.config.damper, v, u, include_gas=False)[0])
            assert fmap.firmness_for(v, f) == pytest.approx(s, abs=0.03)
    # beyond reach: the nearest achievable setting
    assert fmap.firmness_for(0.1, 1e6) == 1.0
    assert fmap.firmness_for(0.1, 1.0) == 0.0


def test_velocity_estimator_tracks_a_sine_without_drift():
    dt = 0.005
    est = VelocityEstimator(dt)
    t = np.arange(0, 20, dt)
    w = 2 * np.pi * 1.5
    v_true = np.sin(w * t) + 0.0  # body velocity; a constant accelerometer offset must not drift it
    acc = np.gradient(v_true, dt) + 0.05
    vs = []
    for a in acc:
        est.update(a, 0.0, 0.0)
        vs.append(est.body_velocity)
    vs = np.array(vs)[t > 10]
    err = vs - v_true[t > 10]
    assert np.max(np.abs(err - err.mean())) < 0.12  # phase error ~ atan(0.1/1.5) ~ 4 deg
    assert abs(err.mean()) < 0.1  # the offset leaks away instead of integrating up


def _tune_script():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "scripts" / "tune_baselines.py"
    spec = importlib.util.spec_from_file_location("tune_baselines", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_tuning_script_reads_tuning_and_validation_only_and_its_fine_stage_brackets_the_optimum():
    tb = _tune_script()
    tuning, validation = tb.split_scenarios("tuning"), tb.split_scenarios("validation")
    assert {s.split for s in tuning} == {"tuning"} and {s.split for s in validation} == {"validation"}
    assert not {s.road_seed for s in tuning if s.road_seed is not None} & {
        s.road_seed for s in validation if s.road_seed is not None}
    pts = tb.fine_points({"c_nspm": [1500.0, 2500.0, 4000.0], "min_firmness": [0.0, 0.3]},
                         {"c_nspm": 2500.0, "min_firmness": 0.0})
    assert pts[0] == {"c_nspm": 2500.0, "min_firmness": 0.0}
    mids = {float(f"{np.sqrt(1500 * 2500):.3g}"), float(f"{np.sqrt(2500 * 4000):.3g}")}  # geometric midpoints
    assert {p["c_nspm"] for p in pts} == {2500.0, *mids}
    assert {p["min_firmness"] for p in pts} == {0.0, 0.15}  # 0 is the axis end: no point below it
    assert len(pts) == 4  # one axis at a time


def test_front_gain_interpolates_the_passive_front():
    tb = _tune_script()
    ev = tb.Evaluator.__new__(tb.Evaluator)  # no pool: only the front arithmetic
    ev.front = {"x": np.array([[0.0, -0.10], [0.10, -0.30]])}  # (tyre ratio - 1, a_w ratio - 1)
    assert ev.front_gain(-0.20, 0.05, "x") == pytest.approx(0.8 / 0.8 - 1.0)  # on the front: no gain
    assert ev.front_gain(-0.28, 0.05, "x") == pytest.approx(0.72 / 0.8 - 1.0)  # 10 % better than the front
    assert ev.front_gain(-0.35, 0.20, "x") == pytest.approx(0.65 / 0.7 - 1.0)  # beyond its end: the end point
