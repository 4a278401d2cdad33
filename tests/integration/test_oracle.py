"""The oracle bound (agents/oracle.py): the LQR design, its clipping through the damper, the
ideal-valve row and its registration. Cheap: linear algebra and two 2 s episodes."""

import numpy as np
import pytest
import scipy.linalg as sla
from scipy import signal

from shockenv.agents import rollout
from shockenv.agents.controllers import (CONTROLLERS, DEFAULT_CONTROLLERS, ORACLE_CONTROLLERS, controller_gains,
                                         make_controller)
from shockenv.agents.oracle import (IDEAL_VALVE_OVERRIDES, Oracle, OracleIdealValve, linear_car, lqr_gain,
                                    stationary_cost, wk_state_space)
from shockenv.envs import MonoShockEnv
from shockenv.metrics.iso2631 import wk_analog
from shockenv.vehicle.params import VehicleParams

VEHICLE = VehicleParams()  # the default corner (configs/vehicle/thesis_corner.yaml)
R = 1e-6
Q_TYRE = 30.0


@pytest.fixture(scope="module")
def design():
    car = linear_car(VEHICLE, 20.0, q_tyre=Q_TYRE, q_travel=100.0)
    k, p = lqr_gain(car, R)
    return car, k, p


def passive_gain(car, c_nspm: float) -> np.ndarray:
    """A linear damper as state feedback: force on the body -c (zdot_s - zdot_u)."""
    k = np.zeros((1, car.a.shape[0]))
    k[0, 1], k[0, 3] = c_nspm, -c_nspm
    return k


@pytest.mark.parametrize("order", [8, 6, 4])
def test_wk_realisation_is_the_iso_weighting(order):
    # where each order agrees with ISO 2631-1 (4 lacks the 0.4 Hz high-pass: 19 % high at 0.5 Hz)
    f = np.geomspace(0.5 if order > 4 else 1.0, 40.0, 30)
    a, b, c, d = wk_state_space(order)
    h = np.array([(c @ np.linalg.solve(2j * np.pi * fi * np.eye(a.shape[0]) - a, b) + d)[0, 0] for fi in f])
    tol = 1e-9 if order == 8 else 0.02  # 6 drops the 100 Hz band limit, 4 also the 0.4 Hz one
    assert np.max(np.abs(np.abs(h) / np.abs(wk_analog(f)) - 1)) < tol
    assert np.max(np.linalg.eigvals(a).real) < 0


def test_sampled_wk_holds_the_analog_response_for_a_held_input():
    """The zero-order-hold realisation (the observation's sensor_wk and the oracle's filter): a
    constant acceleration held for one step moves the states as the analog system does over
    that step, and the sampled response matches the analog at frequencies well below Nyquist."""
    from scipy import linalg as sla

    from shockenv.metrics.iso2631 import wk_state_space_zoh

    dt = 0.005
    a, b, c, d = wk_state_space(4)
    ad, bd, cd, dd = wk_state_space_zoh(4, dt)
    n = a.shape[0]
    blk = sla.expm(np.block([[a, b], [np.zeros((1, n + 1))]]) * dt)  # [x; u]' = [A B; 0 0] [x; u]
    assert np.allclose(ad, blk[:n, :n], rtol=1e-10, atol=1e-12) and np.allclose(bd, blk[:n, n:], rtol=1e-10)
    assert np.array_equal(cd, c) and np.array_equal(dd, d)
    f = np.geomspace(1.0, 10.0, 8)
    z = np.exp(2j * np.pi * f * dt)
    h = np.array([(cd @ np.linalg.solve(zi * np.eye(n) - ad, bd) + dd)[0, 0] for zi in z])
    h_analog = np.array([(c @ np.linalg.solve(2j * np.pi * fi * np.eye(n) - a, b) + d)[0, 0] for fi in f])
    assert np.max(np.abs(np.abs(h) / np.abs(h_analog) - 1)) < 0.02  # the hold's half-step delay aside
    with pytest.raises(ValueError, match="dt_s"):
        wk_state_space_zoh(4, 0.0)


