"""The damper's public force and coupling functions: one source for the rig, the car and the env."""

import numpy as np
import pytest

from shockenv.damper import Damper, DamperParams, model
from shockenv.damper import elements as el

P = model.pack(DamperParams())
P_VAP = P[model.I_PVAP]
# (p_r state, p_h state, v): both chambers wet, the rod side cavitated, the head side cavitated
FORCE_CASES = [(2.3e6, 2.0e6, 0.08), (1.6e6, 2.1e6, -0.3), (P_VAP - 4e3, 2.2e6, -1.2), (2.5e6, P_VAP - 1e3, 0.5)]


def _central(fn, x, h):
    return (fn(x + h) - fn(x - h)) / (2.0 * h)


def test_rod_force_at_rest_is_the_static_gas_force():
    p0 = DamperParams().gas.pressure_pa
    f, *_ = model.rod_force(p0, p0, 0.0, P)
    assert f == pytest.approx(model.static_rod_force(DamperParams()), rel=1e-12)
    assert f == pytest.approx(197.0, abs=1.0)  # MODEL.md: about +197 N, the gas pushes the rod out


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
@pytest.mark.parametrize("s_r,s_h,v", FORCE_CASES)
def test_rig_force_output_is_minus_the_rod_force(fidelity, s_r, s_h, v):
    damper = Damper(DamperParams(), fidelity)
    y = damper.initial_state()
    y[0], y[1] = s_r, s_h
    out = damper.outputs(y, np.array([0.003, v, 2.0]))
    f, *_ = model.rod_force(s_r, s_h, v, damper.packed)
    assert out["force_rig"][0] == -f  # Eq. 2.173 is the rod force with the rig's sign, exactly


@pytest.mark.parametrize("s_r,s_h,v", FORCE_CASES)
def test_rod_force_derivatives_match_finite_differences(s_r, s_h, v):
    f, df_r, df_h, df_v = model.rod_force(s_r, s_h, v, P)
    h_p, h_v = 10.0, 1e-4  # no switch (the vapour clamp) within a step of any case
    assert df_r == pytest.approx(_central(lambda s: model.rod_force(s, s_h, v, P)[0], s_r, h_p), rel=1e-6, abs=1e-12)
    assert df_h == pytest.approx(_central(lambda s: model.rod_force(s_r, s, v, P)[0], s_h, h_p), rel=1e-6, abs=1e-12)
    assert df_v == pytest.approx(_central(lambda w: model.rod_force(s_r, s_h, w, P)[0], v, h_v), rel=1e-6)
    # a cavitated chamber holds the vapour pressure: its state no longer moves the force
    assert (df_r == 0.0) == (s_r < P_VAP) and (df_h == 0.0) == (s_h < P_VAP)


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
def test_stroke_rate_partials_match_finite_differences_of_the_rhs(fidelity):
    damper = Damper(DamperParams(), fidelity)
    y = damper.initial_state()
    y[0], y[1] = 2.3e6, 2.0e6
    x, v, a_t = 0.004, 0.08, 3.0
    h = 1e-4
    rate = _central(lambda w: damper.derivative(y, np.array([x, w, a_t]))[0], v, h)
    g_r, g_h = model.stroke_rate_partials(y[0], y[1], x, y[-1], damper.packed)
    assert g_r == pytest.approx(rate[0], rel=1e-7)
    assert g_h == pytest.approx(rate[1], rel=1e-7)
    assert np.all(rate[2:] == 0.0)  # no other state's rate sees the stroke rate


def test_floating_piston_laws_agree_between_the_rhs_and_the_event_solver():
    """The stepping model, the reference solver's sliding form and its load are one law."""
    damper = Damper(DamperParams(), "reduced")
    a_t = 3.0
    for v_fp in (0.02, -0.013):
        y = np.array([2.0e6, 2.02e6, v_fp, 4.97e-5])
        f, jac = damper.derivative(y, np.array([0.0, 0.0, a_t]))
        acc, d_v, d_ph, d_vg = model.fp_sliding(v_fp, y[3], y[1], a_t, damper.packed, np.sign(v_fp))
        assert (acc, d_v, d_ph, d_vg) == (f[2], jac[2, 2], jac[2, 1], jac[2, 3])
        fp = DamperParams().floating_piston
        friction, _ = el.sliding_friction(v_fp, fp.static_friction_n, fp.dynamic_friction_n,
                                          damper.packed[model.I_DECAY], fp.viscous_friction_nspm)
        load = model.fp_load(y[3], y[1], a_t, damper.packed)
        assert acc == pytest.approx((load - friction) / fp.mass_kg, rel=1e-12)


def test_gas_and_chamber_pressure_of_the_packed_set():
    v_g = 4.9e-5
    gas = DamperParams().gas
    assert model.gas_pressure_at(v_g, P) == el.gas_pressure(v_g, gas.pressure_pa, gas.volume_m3,
                                                           gas.ratio_of_specific_heats)
    assert model.chamber_pressure(1.5e6, P) == (1.5e6, 1.0)
    assert model.chamber_pressure(P_VAP - 5.0, P) == (P_VAP, 0.0)


def test_seal_friction_is_the_sliding_law_continued_through_zero():
    args = (55.0, 50.0, P[model.I_DECAY], 300.0)
    for v in (0.03, -0.002):
        assert el.seal_friction(v, np.sign(v), *args) == el.sliding_friction(v, *args)
    for direction in (1.0, -1.0):  # smooth through v = 0 at a fixed direction
        f, df = el.seal_friction(0.0, direction, *args)
        assert f == pytest.approx(direction * 55.0)
        assert df == pytest.approx(_central(lambda w: el.seal_friction(w, direction, *args)[0], 0.0, 1e-7), rel=1e-6)
