"""Solver v2 (issue 11): no silent spike at any accepted step, error control vs the reference,
the Jacobian through valve events, physical projections.

Dyno cases: 0.1 m/s at 5 Hz and 0.5 m/s at 10 Hz from rest (Sect. 3.2.1). Every step and
tolerance the configuration accepts must keep them within 2 % force NRMSE of the Radau
reference, or refuse / raise; above ``MAX_FIXED_STEP_S`` a fixed step is refused.
"""

import dataclasses
import importlib.util
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from shockenv.damper import Damper, DamperParams, model
from shockenv.envs.config import SOLVER_RTOL_RANGE, EnvConfig
from shockenv.rig import SineStroke, run_rig
from shockenv.envs import kernel as kn
from shockenv.solvers import DEFAULT_RTOL, MAX_FIXED_STEP_S, SolverError, solve
from shockenv.solvers.fast import MAX_JACOBIAN_REUSE

ROOT = Path(__file__).resolve().parents[2]
DYNO = [pytest.param(SineStroke(5.0, peak_velocity_mps=0.1), id="100mmps-5Hz"),
        pytest.param(SineStroke(10.0, peak_velocity_mps=0.5), id="500mmps-10Hz")]
REF_DT = 1e-5  # the reference is recorded on this grid and interpolated onto the tested ones


def nrmse(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)) / (b.max() - b.min()))


@pytest.fixture(scope="module")
def reference():
    cache = {}

    def get(fidelity, stroke, t):
        key = (fidelity, stroke)
        if key not in cache:
            ref = run_rig(Damper(DamperParams(), fidelity), stroke, solver="reference", dt_s=REF_DT, rtol=1e-8)
            cache[key] = (ref.t_s, ref.column("force_rig"))
        return np.interp(t, *cache[key])

    return get


# --- every accepted setting on the dyno cases ----------------------------------------------

def _accepted_fixed_steps(fidelity):
    """The env's accepted fixed steps at its default 200 Hz (whole substeps per control period)
    up to the bound, and the bound itself (the rig takes any step below it; 250 Hz control)."""
    bound = MAX_FIXED_STEP_S[fidelity]
    steps = [5e-3 / n for n in range(1, 60) if 5e-3 / n <= bound * (1 + 1e-9) and 5e-3 / n >= 2e-4]
    return sorted({round(s, 12) for s in steps} | {bound})


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
@pytest.mark.parametrize("stroke", DYNO)
def test_every_accepted_fixed_step_stays_within_two_percent(reference, fidelity, stroke):
    damper = Damper(DamperParams(), fidelity)
    steps = _accepted_fixed_steps(fidelity)
    assert len(steps) >= 10 and max(steps) == MAX_FIXED_STEP_S[fidelity]
    for dt in steps:
        r = run_rig(damper, stroke, dt_s=dt, mode="fixed")
        f = r.column("force_rig")
        ref = reference(fidelity, stroke, r.t_s)
        err = nrmse(f, ref)
        assert err <= 0.02, (fidelity, dt, err)
        # no spike: the extremes stay within 2 % of the truth's
        assert f.max() == pytest.approx(ref.max(), rel=0.02) and f.min() == pytest.approx(ref.min(), rel=0.02)


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
@pytest.mark.parametrize("stroke", DYNO)
@pytest.mark.parametrize("rtol", sorted({DEFAULT_RTOL, *SOLVER_RTOL_RANGE}))
@pytest.mark.parametrize("reuse", [0, 8, MAX_JACOBIAN_REUSE])
def test_every_accepted_tolerance_stays_within_two_percent(reference, fidelity, stroke, rtol, reuse):
    """... and every accepted Jacobian reuse: a stale iteration matrix may not cost accuracy."""
    damper = Damper(DamperParams(), fidelity)
    for dt in (2e-4, 1e-3):  # the rig's default output spacing and the env's largest physics step
        r = run_rig(damper, stroke, dt_s=dt, rtol=rtol, jacobian_reuse=reuse)
        err = nrmse(r.column("force_rig"), reference(fidelity, stroke, r.t_s))
        assert err <= 0.02, (fidelity, dt, rtol, reuse, err)


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
@pytest.mark.parametrize("stroke", DYNO)
def test_the_rigs_tightest_tolerance_runs_and_matches_the_reference(reference, fidelity, stroke):
    """At rtol 1e-8 (``fast_tolerances``' least) the rig raised "the step fell below its minimum"
    at a blow-off valve opening or closing: the valve chamber's compliance jumps there, so does
    the rate, and a crossing step's estimate is its size times the jump. The smallest step
    (1e-9 s) now crosses and is counted; measured 4.3e-6 force NRMSE against Radau."""
    counts = np.zeros(4, dtype=np.int64)
    r = run_rig(Damper(DamperParams(), fidelity), stroke, dt_s=1e-3, rtol=1e-8, counts=counts)
    assert nrmse(r.column("force_rig"), reference(fidelity, stroke, r.t_s)) <= 1e-4
    assert 0 < counts[3] < 1e-3 * counts[0], counts  # a few crossings at the minimum, not a habit


