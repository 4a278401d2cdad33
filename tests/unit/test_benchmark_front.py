"""The passive front (agents/benchmark/front.py) and the bootstrap (agents/benchmark/stats.py),
on synthetic numbers: no simulation, fast."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shockenv.agents.benchmark import FrontCache, FrontSpec, PassiveValves, interpolate, mean_ci, pareto_front
from shockenv.agents.benchmark.front import Plane, family_gain, front_gains
from shockenv.agents.benchmark.stats import resample_ci

points = st.lists(st.tuples(st.floats(0, 100, allow_nan=False), st.floats(0, 100, allow_nan=False)),
                  min_size=1, max_size=40)


@settings(max_examples=200, deadline=None)
@given(points)
def test_front_is_non_dominated_complete_and_monotone(pts) -> None:
    x, y = np.array(pts).T
    f = pareto_front(x, y)
    assert f.size >= 1
    fx, fy = x[f], y[f]
    assert np.all(np.diff(fx) > 0) and np.all(np.diff(fy) < 0)  # x rises, y falls strictly
    for i in f:  # no point dominates a front point
        dominated = (x <= x[i]) & (y <= y[i]) & ((x < x[i]) | (y < y[i]))
        assert not dominated.any()
    for k in set(range(len(x))) - set(f.tolist()):  # every other point is dominated by (or equals) a front point
        assert np.any((fx <= x[k]) & (fy <= y[k]))


def test_front_by_hand_and_nan_points_left_out() -> None:
    x = [1.0, 2.0, 3.0, 2.5, 4.0, math.nan, 1.0]
    y = [5.0, 3.0, 1.0, 3.5, 0.5, 0.0, 6.0]
    assert pareto_front(x, y).tolist() == [0, 1, 2, 4]


def test_interpolation_on_the_front() -> None:
    fx, fy = np.array([50.0, 60.0, 80.0]), np.array([130.0, 110.0, 100.0])
    assert interpolate(fx, fy, at_y=120.0) == pytest.approx(55.0)
    assert interpolate(fx, fy, at_y=105.0) == pytest.approx(70.0)
    assert interpolate(fx, fy, at_x=70.0) == pytest.approx(105.0)
    assert interpolate(fx, fy, at_x=55.0) == pytest.approx(120.0)
    # outside: the end points (a conservative comparison)
    assert interpolate(fx, fy, at_y=90.0) == 80.0 and interpolate(fx, fy, at_y=200.0) == 50.0
    assert interpolate(fx, fy, at_x=10.0) == 130.0 and interpolate(fx, fy, at_x=99.0) == 100.0
    with pytest.raises(ValueError, match="exactly one"):
        interpolate(fx, fy)


def _plane(n_roads: int = 30, seed: int = 0) -> Plane:
    """Three settings on a convex trade-off, every road scaled and jittered; reference = setting 'mid'."""
    rng = np.random.default_rng(seed)
    base = {"soft": (60.0, 130.0), "mid": (100.0, 100.0), "firm": (140.0, 90.0), "bad": (150.0, 150.0)}
    roads = [f"r{k}" for k in range(n_roads)]
    scale = rng.uniform(0.5, 2.0, n_roads)
    settings_ = {p: {r: {"wk_rms_mps2": bx / 100 * scale[k] * (1 + 0.02 * rng.standard_normal()),
                         "tyre_load_rms_rel": by / 100 * scale[k] * (1 + 0.02 * rng.standard_normal()),
                         "travel_peak_m": 0.03, "bump_stop_contacts_count": 0.0}
                     for k, r in enumerate(roads)} for p, (bx, by) in base.items()}
    ref = {r: {"wk_rms_mps2": scale[k], "tyre_load_rms_rel": scale[k]} for k, r in enumerate(roads)}
    return Plane.build(settings_, ref, roads), ref, scale


def test_gains_are_paired_means_and_their_intervals_cover() -> None:
    plane, ref, scale = _plane()
    n = len(plane.scenarios)
    # a controller at (70 %, 110 %): the front's a_w at 110 % tyre load is 100 (the 'mid' point) -> gain ~30
    xs = np.full(n, 70.0) + np.random.default_rng(1).normal(0, 3, n)
    ys = np.full(n, 110.0) + np.random.default_rng(2).normal(0, 3, n)
    out = front_gains(plane, {"c": (xs, ys, np.full(n, 0.036), np.zeros(n))}, n_resamples=400)["c"]
    a = out["aw_gain_pts"]
    f, fx, fy = plane.front()
    assert a["mean"] == pytest.approx(interpolate(fx, fy, at_y=ys.mean()) - xs.mean())
    assert a["mean"] == pytest.approx(np.mean(a["per_scenario_pts"]))
    assert a["ci_lo"] < a["mean"] < a["ci_hi"] and a["excludes_zero"]
    assert set(a["compared"]["settings"]) <= {"soft", "mid", "firm"}
    # 20 % more peak travel than the compared point: flagged
    assert a["travel_vs_compared_pct"]["mean"] == pytest.approx(20.0, abs=1.0) and a["flag"]
    t = out["tyre_gain_pts"]
    assert t["mean"] == pytest.approx(interpolate(fx, fy, at_x=xs.mean()) - ys.mean())


def test_paired_gain_differences_are_antisymmetric_and_see_a_shared_road_effect() -> None:
    """Two controllers whose per-road a_w differ by a constant 2 pts (a road effect both share):
    the paired difference is 2 with a narrow interval, even though each gain alone is uncertain."""
    plane, _, _ = _plane(seed=5)
    n = len(plane.scenarios)
    rng = np.random.default_rng(4)
    road = rng.normal(0, 6, n)  # a large per-road effect shared by both
    ys = np.full(n, 110.0)
    a = (np.full(n, 70.0) + road, ys, np.full(n, 0.03), np.zeros(n))
    b = (np.full(n, 72.0) + road, ys, np.full(n, 0.03), np.zeros(n))
    out = front_gains(plane, {"a": a, "b": b}, n_resamples=400)
    d, back = out["a"]["aw_gain_minus"]["b"], out["b"]["aw_gain_minus"]["a"]
    assert d["mean"] == pytest.approx(out["a"]["aw_gain_pts"]["mean"] - out["b"]["aw_gain_pts"]["mean"])
    assert d["mean"] == pytest.approx(2.0) and back["mean"] == pytest.approx(-2.0)
    assert d["ci_lo"] == pytest.approx(-back["ci_hi"]) and d["excludes_zero"]
    width_alone = out["a"]["aw_gain_pts"]["ci_hi"] - out["a"]["aw_gain_pts"]["ci_lo"]
    assert d["ci_hi"] - d["ci_lo"] < 0.1 * width_alone


def test_a_family_is_the_mean_of_its_members_gains_on_the_same_resamples() -> None:
    """Two training seeds at different tyre loads (105 % and 120 %) and a law between them, all
    sharing a large per-road effect: the family's gain is the mean of the seeds' gains, a family
    of one seed is that seed (interval and all), and the family minus the law is the mean of the
    seeds' paired differences with an interval as narrow as theirs."""
    plane, _, _ = _plane(seed=7)
    n = len(plane.scenarios)
    road = np.random.default_rng(8).normal(0, 6, n)
    travel, bump = np.full(n, 0.03), np.zeros(n)
    ctrl = {"s0": (np.full(n, 70.0) + road, np.full(n, 105.0), travel, bump),
            "s1": (np.full(n, 62.0) + road, np.full(n, 120.0), travel, bump),
            "law": (np.full(n, 69.0) + road, np.full(n, 112.0), travel, bump)}
    each = front_gains(plane, ctrl, n_resamples=400)
    fam = family_gain(plane, ctrl, ["s0", "s1"], n_resamples=400)
    mean = lambda key: 0.5 * (each["s0"][key]["mean"] + each["s1"][key]["mean"])  # noqa: E731
    assert fam["aw_gain_pts"]["mean"] == pytest.approx(mean("aw_gain_pts"))
    d = fam["aw_gain_minus"]["law"]
    assert d["mean"] == pytest.approx(0.5 * (each["s0"]["aw_gain_minus"]["law"]["mean"]
                                             + each["s1"]["aw_gain_minus"]["law"]["mean"]))
    assert d["excludes_zero"] and d["ci_lo"] > 0
    widths = [each[s]["aw_gain_minus"]["law"]["ci_hi"] - each[s]["aw_gain_minus"]["law"]["ci_lo"] for s in ("s0", "s1")]
    assert d["ci_hi"] - d["ci_lo"] <= max(widths) + 1e-9
    assert list(fam["aw_gain_minus"]) == ["law"] and fam["tyre_pct"] == pytest.approx({"s0": 105.0, "s1": 120.0})
    one = family_gain(plane, ctrl, ["s0"], n_resamples=400)
    for key in ("mean", "ci_lo", "ci_hi"):
        assert one["aw_gain_pts"][key] == pytest.approx(each["s0"]["aw_gain_pts"][key])
        assert one["aw_gain_minus"]["law"][key] == pytest.approx(each["s0"]["aw_gain_minus"]["law"][key])
    with pytest.raises(ValueError, match="members"):
        family_gain(plane, ctrl, ["s0", "s9"])


