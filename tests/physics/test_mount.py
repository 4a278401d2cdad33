"""The mount bushing in series with the rod (``MountParams``, issue 14) against its analytic limits:
a very stiff mount is the rigid damper, a held stroke deflects it by the force over its stiffness,
in the linear regime the strut is the series (Maxwell) combination of mount and damper, and the
energy balance closes with the mount's dissipation and spring energy; off, the thesis model's
bytes are those it had before the mount existed."""

from __future__ import annotations

import dataclasses
import hashlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shockenv.config import apply_overrides
from shockenv.damper import Damper, DamperParams, model
from shockenv.damper.params import MountParams, PistonParams, PortParams, RodSealParams
from shockenv.rig import SineStroke, VelocitySeries, run_rig

FIDELITIES = ["full", "reduced"]


def mounted(params: DamperParams, k: float, c: float = 100.0) -> DamperParams:
    return dataclasses.replace(params, mount=MountParams(stiffness_npm=k, damping_nspm=c))


def fundamental(result, f_hz: float, cycles: int) -> complex:
    """Complex force/velocity ratio at the stroke frequency over the last ``cycles`` cycles (N s/m)."""
    t = result.t_s
    m = t >= t[-1] - cycles / f_hz - 1e-9
    w = 2 * np.pi * f_hz
    basis = np.column_stack([np.ones(m.sum()), np.cos(w * t[m]), np.sin(w * t[m])])
    cf = np.linalg.lstsq(basis, result.column("force_rig")[m], rcond=None)[0]
    cv = np.linalg.lstsq(basis, result.inputs[m, 1], rcond=None)[0]
    return (cf[1] - 1j * cf[2]) / (cv[1] - 1j * cv[2])


def test_off_in_the_thesis_and_production_sets_adds_no_state():
    from shockenv.config import load_config
    from shockenv.resources import config_file

    for name in ("thesis_monotube", "production_suv_front"):
        params = load_config(DamperParams, config_file("damper", name))
        assert params.mount.rigid
        for fid in FIDELITIES:
            d = Damper(params, fid)
            assert not d.mounted and d.n_states == (8 if fid == "full" else 4)
            assert d.rhs is (model.full_rhs if fid == "full" else model.reduced_rhs)
            assert d.packed[model.I_MOUNT_K] == 0.0


#: sha256 (first 16 hex digits) of the rig states of the thesis set, recorded at commit 459a6cb,
#: before the mount and the thermal state existed (the same runs as below; /tmp/h1-hash.py of the
#: issue-14 work). Off, both elements must leave these bytes alone.
#: The model then had the thesis's volume continuity, so the runs below select it
#: (``FluidParams.continuity = "volume"``; the default conserves the oil's mass, docs/model.md,
#: "Mass-conserving continuity").
#: The reduced model's two were recorded again when ``model.chain_flow`` came to take its last
#: Newton step (issue 11: one flow evaluation less per call; its flows moved by <= 1e-11 of
#: themselves, tests/unit/test_damper_model.py) and were 0e526507058b2159 and 720b4b21e75ae58f.
#: All four were recorded again when ``fast.lu_solve`` came to solve column by column (the same
#: arithmetic in another order: states within 1.5e-14 of their range, forces within 1.2e-12 N of
#: those bytes, measured against them); they were 16dd2e749d6c48c2, c7662ff4e68c117a,
#: 6076d07f91a08aaa and 35ff9d1eb4cd8372.
#: All four again when the kernels came to compile with LLVM's ``contract`` and ``arcp`` flags
#: (``shockenv._jit.FASTMATH``: fused multiply-adds, divisions as reciprocal products): states
#: within 2.7e-14 of their range, forces within 1.3e-12 N of those bytes, measured against
#: them; they were 430208f88cf4debd, d943917637f6def7, 9750cb25261c8a5a and 7c3685feef055136.
#: All four again when the iteration matrix came to be factorised without pivoting, its diagonal
#: as one multiply-add (``fast.factor_iteration_matrix``): states within 7.7e-15 of their range,
#: forces within 9.1e-13 N of those bytes, measured against them; they were b37fbe27e72df989,
#: 19fe63ffa5368563, a043f1cd4e3a2866 and f5fdfd021d6c6714.
RIG_BYTES = {("full", "adaptive"): "79a95bb88c649fbd", ("full", "fixed"): "e583c67339df2d00",
             ("reduced", "adaptive"): "8e60b0a748b3f978", ("reduced", "fixed"): "72f5772a6a136307"}