def _rate_jump_system():
    """``y' = -1`` above ``y = 0.5`` and ``-0.2`` below: the rate jumps at the switch (as at a
    blow-off valve), each side is linear in time, so ROS2 is exact on either side and only the
    step across the switch errs: by at most its size times the jump."""
    from numba import njit

    @njit
    def rhs(y, inp, p, u, f, jac, want_jac):
        f[0] = -1.0 if y[0] > 0.5 else -0.2
        if want_jac:
            jac[0, 0] = 0.0
        return 0

    @njit
    def project(y_old, y):
        pass

    @njit
    def branches(y, p, u):
        return 1 if y[0] > 0.5 else 0

    @njit
    def weigh(y, y_new, inp, p, err):
        pass

    return rhs, project, branches, weigh


def test_a_jump_in_the_rate_is_crossed_at_the_smallest_step():
    from shockenv.solvers import fast

    rhs, project, branches, weigh = _rate_jump_system()
    tol = fast.tolerances(1e-12, np.array([1e-12]), h_max_s=1.0)  # no step above 1e-9 s meets it
    h_min = tol[fast.T_HMIN]
    y, z = np.array([1.0]), np.zeros(1)
    w_state = np.zeros(fast.N_W_STATE)
    fast.reset_w_state(w_state, False)
    st, _, n_acc, n_rej, n_lu, n_min = fast.ros2_interval(
        rhs, project, branches, weigh, y, 1.0, z, z, z, z, np.zeros(1), np.zeros((1, 1)), np.zeros((1, 1)),
        np.zeros(1, dtype=np.int64), np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1), tol, 0.1,
        w_state)
    assert st == fast.OK
    # the crossing, taken at the minimum: one step, or two if the first one's stage alone crossed
    assert 1 <= n_min <= 2 and n_lu == n_acc + n_rej
    # the exact solution crosses at t = 0.5 and ends at 0.5 - 0.2 * 0.5; each step at the minimum
    # errs by at most its size times the jump
    assert abs(y[0] - 0.4) <= n_min * h_min * (1.0 - 0.2) * (1.0 + 1e-6) + 1e-15


def test_the_env_runs_at_its_tightest_tolerance():
    """The env at ``solver_rtol`` 1e-6 (the least it accepts) raised "the error control needed a
    step below its minimum" at the seventh control step of this episode (a blow-off valve opening,
    ``test_a_jump_in_the_rate_is_crossed_at_the_smallest_step``); it now runs and agrees with 1e-5."""
    import gymnasium as gym

    forces, at_min = {}, 0
    for rtol in (SOLVER_RTOL_RANGE[0], 1e-5):
        env = gym.make("MonoShock-v0", overrides=[f"solver_rtol={rtol}"])
        env.reset(seed=0)
        f = []
        for a in np.random.default_rng(0).uniform(-1.0, 1.0, (30, 2)).astype(np.float32):
            *_, info = env.step(a)
            f.append(info["damper_force_n"])
            if rtol == SOLVER_RTOL_RANGE[0]:
                at_min += info["solver_steps_at_minimum"]
        forces[rtol] = np.array(f)
        env.close()
    assert at_min > 0
    # measured 0.071 N at most, over a force range of 832 N (mostly the 1e-5 run's own error)
    assert np.max(np.abs(forces[SOLVER_RTOL_RANGE[0]] - forces[1e-5])) <= 0.2  # N


