"""Accuracy of the fast solver at its default settings against the tight reference (issue 11).

Prints, each against scipy's Radau at rtol 1e-9 on the same equations:

* rig (``run_rig``, default solver settings): force NRMSE and peak error on sine strokes
  1-20 Hz up to 1 m/s and at 75 Hz +-5 mm, the accepted / rejected steps per rig second, and
  the energy residual of each run (cavitating ones included);
* env (``MonoShockEnv`` at its default config): the damper force of the env kernel's quarter
  car on ISO 8608 roads A-D at 10-30 m/s, passive valves, against Radau on the same car +
  damper ODE and the same road samples (``CarSystem``);
* with ``--fixed-sweep``: the fixed-step mode's error on the dyno cases (0.1 m/s 5 Hz and
  0.5 m/s 10 Hz) over a range of steps, the measurement behind ``MAX_FIXED_STEP_S``.

    python scripts/bench_accuracy.py              # rig + env (~15 min of Radau)
    python scripts/bench_accuracy.py --quick      # fewer cases, shorter roads
    python scripts/bench_accuracy.py --fixed-sweep
    python scripts/bench_accuracy.py --jacobian-reuse 8   # both parts with Jacobian reuse
    python scripts/bench_accuracy.py --no-rig --override physics_step_s=5e-4   # the env at other settings
    python scripts/bench_accuracy.py --invariants --jacobian-reuse 16   # closures only (~1 min)

``--jacobian-reuse N`` runs the rig and the env with up to N steps on one factorised iteration
matrix (``run_rig(jacobian_reuse=N)``, ``EnvConfig.solver_jacobian_reuse``); the rig's ``LU/s``
column counts the factorisations either way. ``--invariants`` prints instead the closures of the
rig (output every 5e-5 s) that tests/physics/test_invariants.py and test_mount.py bound: the
energy residual over the settled cycle and the whole damper's volume bookkeeping, plain and with
a mount bushing, in both fidelities.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from shockenv.damper import Damper, DamperParams, model as dm  # noqa: E402
from shockenv.envs import EnvConfig, kernel as kn  # noqa: E402
from shockenv.envs.config import make_config  # noqa: E402
from shockenv.envs.monoshock import MonoShockEnv  # noqa: E402
from shockenv.rig import SineStroke, run_rig  # noqa: E402
from shockenv.solvers import MAX_FIXED_STEP_S, SolverError, reference  # noqa: E402
from shockenv.vehicle import quarter_car as qc  # noqa: E402

REF_RTOL = 1e-9
SINES = [SineStroke(1.0, peak_velocity_mps=0.1), SineStroke(5.0, peak_velocity_mps=0.1),
         SineStroke(5.0, peak_velocity_mps=0.5), SineStroke(10.0, peak_velocity_mps=0.5),
         SineStroke(10.0, peak_velocity_mps=1.0), SineStroke(20.0, peak_velocity_mps=0.1),
         SineStroke(20.0, peak_velocity_mps=0.5), SineStroke(20.0, peak_velocity_mps=1.0)]
HIGH = SineStroke(75.0, amplitude_m=0.005)
DYNO = [SineStroke(5.0, peak_velocity_mps=0.1), SineStroke(10.0, peak_velocity_mps=0.5)]
ROADS = [("A", 30.0), ("B", 20.0), ("B", 30.0), ("C", 10.0), ("C", 20.0), ("C", 30.0), ("D", 10.0),
         ("D", 20.0)]


def nrmse(a: np.ndarray, b: np.ndarray) -> float:
    """Root-mean-square error of ``a`` against ``b``, over ``b``'s range."""
    return float(np.sqrt(np.mean((a - b) ** 2)) / (b.max() - b.min()))


def peak_error(a: np.ndarray, b: np.ndarray) -> float:
    """Largest relative error of the maximum and the minimum."""
    return float(max(abs(a.max() / b.max() - 1.0), abs(a.min() / b.min() - 1.0)))