#: the error control's tolerance all the adaptive runs here were recorded at (the default until
#: it became 2e-2): they pin the model, so they keep the tolerance they were recorded with
RECORDED_RTOL = 1e-2
VOLUME_CONTINUITY = dataclasses.replace(DamperParams(), fluid=dataclasses.replace(DamperParams().fluid,
                                                                                continuity="volume"))


@pytest.mark.parametrize("fidelity", FIDELITIES)
@pytest.mark.parametrize("mode", ["adaptive", "fixed"])
def test_thesis_rig_run_is_bit_for_bit_what_it_was(fidelity, mode):
    options = {"mode": mode, "rtol": RECORDED_RTOL} if mode == "adaptive" else {"mode": mode}
    r = run_rig(Damper(VOLUME_CONTINUITY, fidelity), SineStroke(frequency_hz=10.0, peak_velocity_mps=0.5, cycles=1),
                **options)
    digest = hashlib.sha256(np.ascontiguousarray(r.states).tobytes()).hexdigest()[:16]
    assert digest == RIG_BYTES[(fidelity, mode)]


#: the env episodes below (observations, rewards), recorded at the commit that added this file
#: on a machine where the rig bytes above still matched 459a6cb. The env's own bytes were pinned
#: like the rig's (and matched 459a6cb on earlier machines) until a new machine (an AMD EPYC,
#: numpy's X86_V3 level) gave other last bits for the same code while the rig bytes held; so the
#: env is compared to within 1e-6 of each row's scale, as the shipped policies' re-drives are:
#: far below any model change (the mass-conserving continuity moved forces by 0.15 %).
ENV_EPISODES = Path(__file__).resolve().parents[1] / "data" / "thesis_env_episode.npz"


