"""The oil temperature as a slow state heated by the dissipation (``ThermalParams``, issue 14):
the lumped law's exact exponential, the rig's heat bookkeeping and its exponential approach under
near-constant dissipation, the force fade it brings, the env-side re-packing of the viscosity
entries, and nothing at all when it is off."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shockenv.config import apply_overrides
from shockenv.damper import Damper, DamperParams, model, thermal
from shockenv.damper.params import FluidParams, MountParams, ThermalParams
from shockenv.rig import HEAT_TERMS, SineStroke, run_rig


def heated(c_jpk: float, g_wpk: float, t0_c: float = 20.0, t_amb_c: float = 20.0, **changes) -> DamperParams:
    return dataclasses.replace(DamperParams(), fluid=FluidParams(temperature_c=t0_c),
                               thermal=ThermalParams(heat_capacity_jpk=c_jpk, conductance_wpk=g_wpk,
                                                     ambient_temperature_c=t_amb_c), **changes)


@settings(max_examples=100, deadline=None)
@given(t0=st.floats(-20.0, 120.0), p=st.floats(0.0, 500.0), c=st.floats(10.0, 1e4),
       g=st.one_of(st.just(0.0), st.floats(1e-3, 50.0)),
       t_amb=st.floats(-20.0, 50.0), n=st.integers(1, 50), dt=st.floats(1e-3, 10.0))
def test_constant_power_steps_follow_the_exponential(t0, p, c, g, t_amb, n, dt):
    """n steps of ``oil_temperature_step`` under constant power = the closed form at n dt:
    ``T_amb + P/G + (T0 - T_amb - P/G) exp(-n dt G / C)`` (``T0 + P n dt / C`` without cooling)."""
    th = ThermalParams(heat_capacity_jpk=c, conductance_wpk=g, ambient_temperature_c=t_amb)
    temp = t0
    for _ in range(n):
        temp = thermal.oil_temperature_step(temp, p * dt, dt, th)
    tt = n * dt
    expected = t0 + p * tt / c if g == 0.0 else t_amb + p / g + (t0 - t_amb - p / g) * np.exp(-tt * g / c)
    assert temp == pytest.approx(expected, rel=1e-9, abs=1e-9)


def test_a_vanishing_conductance_is_the_ramp():
    """G -> 0 (even subnormal, where P/G overflows) tends to the uncooled ramp T0 + P t / C."""
    for g in (1e-310, 1e-200, 1e-12):
        th = ThermalParams(heat_capacity_jpk=10.0, conductance_wpk=g, ambient_temperature_c=0.0)
        assert thermal.oil_temperature_step(5.0, 1.0, 1.0, th) == pytest.approx(5.1, rel=1e-10)


def test_thermal_is_off_by_default_and_needs_a_start_temperature():
    assert not DamperParams().thermal.enabled
    with pytest.raises(ValueError, match="thermal.heat_capacity_jpk"):
        dataclasses.replace(DamperParams(), thermal=ThermalParams(heat_capacity_jpk=500.0))
    with pytest.raises(ValueError, match="conductance_wpk"):
        ThermalParams(heat_capacity_jpk=500.0, conductance_wpk=-1.0)
    params = apply_overrides(DamperParams(), ["fluid.temperature_c=30", "thermal.heat_capacity_jpk=800",
                                              "thermal.conductance_wpk=3.5", "thermal.ambient_temperature_c=25"])
    assert params.thermal == ThermalParams(800.0, 3.5, 25.0)
    from shockenv.envs.config import make_config

    cfg = make_config(overrides=["damper.fluid.temperature_c=30", "damper.thermal.heat_capacity_jpk=800"])
    assert cfg.damper.thermal.enabled


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
def test_rig_heat_balance_without_cooling(fidelity):
    """G = 0: the heat capacity takes every joule the oil dissipates, C (T_end - T_0) = the integral
    of the dissipation (ports, valves, leakage, shear, friction) over the run, to rounding; the
    mount's rubber heats itself, not the oil, so its damping stays out."""
    c = 200.0
    params = heated(c, 0.0, mount=MountParams(stiffness_npm=4e5))
    r = run_rig(Damper(params, fidelity), SineStroke(frequency_hz=5.0, peak_velocity_mps=0.3, cycles=3))
    power = sum(r.outputs[name] for name in HEAT_TERMS)
    heat = float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(r.t_s)))
    temps = r.oil_temperature_c
    assert heat > 50.0
    assert c * (temps[-1] - temps[0]) == pytest.approx(heat, rel=1e-9)
    assert np.all(np.diff(temps) >= 0.0)
    assert r.column("oil_temperature")[-1] == temps[-1]
    eb = r.energy_balance(0.2, 0.6)  # the damper's own balance still closes with the viscosity moving
    assert abs(eb.relative_residual) < 2e-3


