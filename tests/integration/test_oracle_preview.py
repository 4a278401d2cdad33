"""The preview bound (agents/oracle.py ``OraclePreview``): the exact discrete cost, the preview
law's optimality on the linear car, and the row on the env. Cheap: linear algebra and 2 s episodes."""

import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import given, settings, strategies as st

from shockenv.agents import rollout
from shockenv.agents.controllers import CONTROLLERS, ORACLE_CONTROLLERS, make_controller
from shockenv.agents.oracle import OraclePreview, discrete_cost, linear_car, lqr_gain, preview_design
from shockenv.envs import MonoShockEnv
from shockenv.vehicle.params import VehicleParams

VEHICLE = VehicleParams()
DT = 0.005  # the env's control period at 200 Hz
R = 1e-6
WEIGHTS = {"q_tyre_m2ps4": 30.0, "r_force_pkg2": 3.16e-7, "wk_order": 4, "lag_compensation_s": 0.0}


@pytest.fixture(scope="module")
def car():
    return linear_car(VEHICLE, 20.0, wk_order=4, q_tyre=30.0, q_travel=100.0)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_discrete_cost_is_the_integral_over_the_hold(car, seed):
    """[x; u]' [[Q, N], [N', R]] [x; u] is the integral of z'z + r u^2 over one step of the
    continuous car under the held force (checked by quadrature of the exact trajectory)."""
    rng = np.random.default_rng(seed)
    n = car.a.shape[0]
    x0 = rng.normal(size=n) * np.r_[1e-2, 1e-1, 1e-2, 1e-1, 1e-2, np.full(n - 5, 1e-1)]
    u = float(rng.normal() * 500.0)
    q, nn, rr = discrete_cost(car, R, DT)
    got = x0 @ q @ x0 + 2.0 * u * float(x0 @ nn[:, 0]) + rr.item() * u * u
    f = np.zeros((n + 1, n + 1))
    f[:n, :n], f[:n, n:] = car.a, car.b
    ts = np.linspace(0.0, DT, 2001)
    xu = np.array([sla.expm(f * t) @ np.r_[x0, u] for t in ts])
    z = xu[:, :n] @ car.cz.T + xu[:, n:] @ car.dz.T
    integrand = np.sum(z * z, axis=1) + R * u * u
    want = np.sum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(ts))
    assert got == pytest.approx(want, rel=1e-6)


def test_without_preview_the_discrete_design_tends_to_the_continuous_lqr(car):
    k_c, _ = lqr_gain(car, R)
    coarse = preview_design(car, R, DT, 0).k
    fine = preview_design(car, R, 1e-4, 0).k
    err = [np.linalg.norm(k - k_c[0]) / np.linalg.norm(k_c[0]) for k in (coarse, fine)]
    assert err[1] < 0.02 and err[1] < err[0], err


def test_the_preview_law_is_optimal_on_the_linear_car(car):
    """With the whole road known (preview at least the horizon) and P as the terminal cost, the
    law's cost equals the least-squares optimum over every force sequence, and beats the law
    without preview."""
    rng = np.random.default_rng(4)
    steps = 30
    plan = preview_design(car, R, DT, steps)
    q, nn, rr = discrete_cost(car, R, DT)
    p = sla.solve_discrete_are(plan.ad, plan.bd, q, rr, s=nn)
    n = car.a.shape[0]
    w = np.r_[rng.normal(size=steps) * 0.3, np.zeros(steps)]  # the road velocity, then level road
    x0 = np.zeros(n)

    def cost(us):
        x, j = x0.copy(), 0.0
        for k in range(steps):
            j += x @ q @ x + 2.0 * us[k] * float(x @ nn[:, 0]) + rr.item() * us[k] ** 2
            x = plan.ad @ x + plan.bd[:, 0] * us[k] + plan.gd[:, 0] * w[k]
        return j + x @ p @ x

    def run(k_ff):
        x, us = x0.copy(), []
        for k in range(steps):
            u = -float(plan.k @ x) - float(k_ff @ w[k:k + k_ff.size])
            us.append(u)
            x = plan.ad @ x + plan.bd[:, 0] * u + plan.gd[:, 0] * w[k]
        return np.array(us)

    # the cost is quadratic in the forces: J(u) = u'Hu + 2 g'u + c, its minimum solves H u = -g
    c0 = cost(np.zeros(steps))
    e = np.eye(steps)
    h = np.empty((steps, steps))
    g = np.empty(steps)
    for i in range(steps):
        ji, jm = cost(e[i]), cost(-e[i])
        g[i] = 0.25 * (ji - jm)
        h[i, i] = 0.5 * (ji + jm) - c0
    for i in range(steps):
        for k in range(i + 1, steps):
            h[i, k] = h[k, i] = 0.5 * (cost(e[i] + e[k]) - c0 - 2 * g[i] - 2 * g[k] - h[i, i] - h[k, k])
    best = cost(np.linalg.solve(h, -g))
    with_preview = cost(run(plan.k_ff))
    without = cost(run(np.zeros(0)))
    assert with_preview == pytest.approx(best, rel=1e-6)
    assert without > 1.05 * with_preview