@pytest.mark.parametrize("fidelity", FIDELITIES)
@pytest.mark.parametrize("mode", ["adaptive", "fixed"])
def test_thesis_env_episode_is_what_it_was(fidelity, mode):
    import gymnasium as gym

    env = gym.make("MonoShock-v0", fidelity=fidelity, episode_duration_s=0.25,
                   overrides=[f"solver_mode={mode}", f"solver_rtol={RECORDED_RTOL}", "damper.fluid.continuity=volume"])
    env.reset(seed=5)
    obs, rewards = [], []
    for _ in range(50):
        o, r, *_ = env.step(np.full(env.action_space.shape, 0.3, dtype=env.action_space.dtype))
        obs.append(np.asarray(o, dtype=np.float64))
        rewards.append(float(r))
    env.close()
    with np.load(ENV_EPISODES) as ref:
        want_obs, want_rewards = ref[f"{fidelity}_{mode}_obs"], ref[f"{fidelity}_{mode}_reward"]
    scale = np.maximum(np.abs(want_obs).max(axis=0), 1e-12)
    assert np.all(np.abs(np.array(obs) - want_obs) <= 1e-6 * scale), np.max(np.abs(np.array(obs) - want_obs) / scale)
    np.testing.assert_allclose(rewards, want_rewards, rtol=1e-6, atol=1e-6 * np.abs(want_rewards).max())


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_a_very_stiff_mount_is_the_rigid_damper(fidelity):
    """k = 1e10 N/m: the deflection is ~0.14 um, the force that of the rigid damper within the
    solver's tolerance (measured 0.033 N full, 0.027 N reduced, of a 1.6 kN peak at rtol 1e-4)."""
    stroke = SineStroke(frequency_hz=5.0, peak_velocity_mps=0.5, cycles=2)
    rigid = run_rig(Damper(DamperParams(), fidelity), stroke, rtol=1e-4)
    stiff = run_rig(Damper(mounted(DamperParams(), 1e10), fidelity), stroke, rtol=1e-4)
    f0, f1 = rigid.column("force_rig"), stiff.column("force_rig")
    assert np.max(np.abs(f1 - f0)) < 1e-3 * np.max(np.abs(f0))
    # the deflection is the force change over the stiffness (~0.14 um here)
    assert np.max(np.abs(stiff.column("state_delta_mount"))) < 1.01 * np.max(np.abs(f1 - f1[0])) / 1e10


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_held_stroke_deflects_the_mount_by_force_over_stiffness(fidelity):
    """Compress by 20 mm and hold: once at rest the mount carries the damper's (gas) force change
    from rest, ``delta = (F_rig - F_rig,rest) / k`` (tension +), and the damper itself sits at the
    strut stroke less the deflection. Without check-valve preloads: with them, the damper locks
    below ~45 N (only the piston gap leaks, ~1.7e6 N s/m) and the mount creeps for ~10 s."""
    k = 2e5
    t = np.array([0.0, 0.2, 0.21, 1.0])
    v = np.array([-0.1, -0.1, 0.0, 0.0])
    free = PortParams(check_valve_preload_pa=0.0)
    params = dataclasses.replace(mounted(DamperParams(), k, 50.0), rebound_port=free, compression_port=free)
    r = run_rig(Damper(params, fidelity), VelocitySeries(t, v))
    f = r.column("force_rig")
    delta = r.column("state_delta_mount")
    assert abs(r.column("v_damper")[-1]) < 1e-6
    f_rest = -model.static_rod_force(params)  # the rig force at rest (the stroke starts at -0.1 m/s)
    assert delta[-1] == pytest.approx((f[-1] - f_rest) / k, rel=1e-6)
    assert delta[-1] < -1e-5  # compressed: the gas force grew with the rod pushed in
    assert r.column("x_damper")[-1] == pytest.approx(r.inputs[-1, 0] - delta[-1], rel=1e-12)


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_force_balance_holds_at_every_sample_with_the_seal(fidelity):
    """The force through the mount equals the damper's: ``k delta + c d(delta)/dt = F_rig - F_rig,0``,
    with the rod seal's Coulomb level making the balance nonlinear (Newton iterations)."""
    k, c = 4e5, 80.0
    params = dataclasses.replace(mounted(DamperParams(), k, c), rod_seal=RodSealParams(coulomb_friction_n=40.0))
    r = run_rig(Damper(params, fidelity), SineStroke(frequency_hz=8.0, peak_velocity_mps=0.3, cycles=1))
    f = r.column("force_rig")
    rate = r.inputs[:, 1] - r.column("v_damper")
    balance = k * r.column("state_delta_mount") + c * rate - (f + model.static_rod_force(params))
    assert np.max(np.abs(balance)) < 1e-7 * np.max(np.abs(f))


@pytest.mark.parametrize("fidelity", FIDELITIES)
@pytest.mark.parametrize("f_hz", [3.0, 10.0, 30.0])
def test_linear_regime_is_the_series_maxwell_combination(fidelity, f_hz):
    """In a linear regime the strut's impedance is the series combination of the mount
    ``Z_m = c + k / (i w)`` and the damper's own linearised ``Z_d`` (measured rigid):
    ``Z = Z_m Z_d / (Z_m + Z_d)``. Linear damper: a wide piston gap (150 um) whose laminar leakage
    carries the flow while the check valves stay shut (pressure drop below their preload) and the
    floating piston holds; 5 mm/s. Measured at 10 Hz: |Z| 3498.9 vs 3496.7 N s/m, phase -39.46
    vs -39.50 deg (|Z_d| 4553 N s/m, -6.5 deg)."""
    base = dataclasses.replace(DamperParams(), piston=PistonParams(radial_gap_m=150e-6))
    k, c = 4e5, 100.0
    stroke = SineStroke(frequency_hz=f_hz, peak_velocity_mps=0.005, cycles=8)
    rigid = run_rig(Damper(base, fidelity), stroke, rtol=1e-4)
    assert rigid.column("check_open_r").max() == 0.0 and rigid.column("check_open_c").max() == 0.0
    z_d = fundamental(rigid, f_hz, 4)
    # linear: half the amplitude, the same impedance
    half = run_rig(Damper(base, fidelity), dataclasses.replace(stroke, peak_velocity_mps=0.0025), rtol=1e-4)
    assert abs(fundamental(half, f_hz, 4) / z_d - 1.0) < 2e-3
    z_m = c + k / (1j * 2 * np.pi * f_hz)
    expected = z_m * z_d / (z_m + z_d)
    got = fundamental(run_rig(Damper(mounted(base, k, c), fidelity), stroke, rtol=1e-4), f_hz, 4)
    assert abs(expected / z_d - 1.0) > 0.05  # the mount matters at this frequency
    assert abs(got) == pytest.approx(abs(expected), rel=5e-3)
    assert np.degrees(np.angle(got)) == pytest.approx(np.degrees(np.angle(expected)), abs=0.3)