def test_rig_approaches_ambient_plus_power_over_conductance():
    """Near-constant dissipation (the thesis damper's orifices are turbulent, so its dissipation
    hardly depends on the viscosity): the oil approaches ``T_amb + P/G`` with the time constant
    ``C/G``. C = 30 J/K, G = 2 W/K (15 s), 0.3 m/s at 5 Hz (~134 W): within 1 % of the rise over
    two time constants; measured max deviation ~0.1 K of a ~58 K rise."""
    c, g = 30.0, 2.0
    r = run_rig(Damper(heated(c, g), "reduced"), SineStroke(frequency_hz=5.0, peak_velocity_mps=0.3, cycles=150),
                record_every=5)
    power = sum(r.outputs[name] for name in HEAT_TERMS)
    p_mean = float(np.mean(power))  # uniform samples over whole cycles
    t = r.t_s
    expected = 20.0 + p_mean / g * (1.0 - np.exp(-t * g / c))
    rise = p_mean / g * (1.0 - np.exp(-t[-1] * g / c))
    assert rise > 40.0
    assert np.max(np.abs(r.oil_temperature_c - expected)) < 0.01 * rise
    # the dissipated power itself drifts by under 2 % as the oil thins (the premise)
    per_cycle = power[: power.size - 1].reshape(150, -1).mean(axis=1)
    assert np.ptp(per_cycle[1:]) < 0.02 * p_mean


def test_long_dyno_run_fades():
    """The force fades as the oil heats and thins (port losses, piston-gap shear and leakage):
    the peak-to-peak force of the last cycle is below that of the first, by more than a fixed-
    temperature run's cycle-to-cycle change, and the gap closes with the viscosity fixed."""
    stroke = SineStroke(frequency_hz=5.0, peak_velocity_mps=0.3, cycles=100)
    hot = run_rig(Damper(heated(30.0, 0.5), "reduced"), stroke, record_every=5)
    cold = run_rig(Damper(dataclasses.replace(DamperParams(), fluid=FluidParams(temperature_c=20.0)), "reduced"),
                   stroke, record_every=5)
    t = hot.t_s

    def ptp(r, lo, hi):
        m = (t >= lo) & (t < hi)
        return np.ptp(r.column("force_rig")[m])

    assert hot.oil_temperature_c[-1] > 80.0
    fade = ptp(hot, 0.2, 0.4) - ptp(hot, t[-1] - 0.2, t[-1])
    drift = abs(ptp(cold, 0.2, 0.4) - ptp(cold, t[-1] - 0.2, t[-1]))
    assert fade > 2.0 and fade > 10 * drift


def test_set_viscosity_repacks_bit_for_bit_and_round_trips():
    """``model.set_viscosity`` writes exactly what ``model.pack`` writes at that temperature (one
    formula each), touches only ``VISCOUS_ENTRIES``, and writing the start temperature back restores
    the row's bytes."""
    params = dataclasses.replace(DamperParams(), fluid=FluidParams(temperature_c=20.0))
    p = model.pack(params)
    original = p.copy()
    mu = model.set_viscosity(p, params, 75.0)
    fresh = model.pack(dataclasses.replace(params, fluid=FluidParams(temperature_c=75.0)))
    assert p.tobytes() == fresh.tobytes()
    assert mu == fresh[model.I_MU] < original[model.I_MU]
    changed = np.flatnonzero(p != original)
    assert set(changed) == set(model.VISCOUS_ENTRIES)
    model.set_viscosity(p, params, 20.0)
    assert p.tobytes() == original.tobytes()
    with pytest.raises(ValueError, match="temperature_c"):
        model.set_viscosity(p, params, 250.0)


