"""The ten behaviours of thesis chapter 3 that the default parameter set must reproduce (docs/model.md).

Runs use the fast solver at 1e-4 s (its force error against the reference is below 0.1 %
there, tests/physics/test_solvers.py). Hysteresis is measured on the settled second cycle:
``mean_loop_width`` is the mean force gap between the accelerating and decelerating
branches of a half-cycle over a band of speeds, ``zero_speed_gap`` the gap at zero speed
(between the two turning points). Each tolerance is stated where it is used; the thesis
gives trends and approximate timings, so the bounds bracket its figures generously while
still failing if the mechanism were missing.
"""

import dataclasses
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from shockenv.config import load_config
from shockenv.damper import Damper, DamperParams
from shockenv.rig import SineStroke, mean_loop_width, run_rig, zero_speed_gap

ROOT = Path(__file__).resolve().parents[2]
DT = 1e-4


def variant(name: str) -> DamperParams:
    return load_config(DamperParams, ROOT / f"configs/damper/variants/{name}.yaml")


def with_valves(params: DamperParams, **changes) -> DamperParams:
    return dataclasses.replace(params, rebound_valve=dataclasses.replace(params.rebound_valve, **changes),
                               compression_valve=dataclasses.replace(params.compression_valve, **changes))


@lru_cache(maxsize=None)
def run(params: DamperParams, v_max: float, freq: float, cycles: float = 2.0, fidelity: str = "full",
        dt: float = DT):
    return run_rig(Damper(params, fidelity), SineStroke(freq, peak_velocity_mps=v_max, cycles=cycles), dt_s=dt)


def width(result, lo, hi, component="force_rig"):
    return float(np.mean([mean_loop_width(result, lo, hi, d, component=component) for d in ("rebound", "compression")]))


def nrmse(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)) / (b.max() - b.min()))


BASE = DamperParams()


# 1 ---------------------------------------------------------------------------------------
def test_1_static_force_is_nearly_200_n_compressive():
    force = run(BASE, 0.1, 5.0, 1.0).column("force_rig")
    assert -205.0 < force[0] < -190.0  # Sect. 3.2.1: "nearly 200 N" holding the rod in


# 2 ---------------------------------------------------------------------------------------
class TestExampleCase5Hz:
    """Sect. 3.2.1: 100 mm/s at 5 Hz from rest, compression first."""

    @pytest.fixture(scope="class")
    @classmethod
    def r(cls):
        return run(BASE, 0.1, 5.0, 1.0)

    def test_compression_check_valve_delays_port_flow_a_few_ms(self, r):
        t_open = r.t_s[np.argmax(r.column("q_port_c") > 0)]
        assert 1e-3 <= t_open <= 5e-3  # thesis: open by 0.002 s

    def test_blow_off_opens_during_the_stroke(self, r):
        for col, t_mid in (("blowoff_open_c", 0.05), ("blowoff_open_r", 0.15)):
            open_t = r.t_s[r.column(col) > 0]
            assert open_t.size > 0
            # thesis: compression blow-off opens ~0.030 s, closes ~0.068 s (rebound: +0.1 s)
            assert t_mid - 0.03 < open_t[0] < t_mid - 0.012
            assert t_mid + 0.012 < open_t[-1] < t_mid + 0.03

    def test_blow_off_flattens_the_force(self, r):
        nobo = run(with_valves(BASE, blow_off_pressure_pa=50e6), 0.1, 5.0, 1.0)
        peak, peak_nobo = -r.column("force_rig").min(), -nobo.column("force_rig").min()
        assert peak < peak_nobo - 20.0

    def test_floating_piston_sticks_first(self, r):
        stuck = r.column("fp_stuck") > 0
        t_slide = r.t_s[np.argmax(~stuck)]
        assert 2e-3 <= t_slide <= 15e-3  # thesis: sticks for the first 0.004 s
        assert np.all(r.column("v_fp")[r.t_s < t_slide] == 0.0)

    def test_leakage_is_tiny_next_to_orifice_flows(self, r):
        port = np.maximum(r.column("q_port_c"), r.column("q_port_r"))
        assert np.abs(r.column("q_leak")).max() < 0.01 * port.max()

    def test_bleed_flow_follows_port_flow(self, r):
        t, c = r.t_s, r.column
        settled = (c("check_open_c") > 0) & (c("blowoff_open_c") == 0) & (t > 5e-3)
        gap = np.abs(c("q_bleed_c")[settled] - c("q_port_c")[settled])
        assert gap.max() < 0.01 * c("q_port_c").max()  # "nearly identical" (Fig. 3.3)


# 3 ---------------------------------------------------------------------------------------
def test_3_blow_off_onset_near_80_mm_per_s():
    r = run(BASE, 0.1, 5.0, 1.0)
    v_open = abs(r.column("v")[np.argmax(r.column("blowoff_open_c") > 0)])
    assert 0.075 <= v_open <= 0.095  # docs/model.md: ~85 mm/s in this run; thesis ~80 mm/s