def test_lqr_gain_solves_the_riccati_equation(design):
    car, k, p = design
    q, n, rr = car.cz.T @ car.cz, car.cz.T @ car.dz, car.dz.T @ car.dz + R
    res = car.a.T @ p + p @ car.a - (p @ car.b + n) @ np.linalg.solve(rr, car.b.T @ p + n.T) + q
    assert np.max(np.abs(res)) < 1e-8 * np.max(np.abs(q))
    assert np.allclose(p, p.T, rtol=1e-8, atol=1e-12 * np.max(np.abs(p)))
    assert np.min(np.linalg.eigvalsh(0.5 * (p + p.T))) > -1e-9 * np.max(np.abs(p))


def test_closed_loop_is_stable(design):
    car, k, _ = design
    assert np.max(np.linalg.eigvals(car.a - car.b @ k).real) < -0.1  # the road pole 2 pi V n_min = 1.38 /s
    with pytest.raises(ValueError, match="r = 0"):
        lqr_gain(car, 0.0)


def test_lqr_beats_every_passive_linear_damper_analytically(design):
    car, k, _ = design
    j_lqr = stationary_cost(car, k, R)
    j_passive = [stationary_cost(car, passive_gain(car, c), R) for c in np.geomspace(100.0, 3e4, 40)]
    assert np.isfinite(j_lqr)
    assert j_lqr < 0.95 * min(j_passive), (j_lqr, min(j_passive))  # measured: 0.91 of the best damper (1.2 kNs/m)