@pytest.mark.parametrize("fidelity", FIDELITIES)
@pytest.mark.parametrize("k", [1e5, 4e5, 2e6])
def test_energy_closes_with_the_mount(fidelity, k):
    """Rig work on the strut = damper dissipation + the mount's damping + change of stored energy
    (the damper's and the mount spring's), over the settled second cycle."""
    stroke = SineStroke(10.0, peak_velocity_mps=0.5, cycles=2.0)
    r = run_rig(Damper(mounted(DamperParams(), k), fidelity), stroke, dt_s=5e-5)
    b = r.energy_balance(0.1, 0.2)
    assert b.dissipated_j["mount"] > 0.0 and "mount" in b.stored_change_j
    assert abs(b.relative_residual) < 1e-3, (b.residual_j, b.dissipated_j, b.stored_change_j)
    # the mount's damping dissipates c |d(delta)/dt|^2: leaving it out breaks the balance
    assert abs(b.dissipated_j["mount"]) > 10 * abs(b.residual_j)


@settings(max_examples=200, deadline=None)
@given(s_r=st.floats(1e5, 6e6), s_h=st.floats(1e5, 6e6), delta=st.floats(-5e-3, 5e-3), v=st.floats(-2.0, 2.0),
       k=st.floats(1e4, 1e8), c=st.floats(1.0, 5e3), fc=st.sampled_from([0.0, 20.0, 200.0]))
def test_stroke_rate_solves_the_force_balance(s_r, s_h, delta, v, k, c, fc):
    """``mount_stroke_rate`` returns the unique root of the force balance, and its partials match
    finite differences."""
    params = dataclasses.replace(mounted(DamperParams(), k, c), rod_seal=RodSealParams(coulomb_friction_n=fc))
    p = model.pack(params)
    vd, dr, dh, dd, dv = model.mount_stroke_rate(s_r, s_h, delta, v, p)
    f = model.rod_force(s_r, s_h, vd, p)[0]
    residual = k * delta + c * (v - vd) + f - p[model.I_MOUNT_F0]
    assert abs(residual) <= 1e-9 * (abs(f) + abs(k * delta) + 1.0)
    for i, partial in enumerate((dr, dh, dd, dv)):
        h = 1e-8 / max(abs(partial), 1e-12)  # moves v_d by ~1e-8 m/s, well inside the seal's knee
        args = [s_r, s_h, delta, v]
        args[i] += h
        up = model.mount_stroke_rate(*args, p)[0]
        args[i] -= 2 * h
        down = model.mount_stroke_rate(*args, p)[0]
        assert (up - down) / (2 * h) == pytest.approx(partial, rel=1e-4, abs=1e-13 * (abs(vd) + 1.0) / h)


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_mounted_jacobian_matches_finite_differences(fidelity):
    """The chain rule through ``v_d`` (chamber rows and the deflection row) against central
    differences; the deflection's small effect on the chamber volumes is left out of the
    Jacobian (a W-method approximation), so the deflection column is compared loosely."""
    d = Damper(mounted(DamperParams(), 4e5), fidelity)
    y = d.initial_state()
    y[0], y[1], y[-1] = 2.3e6, 1.9e6, -4e-4
    inp = np.array([-0.01, 0.3, 5.0])
    f, jac = d.derivative(y, inp)
    scales = d.state_scales
    for j in (0, 1, d.n_states - 1):
        h = 1e-6 * scales[j]
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        col = (d.derivative(yp, inp)[0] - d.derivative(ym, inp)[0]) / (2 * h)
        rtol = 1e-2 if j == d.n_states - 1 else 1e-4
        for i in (0, 1, d.n_states - 1):
            assert col[i] == pytest.approx(jac[i, j], rel=rtol, abs=1e-6 * abs(f[i]) / scales[j]), (i, j)


