"""The quarter car around the damper: equilibrium, the invariant point, lift-off, bump stops."""

import numpy as np
import pytest

from shockenv import road
from shockenv.damper import DamperParams
from shockenv.damper.characteristic import steady_force
from shockenv.envs import MonoShockEnv
from shockenv.envs import kernel as kn
from shockenv.vehicle import VehicleParams
from shockenv.vehicle import quarter_car as qc

LITERATURE = VehicleParams(name="literature", sprung_mass_kg=300.0, unsprung_mass_kg=60.0, spring_rate_npm=16000.0,
                           tyre_stiffness_npm=190000.0, tyre_damping_nspm=0.0)


def drive(env, profile, speed, action, steps):
    env.reset(seed=0, options={"road_profile": profile, "speed_mps": speed})
    rows = []
    for _ in range(steps):
        _, _, _, _, info = env.step(action)
        rows.append(info)
    return rows


@pytest.mark.parametrize("vehicle", ["thesis_corner", "literature_300kg"])
def test_static_equilibrium_at_ride_height(vehicle):
    env = MonoShockEnv(vehicle=vehicle, fidelity="full")
    rows = drive(env, road.flat(200.0), 10.0, env.nominal_action(), 200)
    core = env.core
    # the car rests: no motion, the damper at mid-stroke, the tyre carrying the corner's weight
    assert np.max(np.abs(core.ys[0, :4])) < 1e-9
    assert rows[-1]["tyre_force_n"] == pytest.approx(env.config.vehicle.static_tyre_force_n, rel=1e-9)
    assert rows[-1]["damper_force_n"] == pytest.approx(qc.static_damper_force(env.config.damper), rel=1e-6)


def test_spring_preload_carries_the_body_with_the_gas_force():
    p = qc.pack(VehicleParams(), DamperParams())
    gas = (20e5 - 101325.0) * DamperParams().rod_area_m2
    assert p[qc.V_FS0] + gas == pytest.approx(300.0 * 9.81)  # spring + gas force = body weight


def _fundamental(signal, t, omega):
    basis = np.column_stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(basis, signal, rcond=None)
    return float(np.hypot(coef[0], coef[1]))


def test_invariant_point_at_wheel_hop_frequency():
    """At w = sqrt(kt/mu) the body acceleration per road displacement is kt/ms for any damping
    (Hedrick & Butsuen): checked for soft, nominal and firm passive settings."""
    f = np.sqrt(LITERATURE.tyre_stiffness_npm / LITERATURE.unsprung_mass_kg) / (2 * np.pi)
    speed, amp = 10.0, 0.002
    profile = road.sine(amp, speed / f, 60.0, dx_m=0.005)
    expected = LITERATURE.tyre_stiffness_npm / LITERATURE.sprung_mass_kg
    ratios = []
    for action in (-1.0, None, 1.0):
        env = MonoShockEnv(vehicle=LITERATURE, fidelity="full", physics_step_s=1.25e-4)
        a = env.nominal_action() if action is None else np.full(2, action, dtype=np.float32)
        rows = drive(env, profile, speed, a, 1000)
        acc = np.array([r["acc_sprung_mps2"] for r in rows])
        t = np.array([r["time_s"] for r in rows]) - 0.5 * env.config.physics_step_s
        settled = t > 2.5
        ratios.append(_fundamental(acc[settled], t[settled], 2 * np.pi * f) / amp / expected)
    # measured within 0.05 % of kt/ms for all three, although the damper is nonlinear
    assert ratios == pytest.approx([1.0, 1.0, 1.0], abs=0.005), ratios


def test_damping_matters_away_from_the_invariant_point():
    f = 0.7 * np.sqrt(LITERATURE.tyre_stiffness_npm / LITERATURE.unsprung_mass_kg) / (2 * np.pi)
    profile = road.sine(0.002, 10.0 / f, 60.0, dx_m=0.005)
    amps = []
    for action in (-1.0, 1.0):
        env = MonoShockEnv(vehicle=LITERATURE, fidelity="full", physics_step_s=1.25e-4)
        rows = drive(env, profile, 10.0, np.full(2, action, dtype=np.float32), 1000)
        acc = np.array([r["acc_sprung_mps2"] for r in rows])
        t = np.array([r["time_s"] for r in rows]) - 0.5 * env.config.physics_step_s
        amps.append(_fundamental(acc[t > 2.5], t[t > 2.5], 2 * np.pi * f))
    assert amps[1] > 1.5 * amps[0]  # firm transmits far more than soft (measured 2.6x)


def test_tyre_lifts_off_and_never_pulls():
    env = MonoShockEnv(fidelity="reduced")
    profile = road.concatenate([road.flat(5.0), road.step(-0.08, ramp_length_m=0.02), road.flat(40.0)])
    rows = drive(env, profile, 20.0, np.ones(2, dtype=np.float32), 400)
    forces = np.array([r["tyre_force_n"] for r in rows])
    assert np.all(forces >= 0.0)
    assert any(r["lift_off"] for r in rows)


