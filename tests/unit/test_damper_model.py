"""The assembled state equations: Jacobian, rest equilibrium, parameters and configs."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shockenv.config import ConfigError, apply_overrides, load_config
from shockenv.damper import Damper, DamperParams, model
from shockenv.damper.params import FluidParams, ValveParams

ROOT = Path(__file__).resolve().parents[2]

# Generic states away from every switch (valves open or shut, piston sliding).
FULL_STATES = [
    np.array([2.3e6, 2.0e6, 1.5e-5, 0.0, 2.4e5, 10.0, 0.012, 4.95e-5]),   # rebound, blow-off open
    np.array([2.0e6, 2.05e6, 2e-6, 1.2e-5, 3e3, 1.1e5, 0.003, 4.97e-5]),  # both check valves open
    np.array([1.6e6, 2.1e6, 0.0, 2.0e-5, -30.0, 1.5e5, -0.01, 4.9e-5]),   # compression, closed
]
REDUCED_STATES = [np.array([2.4e6, 2.0e6, 0.012, 4.95e-5]), np.array([1.5e6, 2.1e6, -0.01, 4.9e-5])]
INPUT = np.array([0.004, 0.08, 3.0])


def _fd_jacobian(damper, y, inp):
    scales = damper.state_scales
    n = y.size
    jac = np.zeros((n, n))
    for j in range(n):
        h = 1e-6 * max(abs(y[j]), scales[j])
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        jac[:, j] = (damper.derivative(yp, inp)[0] - damper.derivative(ym, inp)[0]) / (2 * h)
    return jac


@pytest.mark.parametrize("fidelity,states", [("full", FULL_STATES), ("reduced", REDUCED_STATES)])
def test_jacobian_matches_finite_differences(fidelity, states):
    damper = Damper(DamperParams(), fidelity)
    for y in states:
        _, jac = damper.derivative(y, INPUT)
        fd = _fd_jacobian(damper, y, INPUT)
        scale = np.abs(fd) + np.abs(jac) + 1e-30
        rel = np.abs(jac - fd) / scale
        # entries that matter (not round-off next to a large neighbour) agree to 1e-4
        big = np.abs(fd) > 1e-9 * np.max(np.abs(fd), axis=1, keepdims=True)
        big[:, y == 0.0] = False  # a shut check valve sits on its switch: no central difference there
        assert np.all(rel[big] < 1e-4), (fidelity, np.argwhere(big & (rel >= 1e-4)))


def test_jacobian_with_entrained_air_matches_finite_differences():
    params = dataclasses.replace(DamperParams(), fluid=FluidParams(entrained_air_fraction=0.05))
    damper = Damper(params, "full")
    y = FULL_STATES[0]
    _, jac = damper.derivative(y, INPUT)
    fd = _fd_jacobian(damper, y, INPUT)
    assert jac[0, 0] == pytest.approx(fd[0, 0], rel=1e-4)
    assert jac[1, 1] == pytest.approx(fd[1, 1], rel=1e-4)


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
def test_rest_is_an_equilibrium(fidelity):
    damper = Damper(DamperParams(), fidelity)
    y0 = damper.initial_state()
    f, _ = damper.derivative(y0, np.array([0.0, 0.0, 0.0]))
    # chambers, flows and valves at rest; the floating piston held by stiction against its weight
    assert np.all(f == 0.0)


def test_stuck_floating_piston_breaks_away_beyond_static_friction():
    damper = Damper(DamperParams(), "full")
    y = damper.initial_state()
    a_fp = damper.params.head_area_m2
    y[1] -= 60.0 / a_fp  # 60 N of gas-minus-oil load > 55 N static friction
    f, _ = damper.derivative(y, np.zeros(3))
    load = 60.0 - 0.08 * 9.81
    assert f[6] == pytest.approx((load - 55.0) / 0.08, rel=1e-9)  # Eqs. 2.151-2.152


def test_chain_flow_balances_the_chain():
    damper = Damper(DamperParams(), "reduced")
    p = damper.packed
    u = damper.nominal_command()
    for drive in (0.04e6, 0.2e6, 0.35e6, 1.5e6):
        q, dq, po = model.chain_flow(drive, p, model.REB, u[0], u[2])
        if drive <= 0.05e6:
            assert q == 0.0 and po == 0.0  # check valve shut below its preload
            continue
        from shockenv.damper.elements import blow_off_flow, orifice_flow, port_loss
        b = model.REB
        qk = orifice_flow(po, u[2], p[b + model.D_DHK], p[b + model.D_DELK], p[b + model.D_CD], p[model.I_RHO],
                          p[model.I_MU])[0]
        qb = blow_off_flow(po, u[0], p[b + model.D_KOPEN], p[b + model.D_CIRC], p[b + model.D_DELB],
                           p[b + model.D_CD], p[model.I_RHO], p[model.I_MU])[0]
        assert q == pytest.approx(qk + qb, rel=1e-12)
        loss = port_loss(q / 4, p[b + model.D_AP], p[b + model.D_CLAM], 1.5, 0.75, p[model.I_RHO])[0]
        assert 0.05e6 + po + loss == pytest.approx(drive, rel=1e-10)
        q2 = model.chain_flow(drive * (1 + 1e-6), p, b, u[0], u[2])[0]
        assert dq == pytest.approx((q2 - q) / (drive * 1e-6), rel=1e-3)


@settings(max_examples=200, deadline=None)
@given(direction=st.sampled_from([model.REB, model.COM]), log_drive=st.floats(np.log(0.051e6), np.log(20e6)),
       bo_scale=st.floats(0.2, 4.0), bleed_scale=st.floats(0.05, 5.0))
def test_chain_flow_is_the_root_of_the_chain_balance(direction, log_drive, bo_scale, bleed_scale):
    """``chain_flow``'s last Newton step (applied linearly to the flow) leaves the chain balanced:
    its flow is the valves' flow at its valve pressure and the pressures add up to the drive,
    both to 1e-10, and the flow is the root a bisection finds on its own."""
    from shockenv.damper.elements import port_loss

    damper = Damper(DamperParams(), "reduced")
    p, u = damper.packed, damper.nominal_command()
    b, drive = direction, float(np.exp(log_drive))
    slot = 0 if b == model.REB else 1
    p_bo, a_k = u[slot] * bo_scale, u[2 + slot] * bleed_scale
    q, _, po = model.chain_flow(drive, p, b, p_bo, a_k)

    def balance(po_):  # the pressures along the chain minus the drive, and the flow
        qk, qb, _ = model._valve_flow(po_, p, b, p_bo, a_k)
        loss = port_loss((qk + qb) / p[b + model.D_NP], p[b + model.D_AP], p[b + model.D_CLAM], p[b + model.D_KIN],
                         p[b + model.D_KBL], p[model.I_RHO])[0]
        return p[b + model.D_PSET] + po_ + loss - drive, qk + qb

    residual, q_at_po = balance(po)
    assert q == pytest.approx(q_at_po, rel=1e-10)
    assert abs(residual) <= 1e-10 * drive
    lo, hi = 0.0, drive - p[b + model.D_PSET]
    for _ in range(200):  # bisection: the balance increases with the valve pressure
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if balance(mid)[0] < 0.0 else (lo, mid)
    assert q == pytest.approx(balance(0.5 * (lo + hi))[1], rel=1e-9)


def test_static_force_from_gas_on_rod():
    damper = Damper()
    out = damper.outputs(damper.initial_state(), np.zeros(3))
    params = damper.params
    expected = -(params.gas.pressure_pa - params.atmospheric_pressure_pa) * params.rod_area_m2
    assert out["force_rig"][0] == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx(-197.2, abs=0.1)  # "nearly 200 N", Sect. 3.2.1


def test_tube_bulk_modulus_eq_2_23():
    # E/2 (Do^2 - Di^2) / ((1+nu) Do^2 + (1-2 nu) Di^2) for the 36/40 mm steel tube
    p = Damper().packed
    assert p[model.I_BETA_C] == pytest.approx(0.5 * 206e9 * (1600 - 1296) / (1.3 * 1600 + 0.4 * 1296), rel=1e-12)


class TestParameters:
    def test_yaml_default_equals_builtin_defaults(self):
        assert load_config(DamperParams, ROOT / "configs/damper/thesis_monotube.yaml") == DamperParams()

    @pytest.mark.parametrize("variant,key,value", [
        ("entrained_air_5pct", ("fluid", "entrained_air_fraction"), 0.05),
        ("entrained_air_10pct", ("fluid", "entrained_air_fraction"), 0.10),
        ("no_check_preload", ("rebound_port", "check_valve_preload_pa"), 0.0),
        ("gas_5bar", ("gas", "pressure_pa"), 5e5),
        ("double_fp_friction", ("floating_piston", "static_friction_n"), 110.0),
    ])
    def test_variants(self, variant, key, value):
        params = load_config(DamperParams, ROOT / f"configs/damper/variants/{variant}.yaml")
        assert getattr(getattr(params, key[0]), key[1]) == value

    def test_negative_area_is_rejected_with_its_name(self):
        with pytest.raises(ValueError, match=r"bleed_slot_area_m2 = -1e-06"):
            ValveParams(bleed_slot_area_m2=-1e-6)

    def test_negative_blow_off_pressure_from_yaml_names_the_key(self):
        with pytest.raises(ConfigError, match=r"rebound_valve.*blow_off_pressure_pa = -1"):
            apply_overrides(DamperParams(), ["rebound_valve.blow_off_pressure_pa=-1"])

    def test_unknown_key_and_wrong_type(self, tmp_path):
        bad = tmp_path / "bad.yaml"
        bad.write_text("gas:\n  presure_pa: 2.0e6\n")
        with pytest.raises(ConfigError, match="gas.presure_pa"):
            load_config(DamperParams, bad)
        bad.write_text("gas:\n  pressure_pa: high\n")
        with pytest.raises(ConfigError, match="gas.pressure_pa"):
            load_config(DamperParams, bad)

    def test_gas_must_be_charged_above_atmosphere(self):
        with pytest.raises(ConfigError, match="gas"):
            apply_overrides(DamperParams(), ["gas.pressure_pa=9e4"])

    def test_fidelity_is_checked(self):
        with pytest.raises(ValueError, match="fidelity = 'medium'"):
            Damper(DamperParams(), "medium")