@settings(max_examples=12, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(log_rtol=st.floats(np.log10(SOLVER_RTOL_RANGE[0]), np.log10(SOLVER_RTOL_RANGE[1])),
       fidelity=st.sampled_from(["full", "reduced"]), road=st.sampled_from("ABCDEFGH"),
       speed=st.floats(5.0, 40.0), seed=st.integers(0, 2**16))
def test_every_accepted_tolerance_runs_on_any_road(log_rtol, fidelity, road, speed, seed):
    """Bang-bang valve commands for 50 ms: no accepted tolerance raises, the observations stay
    finite (before the smallest step was taken, tolerances under ~1e-5 raised on most roads)."""
    import gymnasium as gym

    rtol = min(max(10.0 ** log_rtol, SOLVER_RTOL_RANGE[0]), SOLVER_RTOL_RANGE[1])  # 10 ** log10(2e-2) > 2e-2
    env = gym.make("MonoShock-v0", fidelity=fidelity, overrides=[f"solver_rtol={rtol!r}"])
    obs, _ = env.reset(seed=seed, options={"road_class": road, "speed_mps": speed})
    signs = np.random.default_rng(seed).choice([-1.0, 1.0], (10, 2)).astype(np.float32)
    for a in signs:
        obs, reward, *_, info = env.step(a)
        assert np.isfinite(obs).all() and np.isfinite(reward) and info["solver_steps_at_minimum"] >= 0
    env.close()


def test_unsafe_fixed_steps_are_refused():
    stroke = SineStroke(5.0, peak_velocity_mps=0.1)
    too_big = 2.0 * MAX_FIXED_STEP_S["full"]
    with pytest.raises(ValueError, match="at most"):
        run_rig(Damper(), stroke, dt_s=too_big, mode="fixed")
    with pytest.raises(ValueError, match=r"physics_step_s = 0.0005: must be at most 0.0004 s with solver_mode 'fixed'"):
        EnvConfig(physics_step_s=5e-4, solver_mode="fixed")  # 1.1 % NRMSE but a 4 % peak error
    EnvConfig(physics_step_s=1e-3)  # error-controlled: any physics step the env accepts
    EnvConfig(physics_step_s=2.5e-4, solver_mode="fixed")
    EnvConfig(physics_step_s=4e-4, control_rate_hz=250.0, solver_mode="fixed")
    with pytest.raises(ValueError, match="solver_rtol"):
        EnvConfig(solver_rtol=0.1)
    with pytest.raises(ValueError, match="solver_mode"):
        EnvConfig(solver_mode="explicit")
    with pytest.raises(ValueError, match="mode = 'rk4'"):
        run_rig(Damper(), stroke, mode="rk4")


def test_error_controlled_rig_matches_reference_where_fixed_steps_fail():
    """At 75 Hz +-5 mm (2.36 m/s, cavitating) the default fixed step of 2.5e-4 s misses the 2 %
    bar (measured 3.6 % NRMSE, 4.4 % on the peaks); the error-controlled solver meets it at the same
    output spacing (0.04 %)."""
    stroke = SineStroke(75.0, amplitude_m=0.005)
    damper = Damper()
    ref = run_rig(damper, stroke, solver="reference", dt_s=2.5e-4, rtol=1e-8).column("force_rig")
    counts = np.zeros(2, dtype=np.int64)
    f = run_rig(damper, stroke, dt_s=2.5e-4, counts=counts).column("force_rig")
    assert nrmse(f, ref) <= 0.02
    assert f.max() == pytest.approx(ref.max(), rel=0.02)
    assert counts[0] > stroke.duration_s / 2.5e-4  # it did subdivide


def test_error_control_converges_with_tolerance():
    stroke = SineStroke(20.0, peak_velocity_mps=0.5)
    damper = Damper()
    ref = run_rig(damper, stroke, solver="reference", dt_s=2.5e-4, rtol=1e-8).column("force_rig")
    errs = [nrmse(run_rig(damper, stroke, dt_s=2.5e-4, rtol=r).column("force_rig"), ref) for r in (1e-2, 1e-4)]
    assert errs[0] <= 0.005
    assert errs[1] < 0.5 * errs[0]


# --- the env kernel's car against Radau on the same car ODE --------------------------------

def _bench_accuracy():
    """The accuracy script as a module. It pins NUMBA_NUM_THREADS=1 for its own runs: the test
    session's environment is restored, or numba would reload its configuration mid-session and
    refuse the changed thread count."""
    spec = importlib.util.spec_from_file_location("bench_accuracy", ROOT / "scripts" / "bench_accuracy.py")
    mod = importlib.util.module_from_spec(spec)
    saved = dict(os.environ)
    try:
        spec.loader.exec_module(mod)
    finally:
        os.environ.clear()
        os.environ.update(saved)
    return mod


@pytest.mark.parametrize("reuse", [0, MAX_JACOBIAN_REUSE])
def test_env_kernel_matches_reference_on_a_road(reuse):
    """Default env (adaptive, rtol 2e-2) on ISO C at 20 m/s for 0.1 s against Radau (rtol 1e-9)
    on the same quarter car + damper and road samples; measured 0.057 % force NRMSE (0.07 % at rtol 1e-2).
    With the most Jacobian reuse the config accepts, the same bar."""
    r = _bench_accuracy().env_case("C", 20.0, 0.1, **({"solver_jacobian_reuse": reuse} if reuse else {}))
    assert r["nrmse"] <= 0.005, r
    assert r["peak"] <= 0.01, r


# --- Jacobian reuse -----------------------------------------------------------------------------

@pytest.mark.parametrize("fidelity", ["full", "reduced"])
def test_jacobian_reuse_saves_factorisations_not_steps(fidelity):
    """Without reuse every trial step factorises its iteration matrix; with it most steps of a
    dyno stroke reuse one (same step size, same branches) and take about as many steps."""
    damper = Damper(DamperParams(), fidelity)
    stroke = SineStroke(10.0, peak_velocity_mps=0.5)
    fresh, reused = np.zeros(3, dtype=np.int64), np.zeros(3, dtype=np.int64)
    run_rig(damper, stroke, dt_s=1e-3, counts=fresh)
    run_rig(damper, stroke, dt_s=1e-3, counts=reused, jacobian_reuse=8)
    assert fresh[2] == fresh[0] + fresh[1]
    assert reused[2] < 0.7 * (reused[0] + reused[1]), reused
    assert reused[0] == pytest.approx(fresh[0], rel=0.15), (fresh, reused)


def test_jacobian_reuse_zero_is_the_fresh_jacobian_solver():
    """``jacobian_reuse=0`` is the solver without reuse, bit for bit; a reusing run differs."""
    damper = Damper()
    stroke = SineStroke(10.0, peak_velocity_mps=0.5)
    f0 = run_rig(damper, stroke).column("force_rig")
    assert np.array_equal(run_rig(damper, stroke, jacobian_reuse=0).column("force_rig"), f0)
    assert not np.array_equal(run_rig(damper, stroke, jacobian_reuse=8).column("force_rig"), f0)


def test_jacobian_reuse_is_checked():
    stroke = SineStroke(5.0, peak_velocity_mps=0.1)
    for bad in (-1, MAX_JACOBIAN_REUSE + 1, 2.0, True):
        with pytest.raises(ValueError, match=rf"EnvConfig.solver_jacobian_reuse = {bad!r}: must be a whole number"):
            EnvConfig(solver_jacobian_reuse=bad)
        with pytest.raises(ValueError, match=rf"jacobian_reuse = {bad!r}: must be a whole number"):
            run_rig(Damper(), stroke, jacobian_reuse=bad)
    with pytest.raises(ValueError, match="solver_jacobian_reuse = 4: must be 0 with solver_mode 'fixed'"):
        EnvConfig(solver_jacobian_reuse=4, solver_mode="fixed")
    with pytest.raises(ValueError, match="jacobian_reuse = 4: must be 0 with mode 'fixed'"):
        run_rig(Damper(), stroke, mode="fixed", jacobian_reuse=4)
    with pytest.raises(ValueError, match="counts = .*: must be an int64 array of 2, 3 or 4 entries"):
        run_rig(Damper(), stroke, counts=np.zeros(5, dtype=np.int64))
    assert EnvConfig(solver_jacobian_reuse=np.int64(8)).solver_jacobian_reuse == 8


# --- a rejected step's retry ------------------------------------------------------------------

@pytest.mark.parametrize("fidelity", ["full", "reduced"])
def test_a_retried_step_reuses_the_first_stage_exactly(fidelity):
    """A retry after a rejection starts from the same state and inputs, so ``ros2_trial`` may take
    the first stage's rate and Jacobian from the failed trial (``have_jac``): the retry must give
    bit for bit what a fresh trial gives, and ``f``/``jac`` must hold the rate at (y, inp0).
    States from a 1 m/s, 10 Hz stroke (check valves, blow-off and cavitation switching)."""
    from shockenv.solvers import fast, fast_tolerances, solve_fast

    damper = Damper(DamperParams(), fidelity)
    t = np.arange(0.0, 0.1, 2.5e-4)
    w = 2 * np.pi * 10.0
    inputs = np.stack([np.sin(w * t) / w, np.cos(w * t), -w * np.sin(w * t)], axis=1)
    u = damper.nominal_command()
    states = solve_fast(damper, t, inputs, u)
    tol = fast_tolerances(damper, DEFAULT_RTOL)
    n = damper.n_states

    def trial(ws, y, h, inp0, inp1, have_jac):
        st, err = fast.ros2_trial(damper.rhs, damper.project, model.damper_weigh, y, h, inp0, inp1, damper.packed, u,
                                  ws.f, ws.jac, ws.w, ws.piv, ws.k1, ws.k2, ws.ytmp, tol, have_jac)
        return st, err, ws.ytmp.copy()

    checked = 0
    for k in range(0, t.size - 1, 7):
        y, inp0, inp1 = states[k].copy(), inputs[k], inputs[k + 1]
        reused, fresh = fast.Workspace(n), fast.Workspace(n)
        st, _, _ = trial(reused, y, 2.5e-4, inp0, inp1, False)
        if st != fast.OK:
            continue
        f0, jac0 = np.zeros(n), np.zeros((n, n))
        assert damper.rhs(y, inp0, damper.packed, u, f0, jac0, True) == fast.OK
        assert np.array_equal(reused.f, f0) and np.array_equal(reused.jac, jac0), k
        half = 0.5 * (inp0 + inp1)
        again = trial(reused, y, 1.25e-4, inp0, half, True)
        assert again[0] == fast.OK
        first = trial(fresh, y, 1.25e-4, inp0, half, False)
        assert again[1] == first[1] and np.array_equal(again[2], first[2]), k
        checked += 1
    assert checked >= 50


# --- the Jacobian through valve events -----------------------------------------------------

def _one_sided(damper, y, inp, j, sign):
    h = sign * 1e-7 * max(abs(y[j]), damper.state_scales[j])
    yp = y.copy()
    yp[j] += h
    return (damper.derivative(yp, inp)[0] - damper.derivative(y, inp)[0]) / h


def _close(a, b, rtol=1e-4):
    scale = np.abs(a) + np.abs(b)
    big = scale > 1e-9 * scale.max()
    return np.all(np.abs(a - b)[big] <= rtol * scale[big]), a, b


@pytest.mark.parametrize("i_q", [2, 3])
def test_jacobian_of_an_opening_check_valve_is_the_open_branch(i_q):
    """A shut check valve whose driving pressure is positive opens in this step: its Jacobian
    column is the derivative on the open side (the flow feeding both chambers and the disk
    valve), not the closed branch's zeros (issue 11: the cause of the +-6.5 kN spikes)."""
    damper = Damper()
    y = model.initial_state(DamperParams())
    if i_q == 2:
        y[0] += 2e5  # rod side above head side by more than the 0.05 MPa preload: rebound opens
    else:
        y[1] += 2e5
    inp = np.array([0.0, 0.0, 0.0])
    _, jac = damper.derivative(y, inp)
    fd = _one_sided(damper, y, inp, i_q, +1.0)
    assert np.abs(jac[:, i_q]).max() > 0.0
    ok, a, b = _close(jac[:, i_q], fd)
    assert ok, (a, b)
    # its own row: the flow accelerates under the driving pressure
    f = damper.derivative(y, inp)[0]
    assert f[i_q] > 0.0


def test_jacobian_of_a_shut_check_valve_held_closed_is_zero():
    damper = Damper()
    y = model.initial_state(DamperParams())  # no pressure difference: both valves held shut
    _, jac = damper.derivative(y, np.zeros(3))
    assert np.all(jac[:, 2] == 0.0) and np.all(jac[:, 3] == 0.0)
    assert np.all(jac[2, :] == 0.0) and np.all(jac[3, :] == 0.0)


@pytest.mark.parametrize("side", [-1.0, 1.0], ids=["below", "above"])
def test_jacobian_on_either_side_of_blow_off(side):
    damper = Damper()
    p_bo = DamperParams().rebound_valve.blow_off_pressure_pa
    y = np.array([2.3e6, 2.0e6, 1.5e-5, 0.0, p_bo * (1.0 + side * 1e-3), 10.0, 0.012, 4.95e-5])
    inp = np.array([0.004, 0.08, 3.0])
    _, jac = damper.derivative(y, inp)
    for sign in (-1.0, 1.0):  # the step stays on one side: both one-sided differences agree
        ok, a, b = _close(jac[:, 4], _one_sided(damper, y, inp, 4, sign), rtol=1e-3)
        assert ok, (a, b)


def test_jacobian_at_floating_piston_breakaway():
    """A stuck piston whose load exceeds the static friction breaks away in the load's
    direction: the Jacobian column of v_fp is the sliding law's derivative on that side."""
    params = DamperParams()
    damper = Damper(params)
    y = model.initial_state(params)
    y[7] *= 1.02  # gas expanded: its pressure drops, the load pushes the piston towards the gas
    inp = np.zeros(3)
    load = model.fp_load(y[7], y[1], 0.0, damper.packed)
    assert abs(load) > params.floating_piston.static_friction_n
    _, jac = damper.derivative(y, inp)
    fd = _one_sided(damper, y, inp, 6, np.sign(load))
    assert jac[6, 6] == pytest.approx(fd[6], rel=1e-3)


# --- projections ------------------------------------------------------------------------------

@pytest.mark.parametrize("mode", ["adaptive", "fixed"])
def test_valve_pressures_never_negative_and_gas_volume_positive(mode):
    stroke = SineStroke(10.0, peak_velocity_mps=1.0)  # cavitates the rod side
    dt = 2.5e-4
    states = solve(Damper(), np.arange(int(round(stroke.duration_s / dt)) + 1) * dt, stroke, mode=mode)
    assert states[:, 4].min() >= 0.0 and states[:, 5].min() >= 0.0
    assert states[:, 7].min() > 0.0
    assert states[:, 0].min() < 0.0  # the cavity opened (the case does exercise the clamp)


def test_seal_term_default_removes_chatter():
    """100 N s/m (docs/model.md): the ~1 kHz floating-piston line in the force at 0.1 m/s, 5 Hz
    stays at the level of a heavily damped seal (measured 0.13 N against 0.11 N at 300 N s/m
    and 2.5 N without the term)."""
    stroke = SineStroke(5.0, peak_velocity_mps=0.1, cycles=2)
    dt = 2e-5

    def line(viscous):
        base = DamperParams()
        params = dataclasses.replace(base, floating_piston=dataclasses.replace(base.floating_piston,
                                                                               viscous_friction_nspm=viscous))
        f = run_rig(Damper(params), stroke, dt_s=dt, rtol=1e-3).column("force_rig")
        x = f[f.size // 2:] - f[f.size // 2:].mean()
        spec = np.abs(np.fft.rfft(x * np.hanning(x.size))) * 4 / x.size
        fr = np.fft.rfftfreq(x.size, dt)
        return spec[(fr > 600) & (fr < 3000)].max()

    assert DamperParams().floating_piston.viscous_friction_nspm == 100.0
    default, none = line(100.0), line(0.0)
    assert none > 1.0  # the chatter is there without the term
    assert default < 0.2


AERATED_HEAVY = dict(sprung_mass=1.05, tyre_stiffness=1.03, gas_charge=0.77, valve_wear=0.97,
                     entrained_air_fraction=0.00056)


def _aerated_heavy_car_on_class_d(fidelity: str, overrides=()):
    """The env, at rest on a class D road at 20 m/s with ``AERATED_HEAVY``, and the passive action."""
    from shockenv.envs import MonoShockEnv, make_config
    from shockenv.scenario import CarVariant

    env = MonoShockEnv(config=make_config(None, fidelity=fidelity, episode_duration_s=10.0, overrides=list(overrides)))
    env.reset(seed=0, options={"car": CarVariant(**AERATED_HEAVY), "road_class": "D", "speed_mps": 20.0,
                               "road_seed": 0})
    return env, 2.0 * env.unwrapped._core.nominal_normalised(0) - 1.0


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
def test_an_aerated_heavy_car_on_a_rough_road_keeps_its_oil(fidelity):
    """A car of the training randomisation (5 % heavier, gas charge x0.77, 0.056 % entrained air)
    on a class D road at 20 m/s, passive valves, default solver: each hard rebound takes the rod
    side near the vapour pressure, where the air makes it thousands of times softer than oil.
    Measured by pressure alone, the error control let oil vanish there: the floating piston
    wandered until the gas took 250 cm^3 (the stroke alone moves it between 36 and 55) or the
    head side ran dry. By the oil volume each pressure stands for
    (``model.weigh_chamber_errors``) the gas stays where the stroke puts it."""
    env, passive = _aerated_heavy_car_on_class_d(fidelity)
    core = env.unwrapped._core
    gas, oil = [], []
    truncated = False
    while not truncated:
        _, _, _, truncated, _ = env.step(passive)
        gas.append(core.ys[0, -1])
        oil.append(core.reports[0, kn.R_OIL])
    # measured 35.9-54.5 cm^3 in either fidelity; 249 cm^3 before the weights
    assert max(gas) < 60e-6 and min(gas) > 25e-6, (min(gas), max(gas))
    # measured 1.5e-8 in the episode and 8.4e-9 in one step at the default rtol 2e-2 (9e-10 and
    # 4e-9 at 1e-2): the oil's balance follows the chamber pressures' tolerance
    assert abs(sum(oil)) < 3e-8 and max(map(abs, oil)) < 0.2 * kn.OIL_STEP_LIMIT_M3


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
def test_jacobian_reuse_leaves_an_aerated_car_to_fresh_jacobians(fidelity):
    """With entrained air a reused Jacobian let this car's oil drift 3-5x more (8e-8 and 1e-7 m^3
    over the episode against the 3e-8 bar above), so such a car takes a fresh one every step
    (``model.jacobian_reuse_allowed``): bit for bit the run without reuse. The rig does the same."""
    runs = []
    for overrides in ((), [f"solver_jacobian_reuse={MAX_JACOBIAN_REUSE}"]):
        env, passive = _aerated_heavy_car_on_class_d(fidelity, overrides)
        core = env.unwrapped._core
        states = []
        for _ in range(200):
            env.step(passive)
            states.append(core.ys[0].copy())
        runs.append(np.array(states))
    assert np.array_equal(runs[0], runs[1])
    params = DamperParams()
    aerated = Damper(dataclasses.replace(params, fluid=dataclasses.replace(params.fluid, entrained_air_fraction=5e-4)),
                     fidelity)
    stroke = SineStroke(10.0, peak_velocity_mps=0.5)
    counts = np.zeros(3, dtype=np.int64)
    f = run_rig(aerated, stroke, counts=counts, jacobian_reuse=MAX_JACOBIAN_REUSE).column("force_rig")
    assert np.array_equal(f, run_rig(aerated, stroke).column("force_rig"))
    assert counts[2] == counts[0] + counts[1]


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
def test_fixed_steps_that_lose_oil_raise_before_the_gas_leaves_its_range(fidelity):
    """Fixed steps have no error estimate to reject a step: on the same aerated car they lose oil
    near the vapour pressure (2e-5 m^3 in one control step), and without a guard the gas swelled
    to 390 cm^3 before the head side ran dry and the run raised. The health guard measures the
    chambers' oil after every control step and raises at the first step that changes it by more
    than ``OIL_STEP_LIMIT_M3``, while the gas is still where the stroke puts it."""
    env, passive = _aerated_heavy_car_on_class_d(fidelity, ["solver_mode=fixed"])
    core = env.unwrapped._core
    gas = []
    with pytest.raises(SolverError, match="the chambers' oil changed by .* in one control step"):
        for _ in range(2000):
            env.step(passive)
            gas.append(core.ys[0, -1])
    assert max(gas) < 60e-6