def test_preview_gains_fade_with_distance(car):
    plan = preview_design(car, R, DT, 100)
    assert np.all(np.isfinite(plan.k_ff))
    head, tail = np.max(np.abs(plan.k_ff[:10])), np.max(np.abs(plan.k_ff[-10:]))
    assert tail < 0.05 * head, (head, tail)  # the closed loop is stable: far road matters less


def test_the_preview_row_is_a_registered_bound_and_refuses_bad_values():
    assert "oracle_preview" in CONTROLLERS and "oracle_preview" in ORACLE_CONTROLLERS
    o = make_controller("oracle_preview", WEIGHTS)
    assert isinstance(o, OraclePreview) and o.signals == ("oracle",) and o.is_bound
    with pytest.raises(ValueError, match="preview_distance_m"):
        OraclePreview(preview_distance_m=-1.0)
    with pytest.raises(ValueError, match="n_preview"):
        preview_design(linear_car(VEHICLE, 20.0), R, DT, -1)
    with pytest.raises(ValueError, match="dt_s"):
        preview_design(linear_car(VEHICLE, 20.0), R, 0.0, 3)


def _scores(ctrl, road_class="C", speed=20.0):
    env = MonoShockEnv()
    s = rollout(env, ctrl, seed=0, max_steps=400,
                options={"road_class": road_class, "speed_mps": speed, "road_seed": 3}).series
    return np.sqrt(np.mean(s["wk_acc_sq_mean_m2ps4"])), np.sqrt(np.mean(s["tyre_load_rel_sq_mean"]))


@pytest.mark.parametrize("road_class, speed", [("C", 20.0), ("D", 10.0)])
def test_knowing_the_road_ahead_rides_better_than_the_oracle(road_class, speed):
    """At the same weights, the preview bound lowers the cost both laws minimise (a_w^2 +
    q_tyre x relative tyre load^2) on the env's nonlinear car and damper by over a tenth;
    with no preview it is the oracle's law."""
    q = WEIGHTS["q_tyre_m2ps4"]
    wk_o, ty_o = _scores(make_controller("oracle", WEIGHTS), road_class, speed)
    wk_p, ty_p = _scores(make_controller("oracle_preview", WEIGHTS), road_class, speed)
    assert wk_p ** 2 + q * ty_p ** 2 < 0.9 * (wk_o ** 2 + q * ty_o ** 2), (wk_o, ty_o, wk_p, ty_p)
    assert ty_p < 0.95 * ty_o, (ty_o, ty_p)
    wk_0, ty_0 = _scores(make_controller("oracle_preview", {**WEIGHTS, "preview_distance_m": 0.0}), road_class, speed)
    assert wk_0 == pytest.approx(wk_o, rel=0.03) and ty_0 == pytest.approx(ty_o, rel=0.03)


def test_the_preview_reads_the_true_road_ahead():
    env = MonoShockEnv()
    env.reset(seed=0, options={"road_class": "C", "speed_mps": 20.0, "road_seed": 3})
    ctrl = make_controller("oracle_preview", WEIGHTS)
    ctrl.reset(env, 1.0 / env.config.control_rate_hz)
    core = env.core
    w = ctrl.road_velocities()
    assert w.size == ctrl.plan.k_ff.size == int(5.0 / (20.0 * 0.005))
    road, n_sub = core.roads[0], core.n_sub
    assert w[3] == pytest.approx((road[4 * n_sub, 0] - road[3 * n_sub, 0]) / 0.005)