def test_bump_stop_engages_on_a_big_bump_and_is_progressive():
    p = qc.pack(VehicleParams(), DamperParams())
    f1, _ = qc.bump_stop_force(-0.07 - 0.01, p)
    f2, _ = qc.bump_stop_force(-0.07 - 0.02, p)
    assert f1 > 0 and f2 > 2.0 * f1  # progressive, pushing the body up
    assert qc.bump_stop_force(0.0, p) == (0.0, 0.0)
    env = MonoShockEnv(fidelity="reduced")
    rows = drive(env, road.concatenate([road.flat(5.0), road.bump(0.12, 0.6), road.flat(40.0)]), 15.0,
                 -np.ones(2, dtype=np.float32), 300)
    assert any(r["bump_stop"] for r in rows)


def test_valve_range_spans_soft_to_firm_around_nominal():
    env = MonoShockEnv()
    core = env.core
    forces = {}
    for name, c in (("soft", np.zeros(2)), ("nominal", core.nominal_normalised()), ("firm", np.ones(2))):
        u = np.zeros(4)
        kn._command(c, core.cmd_map, u)
        forces[name] = steady_force(env.config.damper, np.array([0.1, 0.5, 1.0]), u, include_gas=False)
    assert np.all(forces["soft"] < forces["nominal"]) and np.all(forces["nominal"] < forces["firm"])
    # at 0.1 m/s: soft 59 N, nominal 289 N, firm 580 N (a production CDC-like spread)
    assert forces["firm"][0] > 1.8 * forces["nominal"][0] > 7.0 * forces["soft"][0]


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
def test_car_uses_the_damper_force_and_its_derivatives(fidelity):
    """The car's damper force is ``damper.model.rod_force`` (minus the rig force of Eq. 2.173),
    its damper states follow the damper's own right-hand side, and the car's Jacobian entries
    of the force and of the stroke-rate coupling match finite differences."""
    from shockenv.damper import Damper, model as dm

    vehicle, params = VehicleParams(), DamperParams()
    damper = Damper(params, fidelity)
    p = qc.pack(vehicle, params)
    pv, pd = p[:qc.N_VEHICLE], p[qc.N_VEHICLE:]
    rhs = qc.car_rhs_full if fidelity == "full" else qc.car_rhs_reduced
    yd = damper.initial_state()
    yd[0], yd[1] = 2.3e6, 2.05e6
    y = np.concatenate([[0.012, 0.4, 0.003, -0.3], yd])
    inp = np.array([0.001, 0.2])
    u = damper.nominal_command()
    n = y.size

    def evaluate(yy):
        f, jac = np.zeros(n), np.zeros((n, n))
        assert rhs(yy, inp, p, u, f, jac, True) == dm.OK
        return f, jac

    f, jac = evaluate(y)
    x, v = y[0] - y[2], y[1] - y[3]
    fd, dfd_r, dfd_h, dfd_v = dm.rod_force(y[4], y[5], v, pd)
    fb, _ = qc.bump_stop_force(x, pv)
    ms = vehicle.sprung_mass_kg
    f_car = (f[1] + vehicle.gravity_mps2) * ms - pv[qc.V_FS0] + pv[qc.V_KS] * x - fb
    assert f_car == pytest.approx(fd, rel=1e-9)
    out = damper.outputs(yd, np.array([x, v, f[3]]), u)
    assert fd == -out["force_rig"][0]
    assert np.array_equal(f[qc.N_CAR:], damper.derivative(yd, np.array([x, v, f[3]]), u)[0])
    # the force's derivatives in the car's Jacobian against central differences
    for j, step in ((1, 1e-5), (3, 1e-5), (4, 10.0), (5, 10.0)):
        yp, ym = y.copy(), y.copy()
        yp[j] += step
        ym[j] -= step
        fp_, fm_ = evaluate(yp)[0], evaluate(ym)[0]
        assert jac[1, j] == pytest.approx((fp_[1] - fm_[1]) / (2 * step), rel=1e-6)
        if j in (1, 3):  # the chambers' stroke-rate coupling (Eqs. 2.54-2.55)
            assert jac[4, j] == pytest.approx((fp_[4] - fm_[4]) / (2 * step), rel=1e-6)
            assert jac[5, j] == pytest.approx((fp_[5] - fm_[5]) / (2 * step), rel=1e-6)
    assert jac[1, 4] == pytest.approx(dfd_r / ms) and jac[1, 5] == pytest.approx(dfd_h / ms)
    assert jac[1, 1] == pytest.approx(dfd_v / ms)


def test_env_reports_the_damper_rod_force():
    """The env kernel's reported damper force is the damper's own force of the final state."""
    from shockenv.damper import model as dm

    env = MonoShockEnv(fidelity="reduced")
    env.reset(seed=0, options={"road_class": "C", "speed_mps": 20.0, "road_seed": 1})
    core = env.core
    pd = core.p[qc.N_VEHICLE:]
    for _ in range(20):
        _, _, _, _, info = env.step(np.zeros(2, dtype=np.float32))
        y = core.ys[0]
        fd, *_ = dm.rod_force(y[qc.N_CAR], y[qc.N_CAR + 1], y[1] - y[3], pd)
        assert info["damper_force_n"] == fd
        # the same function; compiled into the kernel, LLVM's contract/arcp flags
        # (shockenv._jit.FASTMATH) may round the copy there differently by an ulp
        assert info["p_gas_pa"] == pytest.approx(dm.gas_pressure_at(y[-1], pd)[0], rel=1e-14)