def test_3_hysteresis_collapses_once_the_blow_off_opens():
    # 200 mm/s at 5 Hz: above the onset the loop is far narrower than with the valve kept shut
    with_bo = width(run(BASE, 0.2, 5.0), 0.45, 0.95)
    without = width(run(with_valves(BASE, blow_off_pressure_pa=50e6), 0.2, 5.0), 0.45, 0.95)
    assert with_bo < 0.5 * without


# 4 ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("v_max", [0.05, 0.1])
def test_4_hysteresis_grows_with_frequency_away_from_zero_speed(v_max):
    freqs = (1.0, 5.0, 10.0, 20.0)
    damping = [width(run(BASE, v_max, f), 0.3, 0.9, "force_damping") for f in freqs]
    assert np.all(np.diff(damping) > 0), damping  # Figs. 3.11-3.17, the A_r(P_r - P_h) component


def test_4_total_force_hysteresis_grows_from_5_to_20_hz():
    total = [width(run(BASE, 0.1, f), 0.3, 0.9) for f in (5.0, 10.0, 20.0)]
    assert np.all(np.diff(total) > 0), total


@pytest.mark.parametrize("v_max", [0.05, 0.1])
def test_4_near_zero_speed_hysteresis_is_largest_at_1_hz(v_max):
    gaps = {f: zero_speed_gap(run(BASE, v_max, f)) for f in (1.0, 5.0, 10.0, 20.0)}
    assert max(gaps, key=gaps.get) == 1.0, gaps  # the larger stroke compresses the gas more


# 5 ---------------------------------------------------------------------------------------
def test_5_entrained_air_adds_hysteresis():
    widths = [width(run(p, 0.1, 5.0), 0.01, 0.99)
              for p in (BASE, variant("entrained_air_5pct"), variant("entrained_air_10pct"))]
    assert widths[0] < widths[1] < widths[2], widths
    assert widths[1] > 1.5 * widths[0]  # measured ~2.3x


# 6 ---------------------------------------------------------------------------------------
def test_6_no_check_valve_preload_shrinks_zero_speed_hysteresis():
    base = zero_speed_gap(run(BASE, 0.1, 5.0))
    free = zero_speed_gap(run(variant("no_check_preload"), 0.1, 5.0))
    assert free < 0.5 * base, (base, free)  # measured 106 N -> 15 N (floating-piston friction remains)
    damping = zero_speed_gap(run(variant("no_check_preload"), 0.1, 5.0), component="force_damping")
    assert damping < 0.1 * zero_speed_gap(run(BASE, 0.1, 5.0), component="force_damping")


# 7 ---------------------------------------------------------------------------------------
def test_7_low_gas_pressure_cavitates_the_rod_side():
    at_20 = run(BASE, 0.5, 10.0, 1.0)
    at_5 = run(variant("gas_5bar"), 0.5, 10.0, 1.0)
    vapour = BASE.fluid.vapour_pressure_pa
    assert at_20.column("p_r").min() > 0.3e6  # docs/model.md: stays near 0.6 MPa
    assert at_20.column("cavity_r").max() == 0.0
    assert at_5.column("p_r").min() == vapour
    assert at_5.column("cavity_r").max() > 0.0


# 8 ---------------------------------------------------------------------------------------
def test_8_extreme_stroke_cavitates_even_at_20_bar():
    r = run_rig(Damper(BASE), SineStroke(75.0, amplitude_m=0.005, cycles=2.0), dt_s=2.5e-5)
    assert r.stroke.v_max == pytest.approx(2.356, abs=1e-3)
    assert r.column("p_r").min() == BASE.fluid.vapour_pressure_pa
    assert r.column("cavity_r").max() > 0.0


# 9 ---------------------------------------------------------------------------------------
def test_9_double_floating_piston_friction_adds_hysteresis_near_zero_speed():
    base, double = run(BASE, 0.1, 5.0), run(variant("double_fp_friction"), 0.1, 5.0)
    assert zero_speed_gap(double) > zero_speed_gap(base) + 5.0  # measured +11 N
    assert width(double, 0.01, 0.2) > width(base, 0.01, 0.2) + 5.0


# 10 --------------------------------------------------------------------------------------
@pytest.mark.parametrize("freq", [1.0, 5.0, 10.0, 20.0])
def test_10_fluid_inertia_and_laminar_cd_are_negligible(freq):
    full = run(BASE, 0.1, freq, 1.0).column("force_rig")
    # no port inertia (nor valve compliance): the quasi-static reduced model
    no_inertia = run(BASE, 0.1, freq, 1.0, "reduced").column("force_rig")
    assert nrmse(no_inertia, full) < 0.01
    # no laminar regime: Cd = Cd_ult at every Reynolds number in bleed and blow-off orifices
    turbulent = with_valves(BASE, laminar_coefficient_slit=1e3, laminar_coefficient_round=1e3)
    assert nrmse(run(turbulent, 0.1, freq, 1.0).column("force_rig"), full) < 0.01