def test_a_seed_family_read_from_a_result_uses_the_result_s_bootstrap() -> None:
    """``shockenv evaluate``'s seeds.json is computed from a finished benchmark result: with the
    seed and resample count the result records (300 here, not the default), a family of one run
    reproduces that run's own gain and interval."""
    import types

    from shockenv.agents.benchmark.lineup import REFERENCE
    from shockenv.agents.evaluate import seed_front_gains

    rng = np.random.default_rng(5)
    roads = [f"r{k}" for k in range(30)]
    scale = rng.uniform(0.5, 2.0, len(roads))
    base = {"soft": (60.0, 130.0), "mid": (100.0, 100.0), "firm": (140.0, 90.0)}
    keys = lambda x, y: {"wk_rms_mps2": x, "tyre_load_rms_rel": y,  # noqa: E731
                         "travel_peak_m": 0.03, "bump_stop_contacts_count": 0.0}
    front = {p: {r: keys(bx / 100 * scale[k] * (1 + 0.02 * rng.standard_normal()),
                         by / 100 * scale[k] * (1 + 0.02 * rng.standard_normal())) for k, r in enumerate(roads)}
             for p, (bx, by) in base.items()}
    metrics = {REFERENCE: {r: keys(scale[k], scale[k]) for k, r in enumerate(roads)},
               "run": {r: keys(0.7 * scale[k] * (1 + 0.05 * rng.standard_normal()), 1.1 * scale[k])
                       for k, r in enumerate(roads)}}
    plane = Plane.build({**front, REFERENCE: metrics[REFERENCE]}, metrics[REFERENCE], roads)
    own = front_gains(plane, {"run": plane.normalise(metrics["run"], metrics[REFERENCE])}, n_resamples=300)
    result = types.SimpleNamespace(metrics=metrics, front_metrics=front, front={"test": {"scenarios": roads}},
                                   front_gains={"test": own}, controllers=(REFERENCE, "run"),
                                   bootstrap={"seed": 12, "n_resamples": 300}, law_fronts={})
    fg = seed_front_gains(result, ["run"], "test")["aw_gain_pts"]
    for k in ("mean", "ci_lo", "ci_hi"):
        assert fg[k] == pytest.approx(own["run"]["aw_gain_pts"][k], rel=1e-12), k
    # the default resamples give another interval: the recorded ones are what pairs them
    other = front_gains(plane, {"run": plane.normalise(metrics["run"], metrics[REFERENCE])})["run"]["aw_gain_pts"]
    assert (other["ci_lo"], other["ci_hi"]) != pytest.approx((fg["ci_lo"], fg["ci_hi"]), rel=1e-6)