def test_mount_keys_map_through_the_strict_config_and_set():
    params = apply_overrides(DamperParams(), ["mount.stiffness_npm=4e5", "mount.damping_nspm=150"])
    assert params.mount == MountParams(stiffness_npm=4e5, damping_nspm=150.0)
    from shockenv.envs.config import make_config

    cfg = make_config(overrides=["damper.mount.stiffness_npm=3e5"])
    assert cfg.damper.mount.stiffness_npm == 3e5
    with pytest.raises(Exception, match="stiffness_npm"):
        apply_overrides(DamperParams(), ["mount.stiffness_npm=-1"])
    with pytest.raises(Exception, match="stiffnes_npm"):
        apply_overrides(DamperParams(), ["mount.stiffnes_npm=4e5"])
    with pytest.raises(ValueError, match="damping_nspm"):
        MountParams(stiffness_npm=4e5, damping_nspm=0.0)


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_mount_in_the_quarter_car(fidelity):
    """In the env: a very stiff mount gives the rigid car's forces, a soft one changes them, and
    the reported force is the one through the mount (the kernel's strut force)."""
    from shockenv.envs import MonoShockEnv

    forces = {}
    for name, overrides in (("rigid", []), ("stiff", ["damper.mount.stiffness_npm=1e10"]),
                            ("soft", ["damper.mount.stiffness_npm=1e5"])):
        env = MonoShockEnv(fidelity=fidelity, episode_duration_s=0.5, overrides=overrides)
        env.reset(seed=4)
        f = []
        for _ in range(100):
            *_, info = env.step(np.full(env.action_space.shape, 0.5))
            f.append(info["damper_force_n"])
        forces[name] = np.array(f)
        env.close()
    scale = np.max(np.abs(forces["rigid"] - forces["rigid"].mean()))
    assert np.max(np.abs(forces["stiff"] - forces["rigid"])) < 2e-2 * scale
    assert np.max(np.abs(forces["soft"] - forces["rigid"])) > 5e-2 * scale


def test_production_variant_with_mount_and_thermal_runs_on_the_dyno():
    """configs/damper/variants/production_suv_front_mounted.yaml: both elements on, the rig records
    the deflection and the temperature, and its energy still closes."""
    from shockenv.config import load_config
    from shockenv.resources import config_dir

    params = load_config(DamperParams, config_dir("damper") / "variants" / "production_suv_front_mounted.yaml")
    assert params.mount.stiffness_npm == 4e5 and params.thermal.enabled
    r = run_rig(Damper(params, "reduced"), SineStroke(frequency_hz=5.0, peak_velocity_mps=0.5, cycles=2))
    assert r.oil_temperature_c[-1] > r.oil_temperature_c[0]
    assert np.max(np.abs(r.column("state_delta_mount"))) > 1e-4
    assert abs(r.energy_balance(0.2, 0.4).relative_residual) < 2e-3


def test_dyno_command_takes_the_mount_and_thermal_keys(tmp_path, monkeypatch):
    """``shockenv dyno --set mount.stiffness_npm=... --set thermal....``: the CSV gains the mount's
    deflection, the damper's own stroke rate and the oil temperature."""
    import csv

    from shockenv.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["dyno", "--cycles", "0.5", "--quiet", "--set", "mount.stiffness_npm=4e5",
                 "--set", "fluid.temperature_c=25", "--set", "thermal.heat_capacity_jpk=100"]) == 0
    with open(tmp_path / "dyno.csv", newline="") as fh:
        header = next(csv.reader(fh))
    for name in ("state_delta_mount [m]", "v_damper [m/s]", "oil_temperature [degC]", "force_rig [N]"):
        assert name in header