class CarSystem:
    """The env's quarter car with its damper as a system for ``reference.solve``: the same
    compiled right-hand side (``quarter_car.car_rhs_full`` / ``_reduced``) as the env kernel,
    its inputs the road samples linear in between, the floating piston loaded by the wheel's
    acceleration (Eq. 2.151)."""

    def __init__(self, env: MonoShockEnv) -> None:
        core = env._core
        cfg = core.config
        self.damper = Damper(cfg.damper, cfg.fidelity)
        self.full = self.damper.full
        self.params = cfg.damper
        self.packed = core.p
        self.damper_packed = core.p[qc.N_VEHICLE:]
        self.rhs = qc.car_rhs_full if self.full else qc.car_rhs_reduced
        self.n_states = core.n_states
        self.fp_index = qc.N_CAR + self.damper.fp_index
        self.head_index = qc.N_CAR + 1
        self.state_scales = np.concatenate([kn.CAR_STATE_SCALES, self.damper.state_scales])
        self.state_names = ("z_s", "zdot_s", "z_u", "zdot_u") + self.damper.state_names
        self.y0 = core.y0.copy()
        self._f = np.zeros(self.n_states)
        self._jac = np.zeros((self.n_states, self.n_states))
        self.road = core.roads[0].copy()
        self.h = core.h
        self.u = np.zeros(4)

    def initial_state(self) -> np.ndarray:
        return self.y0.copy()

    def inputs(self, t: np.ndarray) -> np.ndarray:
        k = np.asarray(t, dtype=float) / self.h
        grid = np.arange(self.road.shape[0])
        return np.stack([np.interp(k, grid, self.road[:, 0]), np.interp(k, grid, self.road[:, 1])], axis=-1)

    def tube_acceleration(self, t: float, y: np.ndarray) -> float:
        self.rhs(y, self.inputs(np.array([t]))[0], self.packed, self.u, self._f, self._jac, False)
        return float(self._f[3])


def env_case(road_class: str, speed_mps: float, duration_s: float, seed: int = 1, overrides: tuple[str, ...] = (),
             **config) -> dict:
    """The env kernel's damper force on one road against the Radau reference of the same car
    (``overrides``: dotted ``key=value`` strings, then ``config``, on the default EnvConfig)."""
    env = MonoShockEnv(make_config(overrides=list(overrides)), overrides=config or None)
    env.reset(seed=seed, options={"road_class": road_class, "speed_mps": speed_mps, "road_seed": seed})
    core = env._core
    action = 2.0 * core.nominal_normalised() - 1.0
    n_steps = int(round(duration_s * core.config.control_rate_hz))
    ys = [core.ys[0].copy()]
    for _ in range(n_steps):
        env.step(action.astype(np.float32))
        ys.append(core.ys[0].copy())
    ys = np.array(ys)
    system = CarSystem(env)
    kn._command(core.cs[0], core.cmd_map, system.u)
    t = np.arange(n_steps + 1) * core.n_sub * core.h
    ref = reference.solve(system, t, system.inputs, system.u, None, SolverError, rtol=REF_RTOL)
    pd = system.damper_packed

    def force(states: np.ndarray) -> np.ndarray:
        return np.array([dm.rod_force(s[qc.N_CAR], s[qc.N_CAR + 1], s[1] - s[3], pd)[0] for s in states])

    f_env, f_ref = force(ys), force(ref)
    return {"case": f"ISO {road_class}, {speed_mps:g} m/s, {duration_s:g} s", "nrmse": nrmse(f_env, f_ref),
            "peak": peak_error(f_env, f_ref), "range_n": float(f_ref.max() - f_ref.min())}


def rig_case(stroke: SineStroke, fidelity: str = "full", **options) -> dict:
    """Default fast solver against the reference on one stroke, with counts and energy residual."""
    damper = Damper(DamperParams(), fidelity)
    counts = np.zeros(3, dtype=np.int64)
    fast = run_rig(damper, stroke, counts=counts, **options) if options.get("mode") != "fixed" else \
        run_rig(damper, stroke, **options)
    dt = fast.t_s[1] - fast.t_s[0]
    ref = run_rig(damper, stroke, solver="reference", dt_s=dt, rtol=REF_RTOL)
    f, fr = fast.column("force_rig"), ref.column("force_rig")
    return {"case": stroke.label if hasattr(stroke, "label") else str(stroke), "nrmse": nrmse(f, fr),
            "peak": peak_error(f, fr), "steps_per_s": counts[0] / stroke.duration_s,
            "rejected_per_s": counts[1] / stroke.duration_s, "lu_per_s": counts[2] / stroke.duration_s,
            "energy": fast.energy_balance().relative_residual,
            "cavitates": bool(fast.column("cavity_r").max() > 0 or fast.column("cavity_h").max() > 0)}


INVARIANT_STROKES = [SineStroke(5.0, peak_velocity_mps=0.1, cycles=2.0),
                     SineStroke(10.0, peak_velocity_mps=0.5, cycles=2.0),
                     SineStroke(10.0, peak_velocity_mps=1.0, cycles=2.0)]