def test_a_point_on_the_front_gains_nothing() -> None:
    plane, _, _ = _plane(seed=3)
    i = plane.names.index("mid")
    out = front_gains(plane, {"mid": (plane.x[i], plane.y[i], plane.travel[i], plane.bump[i])}, n_resamples=200)
    assert out["mid"]["aw_gain_pts"]["mean"] == pytest.approx(0.0, abs=1e-9)
    assert out["mid"]["tyre_gain_pts"]["mean"] == pytest.approx(0.0, abs=1e-9)
    assert not out["mid"]["aw_gain_pts"]["flag"]


def test_bootstrap_interval_covers_a_known_mean() -> None:
    """Over many synthetic data sets with a known mean, the 95 % interval holds it ~95 % of the time
    (a wrong interval, e.g. the standard deviation instead of the standard error, fails this)."""
    rng = np.random.default_rng(7)
    hits = hits_resample = 0
    trials = 150
    for k in range(trials):
        x = rng.lognormal(0.0, 0.5, 25) - math.exp(0.125)  # skewed, mean 0
        e = mean_ci(x, seed=k, n_resamples=999)
        hits += e.lo <= 0.0 <= e.hi
        r = resample_ci(lambda idx: x[idx].mean(), x.size, seed=k, n_resamples=999)
        hits_resample += r.lo <= 0.0 <= r.hi
        assert e.lo < e.hi
    assert 0.86 <= hits / trials <= 0.995
    assert 0.84 <= hits_resample / trials <= 0.995
    # seeded: the same data give the same interval; too little data gives none
    x = rng.normal(size=10)
    assert mean_ci(x, seed=1) == mean_ci(x, seed=1)
    assert math.isnan(mean_ci([1.0]).lo) and mean_ci([2.0, 2.0]).lo == 2.0
    assert mean_ci([1.0, math.nan, 3.0]).n == 2


