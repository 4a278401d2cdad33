"""Physical invariants: energy and fluid-volume bookkeeping over closed cycles."""

import dataclasses

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from shockenv.damper import Damper, DamperParams, model
from shockenv.damper.params import FluidParams, GasParams
from shockenv.rig import SineStroke, run_rig

AIR = dataclasses.replace(DamperParams(), fluid=FluidParams(entrained_air_fraction=0.05))
GAS_5BAR = dataclasses.replace(DamperParams(), gas=GasParams(pressure_pa=5e5))

CASES = [
    pytest.param(DamperParams(), SineStroke(5.0, peak_velocity_mps=0.1, cycles=2.0), id="100mmps-5Hz"),
    pytest.param(DamperParams(), SineStroke(10.0, peak_velocity_mps=0.5, cycles=2.0), id="500mmps-10Hz"),
    pytest.param(DamperParams(), SineStroke(10.0, peak_velocity_mps=1.0, cycles=2.0), id="1mps-cavitating"),
    pytest.param(GAS_5BAR, SineStroke(10.0, peak_velocity_mps=0.5, cycles=2.0), id="5bar-cavitating"),
    pytest.param(AIR, SineStroke(5.0, peak_velocity_mps=0.1, cycles=2.0), id="5pct-air"),
]


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
@pytest.mark.parametrize("params,stroke", CASES)
def test_energy_closes_over_a_cycle(params, stroke, fidelity):
    """Rig work = dissipation + change of stored energy, over the settled second cycle."""
    r = run_rig(Damper(params, fidelity), stroke, dt_s=5e-5)
    period = 1.0 / stroke.frequency_hz
    balance = r.energy_balance(period, 2 * period)
    assert balance.work_in_j > 0
    assert all(v >= -1e-9 for v in balance.dissipated_j.values()), balance.dissipated_j
    # measured residuals are below 0.01 %; the issue asks for 1 %
    assert abs(balance.relative_residual) < 0.01, (balance.residual_j, balance.dissipated_j)


def test_energy_balance_would_see_a_missing_term():
    r = run_rig(Damper(), SineStroke(5.0, peak_velocity_mps=0.1, cycles=2.0), dt_s=5e-5)
    balance = r.energy_balance(0.2, 0.4)
    ports = balance.dissipated_j["ports"]
    assert ports > 0.05 * balance.dissipated_total_j  # dropping it would break the 1 % closure


@pytest.mark.parametrize("mode", ["fixed", "adaptive"])
@pytest.mark.parametrize("fidelity", ["full", "reduced"])
@pytest.mark.parametrize("params,stroke", CASES)
def test_fluid_volume_bookkeeping_closes(params, stroke, fidelity, mode):
    r = run_rig(Damper(params, fidelity), stroke, dt_s=5e-5, mode=mode)
    vb = r.volume_balance()
    swept = float(np.sum(np.abs(np.diff(r.inputs[:, 0])))) * params.rod_side_area_m2
    # each chamber: volume taken up by compression (or lost to a vapour cavity) = net inflow
    assert vb["stored_r"] == pytest.approx(vb["net_inflow_r"], abs=1e-3 * swept)
    assert vb["stored_h"] == pytest.approx(vb["net_inflow_h"], abs=1e-3 * swept)
    # whole damper: internal flows cancel; stored volume = gas growth - rod volume pushed in (+ the
    # walls' kappa p dV of mass-conserving continuity). The bookkeeping's trapezoid on the output
    # grid matches one fixed step per sample (measured <= 2e-7 of the swept volume);
    # error-controlled steps that split a sample leave it up to 1.5e-5 (1 m/s, 10 Hz, cavitating)
    assert vb["stored_total"] == pytest.approx(vb["gas_minus_rod"] + vb["swept_at_pressure"],
                                               abs=(1e-5 if mode == "fixed" else 5e-5) * swept)


def _gas_volume_creep(params: DamperParams, stroke: SineStroke) -> tuple[float, float]:
    """Mean change of the gas volume per cycle [m^3] after two settling cycles, and the
    dissipated work per cycle [J], of ``stroke`` at a tight tolerance."""
    r = run_rig(Damper(params), stroke, dt_s=1e-4, rtol=1e-5)
    per = int(round(1.0 / (stroke.frequency_hz * 1e-4)))
    v_g = r.column("state_v_g")[::per]
    cycles = len(v_g) - 1
    work = r.energy_balance(2.0 / stroke.frequency_hz, cycles / stroke.frequency_hz).dissipated_total_j
    return float(np.mean(np.diff(v_g)[2:])), work / (cycles - 2)


@pytest.mark.parametrize("stroke", [SineStroke(5.0, peak_velocity_mps=0.5, cycles=8.0),
                                    SineStroke(10.0, peak_velocity_mps=1.0, cycles=8.0)], ids=["5Hz", "10Hz-cavitating"])
def test_oil_is_conserved_cycle_after_cycle(stroke):
    """Mass-conserving continuity keeps the floating piston where it was, cycle after cycle; the
    thesis's volume form loses W / beta_eff of oil per cycle (beta_eff = 1/kappa: oil and tube),
    W the work dissipated, so its gas volume creeps by that much (docs/model.md, "Mass-conserving continuity")."""
    volume_form = dataclasses.replace(DamperParams(), fluid=dataclasses.replace(DamperParams().fluid,
                                                                                continuity="volume"))
    creep_volume, work = _gas_volume_creep(volume_form, stroke)
    kappa = Damper().packed[model.I_KAPPA]  # 1/beta_l + 1/beta_c
    assert Damper(volume_form).packed[model.I_KAPPA] == 0.0
    assert creep_volume == pytest.approx(work * kappa, rel=0.05)
    creep_mass, _ = _gas_volume_creep(DamperParams(), stroke)
    assert abs(creep_mass) < 1e-3 * creep_volume