def invariants(reuse: int) -> None:
    """Energy residual and volume bookkeeping of the rig, the cases of the invariant tests."""
    import dataclasses

    from shockenv.damper.params import GasParams, MountParams

    base = DamperParams()
    cases = [(s.label, base, s) for s in INVARIANT_STROKES]
    cases.append(("5 bar gas, 500 mm/s, 10 Hz", dataclasses.replace(base, gas=GasParams(pressure_pa=5e5)),
                  INVARIANT_STROKES[1]))
    print(f"rig closures, Jacobian reuse {reuse} (output every 5e-5 s; bars: energy 1e-2, with a mount 1e-3, "
          f"volume 5e-5 of the swept volume)")
    for fidelity in ("full", "reduced"):
        for name, params, stroke in cases:
            r = run_rig(Damper(params, fidelity), stroke, dt_s=5e-5, jacobian_reuse=reuse)
            period = 1.0 / stroke.frequency_hz
            energy = r.energy_balance(period, 2 * period).relative_residual
            vb = r.volume_balance()
            swept = float(np.sum(np.abs(np.diff(r.inputs[:, 0])))) * params.rod_side_area_m2
            volume = (vb["stored_total"] - vb["gas_minus_rod"] - vb["swept_at_pressure"]) / swept
            print(f"  {fidelity:8s} {name:34s} energy {energy:+.2e}   volume {volume:+.2e}")
        for k in (1e5, 4e5, 2e6):
            params = dataclasses.replace(base, mount=MountParams(stiffness_npm=k, damping_nspm=100.0))
            r = run_rig(Damper(params, fidelity), INVARIANT_STROKES[1], dt_s=5e-5, jacobian_reuse=reuse)
            print(f"  {fidelity:8s} {f'mount {k:.0e} N/m, 500 mm/s, 10 Hz':34s} energy "
                  f"{r.energy_balance(0.1, 0.2).relative_residual:+.2e}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer cases and shorter roads")
    ap.add_argument("--fixed-sweep", action="store_true", help="fixed-step error on the dyno cases instead")
    ap.add_argument("--no-env", action="store_true", help="rig cases only")
    ap.add_argument("--no-rig", action="store_true", help="env cases only")
    ap.add_argument("--invariants", action="store_true", help="the rig's energy and volume closures instead")
    ap.add_argument("--jacobian-reuse", type=int, default=0, metavar="N",
                    help="steps that may reuse one factorised iteration matrix (default 0: a fresh one every step)")
    ap.add_argument("--override", action="append", default=[], metavar="KEY=VALUE",
                    help="EnvConfig override for the env cases (repeatable), e.g. physics_step_s=5e-4")
    args = ap.parse_args(argv)
    reuse = args.jacobian_reuse
    if args.invariants:
        invariants(reuse)
        return 0
    if args.fixed_sweep:
        print(f"fixed-step ROS2 on the dyno cases, force NRMSE / peak error (bound now {MAX_FIXED_STEP_S})")
        import shockenv.solvers as solvers
        bound = dict(solvers.MAX_FIXED_STEP_S)
        for fidelity in ("full", "reduced"):
            solvers.MAX_FIXED_STEP_S[fidelity] = 1.0  # measure past the bound
            for dt in (2.5e-4, 4e-4, 5e-4, 6.25e-4, 7.5e-4, 8e-4, 1e-3):
                row = [rig_case(s, fidelity, mode="fixed", dt_s=dt) for s in DYNO]
                print(f"  {fidelity:8s} h = {dt:8.3g} s: " + "   ".join(
                    f"{r['case']}: {r['nrmse']:7.2%} / {r['peak']:6.2%}" for r in row))
            solvers.MAX_FIXED_STEP_S[fidelity] = bound[fidelity]
        return 0
    if not args.no_rig:
        print(f"rig, default fast solver (error-controlled ROS2, Jacobian reuse {reuse}) vs Radau rtol 1e-9")
        print(f"  {'stroke':28s} {'NRMSE':>7s} {'peak':>7s} {'steps/s':>8s} {'rej/s':>7s} {'LU/s':>7s} "
              f"{'energy res.':>11s}")
        for stroke in (SINES[1::2] if args.quick else SINES) + [HIGH]:
            r = rig_case(stroke, jacobian_reuse=reuse)
            print(f"  {r['case']:28s} {r['nrmse']:7.3%} {r['peak']:7.3%} {r['steps_per_s']:8.0f} "
                  f"{r['rejected_per_s']:7.0f} {r['lu_per_s']:7.0f} {r['energy']:11.2e}"
                  f"{'  (cavitates)' if r['cavitates'] else ''}")
    if not args.no_env:
        duration = 0.25 if args.quick else 0.5
        print(f"env kernel (default EnvConfig: full fidelity, adaptive, rtol {EnvConfig().solver_rtol:g}, Jacobian "
              f"reuse {reuse}; overrides {args.override or 'none'}), damper force vs Radau rtol 1e-9 on the same car "
              f"and road, passive valves")
        config = {"solver_jacobian_reuse": reuse} if reuse else {}
        for road_class, speed in (ROADS[::3] if args.quick else ROADS):
            r = env_case(road_class, speed, duration, overrides=tuple(args.override), **config)
            print(f"  {r['case']:28s} NRMSE {r['nrmse']:7.3%}  peak {r['peak']:7.3%}  (range {r['range_n']:.0f} N)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