def test_front_settings_cover_the_brief() -> None:
    s = FrontSpec().settings("both")
    firm = [k for k in s if k.startswith("firmness_")]
    grid = [k for k in s if k.startswith("valves_")]
    assert len(firm) == 11 and len(grid) == 25 - 3  # the diagonal points 0, 0.5, 1 are in the sweep
    assert {d["blow_off"] for _, d in (s[k] for k in grid)} == {0.0, 0.25, 0.5, 0.75, 1.0}
    assert len(FrontSpec().settings("preload")) == 11  # one valve: the sweep only
    with pytest.raises(ValueError, match="firmness_points"):
        FrontSpec(firmness_points=1)


def test_passive_valves_set_the_two_valves_apart() -> None:
    from shockenv.envs import MonoShockEnv

    env = MonoShockEnv(fidelity="reduced", action_channels="separate", episode_duration_s=0.1)
    c = PassiveValves(blow_off=0.25, bleed=1.0)
    c.reset(env, 0.005)
    labels = env.config.action.labels
    assert [float(v) for v in c.act(None, None)] == [-0.5 if lab.startswith("blow_off") else 1.0 for lab in labels]
    with pytest.raises(ValueError, match="blow_off = 1.5"):
        PassiveValves(blow_off=1.5)
    with pytest.raises(ValueError, match="action mode 'both'"):
        PassiveValves().reset(MonoShockEnv(fidelity="reduced", action_mode="preload", episode_duration_s=0.1), 0.005)


def test_cache_round_trip_and_never_inside_the_package(tmp_path) -> None:
    from pathlib import Path

    import shockenv
    from shockenv.scenario import Scenario

    cfg = {"fidelity": "reduced", "damper": {"x": 1}, "observation": {"mode": "full"}}
    sc = Scenario(name="r", split="test", road_class="C", road_seed=3, speed_mps=20.0, duration_s=2.0)
    cache = FrontCache(cfg, tmp_path)
    assert cache.get(sc, "firmness_0.50") is None
    m = {"wk_rms_mps2": 1.0, "tyre_load_rms_rel": 0.1, "travel_peak_m": 0.02, "bump_stop_contacts_count": 0.0,
         "vdv_mps175": 2.0, "tyre_load_peak_rel": math.nan}
    cache.put(sc, "firmness_0.50", m)
    cache.save()
    again = FrontCache({**cfg, "observation": {"mode": "sensors"}}, tmp_path)  # what the agent sees: same physics
    hit = again.get(Scenario(name="other", split="tuning", road_class="C", road_seed=3, speed_mps=20.0,
                             duration_s=2.0), "firmness_0.50")
    assert hit["wk_rms_mps2"] == 1.0 and math.isnan(hit["tyre_load_peak_rel"])
    assert FrontCache({**cfg, "fidelity": "full"}, tmp_path).get(sc, "firmness_0.50") is None  # other physics
    with pytest.raises(ValueError, match="inside the installed package"):
        FrontCache(cfg, Path(shockenv.__file__).parent / "cache")