def test_cavity_collapses_and_its_volume_is_accounted():
    r = run_rig(Damper(GAS_5BAR), SineStroke(10.0, peak_velocity_mps=0.5, cycles=2.0), dt_s=5e-5)
    cavity = r.column("cavity_r")
    assert cavity.max() > 1e-6
    # the vapour pocket refills before the rod side can build pressure again
    refilled = np.argmax((cavity[1:] == 0) & (cavity[:-1] > 0)) + 1
    assert r.column("p_r")[refilled - 1] == 0.0
    assert r.column("p_r")[refilled + 20] > 0.0


def _cycle_end_gas_volumes(params: DamperParams, stroke: SineStroke, fidelity: str) -> np.ndarray:
    """The gas volume [m^3] at the end of each cycle of ``stroke`` at the solver's defaults."""
    r = run_rig(Damper(params, fidelity), stroke)
    ends = [int(np.argmin(np.abs(r.t_s - k / stroke.frequency_hz))) for k in range(1, int(stroke.cycles) + 1)]
    return r.column("state_v_g")[ends]


@settings(max_examples=6, deadline=None, derandomize=True)
@given(air=st.floats(min_value=2e-4, max_value=1e-2), fidelity=st.sampled_from(["full", "reduced"]))
def test_entrained_air_keeps_the_oil_at_the_default_tolerance(air, fidelity):
    """With entrained air, a chamber near the vapour pressure is so compliant that the default
    pressure tolerance alone let the solver lose oil: at 0.06 % air, 1.5 m/s and 10 Hz (rod side
    near the vapour pressure each rebound) the gas volume crept by 0.3 cm^3 per cycle and, on a
    heavy car over a rough road, by ~50 cm^3 per violent cycle until the head side ran dry. The
    error control measures the chamber states by the oil volume they stand for
    (``model.weigh_chamber_errors``): the floating piston then comes back to where it was."""
    params = dataclasses.replace(DamperParams(), fluid=FluidParams(entrained_air_fraction=air))
    v_g = _cycle_end_gas_volumes(params, SineStroke(10.0, peak_velocity_mps=1.5, cycles=6.0), fidelity)
    # over the 5 cycles, measured at 0.02-1 % air: |creep| <= 1.5e-9 m^3; without the weights 1.4e-7 to 6.5e-6
    assert abs(v_g[-1] - v_g[1]) < 1e-8, np.diff(v_g)


def test_air_free_error_weights_are_one():
    """Without entrained air the chamber errors keep their pressure measure exactly (bit for bit
    the solver before the weights), in oil and in a cavity."""
    p = Damper().packed
    for state in (2e6, 1e3, -5e3):
        err = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
        y = model.initial_state(DamperParams())
        y[0] = y[1] = state
        model.weigh_chamber_errors(y, y, 0.01, p, err)
        assert np.all(err == 1.0)
    aerated = Damper(dataclasses.replace(DamperParams(), fluid=FluidParams(entrained_air_fraction=0.01))).packed
    err = np.ones(8)
    y = model.initial_state(DamperParams())
    y[0] = 2e3  # near the vapour pressure the bubbles make the rod side far softer than oil
    model.weigh_chamber_errors(y, y, 0.0, aerated, err)
    assert err[0] > 100.0 and err[2:].tolist() == [1.0] * 6


@settings(max_examples=60, deadline=None)
@given(state=st.floats(min_value=-2e4, max_value=5e6), air=st.sampled_from([0.0, 1e-3, 0.02, 0.1]),
       x=st.floats(min_value=-0.05, max_value=0.05))
@example(state=-10137.0, air=0.1, x=0.0)  # a cavity under much air: the volume difference below
def test_chamber_oil_is_what_the_continuity_conserves(state, air, x):
    """``model.chamber_oil`` is the integral of the chamber equations: its derivative in a
    chamber's pressure state is that chamber's compliance (oil, air, or a vapour cavity) and in
    the chamber's volume ``1 + kappa P``, so the continuity (Eqs. 2.54-2.55, mass-conserving)
    changes it only by the net inflow, and the env's health guard may read any change as solver
    error."""
    params = dataclasses.replace(DamperParams(), fluid=FluidParams(entrained_air_fraction=air))
    p = Damper(params).packed
    y = model.initial_state(params)
    y[0] = state
    vol_r, _ = model.chamber_volumes(x, y[7], p)
    h = 1e-3 * max(abs(state), 1e3)
    if abs(state - p[model.I_PVAP]) < 2 * h or abs(state - p[model.I_PFLOOR]) < 2 * h:
        return  # a kink of the compliance: the derivative is one-sided there
    up, down = y.copy(), y.copy()
    up[0], down[0] = state + h, state - h
    d_state = (model.chamber_oil(up, x, p) - model.chamber_oil(down, x, p)) / (2 * h)
    compliance = model._chamber(state, vol_r, p[model.I_AIR_R], p[model.I_CCAV_R], p)[2]
    assert d_state == pytest.approx(compliance, rel=1e-5)
    # the oil is affine in the volume: a wide difference step has no truncation error, and a narrow
    # one loses digits where the air's term dominates (falsified at 1e-9 x volume: 0.1 air, -10 kPa)
    dv = 1e-6 * vol_r
    oil = [model._chamber_oil(state, vol_r + k * dv, p[model.I_AIR_R], p[model.I_CCAV_R], p) for k in (-1, 1)]
    kappa = 1.0 / p[model.I_BETA_L] + 1.0 / p[model.I_BETA_C]
    assert (oil[1] - oil[0]) / (2 * dv) == pytest.approx(1.0 + kappa * max(state, p[model.I_PVAP]), rel=1e-6)