def test_env_temperatures_heat_each_car_from_its_damper_work():
    """``advance_env_temperatures`` on a SimCore's rows (the hook the env calls per control step):
    each car's temperature follows its own reported damper work, its packed row's viscosity
    entries follow the temperature (``pack`` at that temperature), cars not stepped stay put."""
    from shockenv.envs import kernel as kn
    from shockenv.envs.config import make_config
    from shockenv.envs.core import SimCore
    from shockenv.vehicle import quarter_car as qc

    cfg = make_config(fidelity="reduced", overrides=["damper.fluid.temperature_c=20",
                                                     "damper.thermal.heat_capacity_jpk=50",
                                                     "damper.thermal.conductance_wpk=1"])
    core = SimCore(cfg, 2)
    rng = np.random.default_rng(0)
    for i in range(2):
        core.reset_car(i, rng)
    temps = np.full(2, 20.0)
    for i in range(2):
        thermal.reset_env_temperature(temps, i, cfg.damper, core.ps[i, qc.N_VEHICLE:])
    active = np.array([True, False])
    heat = 0.0
    dt = cfg.substeps * cfg.physics_step_s
    expected = 20.0
    for _ in range(40):
        core.step(rng.uniform(-1, 1, (2, cfg.action.size)), active)
        e = core.reports[0, kn.R_EDISS]
        heat += e
        expected = thermal.oil_temperature_step(expected, e, dt, cfg.damper.thermal)
        thermal.advance_env_temperatures(temps, core.reports[:, kn.R_EDISS], dt, cfg.damper,
                                         core.ps[:, qc.N_VEHICLE:], active)
    assert heat > 0.0 and temps[0] == pytest.approx(expected, rel=1e-12) and temps[0] > 20.0
    assert temps[1] == 20.0
    row = model.pack(dataclasses.replace(cfg.damper, fluid=dataclasses.replace(cfg.damper.fluid,
                                                                               temperature_c=temps[0])))
    assert core.ps[0, qc.N_VEHICLE:].tobytes() == row.tobytes()
    assert core.ps[1].tobytes() == core.p.tobytes()


THERMAL_ENV = ["damper.fluid.temperature_c=20", "damper.thermal.heat_capacity_jpk=50",
               "damper.thermal.conductance_wpk=1"]


def test_env_reports_the_oil_heating_up_and_reset_cools_it():
    """Through ``gymnasium.make``: ``info['oil_temperature_c']`` follows the exact lumped step of
    each control step's damper work, a reset starts the oil at ``fluid.temperature_c`` again, and
    the key is absent with the thermal state off."""
    import gymnasium as gym

    env = gym.make("MonoShock-v0", fidelity="reduced", overrides=THERMAL_ENV)
    cfg = env.unwrapped.config
    _, info = env.reset(seed=0, options={"road_class": "D", "speed_mps": 30.0})
    assert info["oil_temperature_c"] == 20.0
    expected, dt = 20.0, cfg.substeps * cfg.physics_step_s
    for _ in range(60):
        _, _, _, _, info = env.step(env.action_space.sample())
        expected = thermal.oil_temperature_step(expected, info["damper_work_j"], dt, cfg.damper.thermal)
        assert info["oil_temperature_c"] == pytest.approx(expected, rel=1e-12)
    assert info["oil_temperature_c"] > 20.0
    _, info = env.reset(seed=1)
    assert info["oil_temperature_c"] == 20.0
    plain = gym.make("MonoShock-v0", fidelity="reduced")
    _, info = plain.reset(seed=0)
    assert "oil_temperature_c" not in info


def test_vector_env_heats_each_car_as_a_single_env_would():
    import gymnasium as gym

    n, options = 2, {"road_class": "C", "speed_mps": 20.0}
    venv = gym.make_vec("MonoShock-v0", num_envs=n, vectorization_mode="vector_entry_point", fidelity="reduced",
                        overrides=THERMAL_ENV)
    singles = [gym.make("MonoShock-v0", fidelity="reduced", overrides=THERMAL_ENV) for _ in range(n)]
    venv.reset(seed=[3, 4], options=options)
    for k, env in enumerate(singles):
        env.reset(seed=3 + k, options=options)
    actions = np.random.default_rng(0).uniform(-1, 1, (30, n) + singles[0].action_space.shape).astype(np.float32)
    for a in actions:
        _, _, _, _, infos = venv.step(a)
        for k, env in enumerate(singles):
            _, _, _, _, info = env.step(a[k])
            assert infos["oil_temperature_c"][k] == info["oil_temperature_c"]
    assert infos["oil_temperature_c"][0] != infos["oil_temperature_c"][1]
