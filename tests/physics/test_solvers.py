"""The fast solver against the tight-tolerance reference, the reduced against the full model.

Tolerances (issue: fast vs reference force NRMSE <= 0.5 %, peaks within 1 %): measured at the
default step (2e-4 s) they are 0.07-0.21 % NRMSE and < 0.1 % on the peaks, so the limits
below are the acceptance limits themselves. NRMSE is normalised by the force range.
"""

import numpy as np
import pytest

from shockenv.damper import Damper, DamperParams
from shockenv.rig import DEFAULT_STEP_S, SineStroke, VelocitySeries, run_rig
from shockenv.solvers import SolverError, solve

CASES = [
    pytest.param(SineStroke(5.0, peak_velocity_mps=0.1), id="100mmps-5Hz"),
    pytest.param(SineStroke(10.0, peak_velocity_mps=0.5), id="500mmps-10Hz"),
    pytest.param(SineStroke(10.0, peak_velocity_mps=1.0), id="1mps-10Hz-cavitating"),
]


def nrmse(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)) / (b.max() - b.min()))


@pytest.fixture(scope="module")
def references():
    """Reference runs (Radau, rtol 1e-9), recorded on the fast solver's grid."""
    cache = {}

    def get(fidelity, stroke):
        key = (fidelity, stroke)
        if key not in cache:
            cache[key] = run_rig(Damper(DamperParams(), fidelity), stroke, solver="reference",
                                 dt_s=DEFAULT_STEP_S[fidelity], rtol=1e-9)
        return cache[key]

    return get


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
@pytest.mark.parametrize("stroke", CASES)
def test_fast_matches_reference(references, fidelity, stroke):
    ref = references(fidelity, stroke)
    fast = run_rig(Damper(DamperParams(), fidelity), stroke)
    f_ref, f_fast = ref.column("force_rig"), fast.column("force_rig")
    assert nrmse(f_fast, f_ref) <= 0.005
    assert f_fast.max() == pytest.approx(f_ref.max(), rel=0.01)
    assert f_fast.min() == pytest.approx(f_ref.min(), rel=0.01)


@pytest.mark.parametrize("stroke", CASES)
def test_reduced_agrees_with_full(references, stroke):
    """Quasi-static ports and valves (Sect. 5.4): measured NRMSE 0.03-0.04 % on these strokes
    (0.15 % at 20 Hz), asserted <= 0.5 %."""
    full = references("full", stroke).column("force_rig")
    reduced = references("reduced", stroke).column("force_rig")
    assert nrmse(reduced, full) <= 0.005
    assert reduced.min() == pytest.approx(full.min(), rel=0.01)


def test_fast_solver_converges_at_second_order():
    stroke = SineStroke(10.0, peak_velocity_mps=0.5)
    damper = Damper(DamperParams(), "reduced")
    fine = run_rig(damper, stroke, dt_s=1e-5, mode="fixed").column("force_rig")
    errors = []
    # in the asymptotic range: with the 100 N s/m seal term the reduced model's ~1 kHz floating-
    # piston mode is lightly damped, and 4e-4 s (2.5 steps per period) is not yet in it
    for dt in (2e-4, 1e-4, 5e-5):
        coarse = run_rig(damper, stroke, dt_s=dt, mode="fixed").column("force_rig")
        errors.append(nrmse(coarse, fine[:: int(round(dt / 1e-5))]))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # switches (check valves, blow-off, stiction) cost some order; smooth stretches dominate
    assert np.all(orders > 1.2), (errors, orders)


def test_overlong_stroke_raises_with_time_and_state():
    # 0.5 m at 1 Hz drives the piston through the rod-side chamber (it holds ~0.35 m)
    stroke = SineStroke(0.5, amplitude_m=0.25, cycles=1.0, start="extension")
    with pytest.raises(SolverError, match=r"volume reached zero.* at t = [0-9.]+ s, state: p_r=.*v_g="):
        run_rig(Damper(), stroke, dt_s=1e-3)


def test_reference_reports_failure_too():
    stroke = SineStroke(0.5, amplitude_m=0.25, cycles=1.0, start="extension")
    with pytest.raises(SolverError, match=r"at t = [0-9.]+ s, state: p_r="):
        run_rig(Damper(), stroke, solver="reference", dt_s=1e-2, rtol=1e-6)


def test_velocity_series_input_matches_the_sine():
    stroke = SineStroke(5.0, peak_velocity_mps=0.1)
    t = np.arange(0.0, 0.2 + 1e-12, 2e-4)
    series = VelocitySeries(t, stroke(t)[:, 1])
    a = run_rig(Damper(), stroke).column("force_rig")
    b = run_rig(Damper(), series).column("force_rig")
    assert nrmse(b, a) < 1e-3


def test_solver_arguments_are_checked():
    damper = Damper()
    t = np.array([0.0, 1e-4, 3e-4])
    with pytest.raises(ValueError, match="uniform"):
        solve(damper, t, SineStroke(5.0, peak_velocity_mps=0.1))
    with pytest.raises(ValueError, match="solver = 'euler'"):
        solve(damper, np.arange(3) * 1e-4, SineStroke(5.0, peak_velocity_mps=0.1), solver="euler")
    with pytest.raises(ValueError, match="method = 'RK45'"):
        solve(damper, np.arange(3) * 1e-4, SineStroke(5.0, peak_velocity_mps=0.1), solver="reference",
              method="RK45")
    with pytest.raises(ValueError, match="dt_s"):
        run_rig(damper, SineStroke(5.0, peak_velocity_mps=0.1), dt_s=-1.0)
    with pytest.raises(ValueError, match="command"):
        run_rig(damper, SineStroke(5.0, peak_velocity_mps=0.1), command=np.array([1.0, np.nan, 0.0, 0.0]))
