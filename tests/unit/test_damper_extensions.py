"""Elements beyond the thesis (issue 14), each off in thesis_monotube and tested against its
analytic limit: the rod-guide seal friction and the oil viscosity's temperature law (Walther,
ASTM D341)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shockenv.config import apply_overrides
from shockenv.damper import Damper, DamperParams, model
from shockenv.damper.characteristic import steady_force
from shockenv.damper.elements import walther_viscosity_cst
from shockenv.damper.params import FluidParams, RodSealParams
from shockenv.rig import SineStroke, run_rig


def test_all_are_off_in_the_thesis_set():
    d = DamperParams()
    assert d.rod_seal == RodSealParams() and d.rod_seal.coulomb_friction_n == 0.0
    assert d.rod_seal.viscous_friction_nspm == 0.0
    assert d.fluid.temperature_c is None and d.fluid.dynamic_viscosity_pas == d.fluid.viscosity_pas
    p = model.pack(d)
    assert p[model.I_MU] == d.fluid.viscosity_pas and p[model.I_SEAL_FC] == 0.0 and p[model.I_SEAL_C] == 0.0
    # and the mount bushing and the oil-temperature state (tests/physics/test_mount.py, test_thermal.py)
    assert d.mount.rigid and not d.thermal.enabled and p[model.I_MOUNT_K] == 0.0


def test_walther_passes_through_its_two_data_points_and_thins_with_temperature():
    assert walther_viscosity_cst(40.0, 15.0, 5.5) == pytest.approx(15.0, rel=1e-12)
    assert walther_viscosity_cst(100.0, 15.0, 5.5) == pytest.approx(5.5, rel=1e-12)
    temps = np.linspace(-20.0, 120.0, 15)
    nu = np.array([walther_viscosity_cst(t, 15.0, 5.5) for t in temps])
    assert np.all(np.diff(nu) < 0)
    # the law is a straight line in (log T, log log(nu + 0.7)) (ASTM D341)
    w = np.log10(np.log10(nu + 0.7))
    lt = np.log10(temps + 273.15)
    assert np.allclose(np.diff(w) / np.diff(lt), (w[1] - w[0]) / (lt[1] - lt[0]), rtol=1e-9)
    f = FluidParams(temperature_c=40.0)
    assert f.dynamic_viscosity_pas == pytest.approx(15.0e-6 * 870.0, rel=1e-12)
    with pytest.raises(ValueError, match="temperature_c"):
        FluidParams(temperature_c=300.0)
    with pytest.raises(ValueError, match="kinematic_viscosity_40c_cst"):
        FluidParams(kinematic_viscosity_40c_cst=5.0, kinematic_viscosity_100c_cst=6.0)


def test_laminar_bleed_force_scales_with_the_viscosity():
    """At a creeping stroke rate the bleed flow is laminar (Viersma's laminar asymptote, Eqs. 2.93
    and 2.101, below a transition of ~20 Pa here) and the port loss at its Hagen-Poiseuille limit:
    without check-valve preload the pressure drop is linear in the viscosity, so the damping force
    scales with mu(T1) / mu(T2)."""
    no_preload = {"rebound_port.check_valve_preload_pa": 0.0, "compression_port.check_valve_preload_pa": 0.0}
    cold = apply_overrides(DamperParams(), {**no_preload, "fluid.temperature_c": 20.0})
    hot = apply_overrides(DamperParams(), {**no_preload, "fluid.temperature_c": 80.0})
    ratio = cold.fluid.dynamic_viscosity_pas / hot.fluid.dynamic_viscosity_pas
    assert ratio > 2.0
    for v in (1e-4, -1e-4):
        f_cold = steady_force(cold, v, include_gas=False)[0]
        f_hot = steady_force(hot, v, include_gas=False)[0]
        assert f_cold / f_hot == pytest.approx(ratio, rel=1e-3)
    # and far from it (turbulent orifices) the viscosity hardly matters
    fast_ratio = steady_force(cold, 0.3, include_gas=False)[0] / steady_force(hot, 0.3, include_gas=False)[0]
    assert 1.0 <= fast_ratio < 1.1


def test_rod_seal_adds_its_law_to_the_rig_force_and_its_heat_to_the_balance():
    seal = {"rod_seal.coulomb_friction_n": 40.0, "rod_seal.viscous_friction_nspm": 50.0,
            "rod_seal.smoothing_speed_mps": 0.004}
    stroke = SineStroke(frequency_hz=5.0, peak_velocity_mps=0.1, cycles=1.0)
    base = run_rig(Damper(DamperParams(), "reduced"), stroke)
    sealed = run_rig(Damper(apply_overrides(DamperParams(), seal), "reduced"), stroke)
    v = sealed.column("v")
    law = 40.0 * np.tanh(v / 0.004) + 50.0 * v  # the rig prescribes the motion: nothing feeds back
    assert np.allclose(sealed.column("force_rig") - base.column("force_rig"), law, atol=1e-6)
    eb = sealed.energy_balance()
    assert abs(eb.relative_residual) < 5 * max(abs(base.energy_balance().relative_residual), 1e-4)
    assert eb.dissipated_j["friction"] > base.energy_balance().dissipated_j["friction"] + 0.5 * 40.0 * 4 * 0.1 / (
        2 * math.pi * 5.0)
    # steady characteristic: the Coulomb level (tanh saturated) plus the viscous part
    params = apply_overrides(DamperParams(), seal)
    for speed in (0.3, -0.3):
        diff = steady_force(params, speed)[0] - steady_force(DamperParams(), speed)[0]
        assert diff == pytest.approx(math.copysign(40.0, speed) + 50.0 * speed, rel=1e-9)


def test_rod_seal_derivative_matches_finite_differences():
    p = model.pack(apply_overrides(DamperParams(), {"rod_seal.coulomb_friction_n": 30.0,
                                                    "rod_seal.viscous_friction_nspm": 20.0}))
    s_r, s_h = 2.1e6, 1.9e6
    for v in (-0.2, -0.003, 0.0, 0.002, 0.4):
        h = 1e-7
        f_plus = model.rod_force(s_r, s_h, v + h, p)[0]
        f_minus = model.rod_force(s_r, s_h, v - h, p)[0]
        assert model.rod_force(s_r, s_h, v, p)[3] == pytest.approx((f_plus - f_minus) / (2 * h), rel=1e-5)


def test_rod_seal_acts_in_the_quarter_car():
    """The car's damper force is ``rod_force`` (seal included): same road, same actions, the seal
    changes the force on the body."""
    from shockenv.envs import MonoShockEnv

    forces = []
    for overrides in ([], ["damper.rod_seal.coulomb_friction_n=30.0"]):
        env = MonoShockEnv(fidelity="reduced", episode_duration_s=0.3, overrides=overrides)
        env.reset(seed=2)
        f = []
        for _ in range(60):
            *_, info = env.step(np.zeros(env.action_space.shape))
            f.append(info["damper_force_n"])
        forces.append(np.array(f))
        env.close()
    assert 10.0 < np.max(np.abs(forces[1] - forces[0])) < 200.0