def test_lqr_beats_the_best_passive_damper_on_a_random_road(design):
    """Time domain, unclipped force, ideal actuator: the linear car on white road velocity."""
    car, k, _ = design
    cs = np.geomspace(100.0, 3e4, 40)
    c_best = cs[int(np.argmin([stationary_cost(car, passive_gain(car, c), R) for c in cs]))]
    dt, n = 1e-3, 40_000
    xi = np.random.default_rng(7).standard_normal(n) / np.sqrt(dt)  # unit-intensity white noise
    costs = {}
    for label, kk in (("lqr", k), ("passive", passive_gain(car, c_best))):
        sys_cl = (car.a - car.b @ kk, car.g, car.cz - car.dz @ kk, np.zeros((3, 1)))
        ad, bd, cd, _, _ = signal.cont2discrete(sys_cl, dt, method="zoh")
        x = np.zeros(car.a.shape[0])
        acc = 0.0
        for i in range(n):
            x = ad @ x + bd[:, 0] * xi[i]
            if i >= n // 4:
                z = cd @ x
                acc += z @ z + R * (kk @ x).item() ** 2
        costs[label] = acc / (n - n // 4)
    assert costs["lqr"] < 0.97 * costs["passive"], costs  # measured ratio 0.91 (analytic 0.91)


@pytest.fixture(scope="module")
def env():
    return MonoShockEnv()


def test_force_request_saturates_through_the_force_map(env):
    env.reset(seed=0, options={"road_class": "C", "speed_mps": 20.0, "road_seed": 1})
    ctrl = make_controller("oracle", {"min_firmness": 0.1, "max_firmness": 0.9})
    ctrl.reset(env, 1.0 / env.config.control_rate_hz)
    fmap = ctrl._map
    v = 0.3  # extension: a dissipative force on the body pulls down (< 0)
    firm = fmap.force(v, 1.0)
    np.testing.assert_allclose(ctrl.force_action(-10 * firm, v), 2 * 0.9 - 1, atol=1e-6)  # beyond reach: firmest
    np.testing.assert_allclose(ctrl.force_action(+500.0, v), 2 * 0.1 - 1, atol=1e-6)  # would push: softest
    mid = fmap.force(v, 0.5)
    np.testing.assert_allclose(ctrl.force_action(-mid, v), 0.0, atol=0.05)  # reachable: the matching firmness
    mid_c = fmap.force(-v, 0.5)
    np.testing.assert_allclose(ctrl.force_action(+mid_c, -v), 0.0, atol=0.05)  # compression, pushing up


def test_make_controller_loads_both_oracle_rows():
    o = make_controller("oracle")
    oi = make_controller("oracle_ideal_valve")
    assert isinstance(o, Oracle) and type(oi) is OracleIdealValve
    assert o.signals == oi.signals == ("oracle",) and o.is_bound and oi.is_bound
    for row, ctrl in (("oracle", o), ("oracle_ideal_valve", oi)):  # each row has its own tuned weights
        gains = {k: v for k, v in controller_gains(row).items() if k != "name"}
        assert gains and all(getattr(ctrl, k) == v for k, v in gains.items())
    assert set(ORACLE_CONTROLLERS) <= set(CONTROLLERS) and not set(ORACLE_CONTROLLERS) & set(DEFAULT_CONTROLLERS)
    with pytest.raises(ValueError, match="r_force_pkg2"):
        Oracle(r_force_pkg2=-1.0)
    with pytest.raises(ValueError, match="wk_order"):
        Oracle(wk_order=5)


def _scores(env, ctrl):
    s = rollout(env, ctrl, seed=0, max_steps=400,
                options={"road_class": "C", "speed_mps": 20.0, "road_seed": 3}).series
    return np.sqrt(np.mean(s["wk_acc_sq_mean_m2ps4"])), np.sqrt(np.mean(s["tyre_load_rel_sq_mean"]))


def test_oracle_rides_better_than_passive_nominal_and_ideal_valve_needs_its_env(env):
    wk_nom, _ = _scores(env, make_controller("passive_nominal"))
    wk_or, _ = _scores(env, make_controller("oracle"))
    assert wk_or < 0.85 * wk_nom, (wk_or, wk_nom)
    with pytest.raises(ValueError, match="not ideal"):
        _scores(env, make_controller("oracle_ideal_valve"))
    ideal = MonoShockEnv(overrides=list(IDEAL_VALVE_OVERRIDES))
    wk_id, _ = _scores(ideal, make_controller("oracle_ideal_valve"))
    assert wk_id < 0.85 * wk_nom, (wk_id, wk_nom)
    # the ideal valve reaches any command within the control step
    ideal.reset(seed=0, options={"road_class": "C", "speed_mps": 20.0, "road_seed": 3})
    _, _, _, _, info = ideal.step(np.ones(ideal.action_space.shape, dtype=np.float32))
    np.testing.assert_allclose(info["valve_position"], 1.0, atol=1e-12)


def test_design_matches_scipy_lqr_convention(design):
    """K = R^-1 (B'P + N'): the cost of the LQR gain is the trace of P with the noise input."""
    car, k, p = design
    j = stationary_cost(car, k, R)
    assert j == pytest.approx(float(np.trace(car.g.T @ p @ car.g)), rel=1e-6)
    assert sla.norm(k) > 0


def test_the_ideal_valve_row_runs_in_the_benchmark_on_its_own_env() -> None:
    """The benchmark builds the ideal-valve row's env from its env_overrides (the same car and
    roads, an instant valve), so both oracle rows run in one benchmark."""
    from shockenv.agents.benchmark import runner
    from shockenv.agents.controllers import make_controller
    from shockenv.agents.oracle import IDEAL_VALVE_OVERRIDES

    worker = runner.Worker({"fidelity": "reduced"})
    ideal = make_controller("oracle_ideal_valve")
    env = worker.env_for(tuple(ideal.env_overrides))
    assert env is not worker.env and worker.env_for(()) is worker.env
    assert env.config.action.time_constant_firming_s == pytest.approx(1e-9)
    assert worker.env.config.action.time_constant_firming_s != env.config.action.time_constant_firming_s
    assert env.config.vehicle == worker.env.config.vehicle and env.config.damper == worker.env.config.damper
    assert tuple(IDEAL_VALVE_OVERRIDES) == tuple(ideal.env_overrides)
