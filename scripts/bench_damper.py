"""Benchmark the damper solvers: speed, right-hand-side calls and force error.

For each solver (fast ROS2 error-controlled at the default rtol, fast ROS2 at fixed steps,
reference Radau) and fidelity (full, reduced) it prints the simulated rig seconds per wall
second on one core, the right-hand-side calls per rig second, and the force error against the
reference (Radau, rtol 1e-9) on the validation strokes. scripts/bench_accuracy.py checks the
accuracy bar of issue 11 on more strokes and through the env's quarter car.

    python scripts/bench_damper.py            # full benchmark (~1 min)
    python scripts/bench_damper.py --quick    # shorter runs
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # one core; the kernels are serial anyway

import numpy as np  # noqa: E402

from shockenv.damper import Damper, DamperParams  # noqa: E402
from shockenv.rig import DEFAULT_STEP_S, SineStroke, run_rig  # noqa: E402
from shockenv.solvers import DEFAULT_RTOL, MAX_FIXED_STEP_S  # noqa: E402

VALIDATION = [SineStroke(5.0, peak_velocity_mps=0.1), SineStroke(10.0, peak_velocity_mps=0.5),
              SineStroke(10.0, peak_velocity_mps=1.0)]


def nrmse(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)) / (b.max() - b.min()))


def run(quick: bool = False, dt_s: float | None = None) -> list[dict]:
    rows = []
    speed_stroke = SineStroke(5.0, peak_velocity_mps=0.1, cycles=10 if quick else 50)
    for fidelity in ("full", "reduced"):
        damper = Damper(DamperParams(), fidelity)
        dt = DEFAULT_STEP_S[fidelity] if dt_s is None else dt_s
        refs = [run_rig(damper, s, solver="reference", dt_s=dt, rtol=1e-9) for s in VALIDATION]
        for label, opts in ((f"fast (ROS2 rtol={DEFAULT_RTOL:g}, out {dt:g} s)", {}),
                            (f"fast (ROS2 fixed h={min(dt, MAX_FIXED_STEP_S[fidelity]):g} s)",
                             {"mode": "fixed"})):
            h = min(dt, MAX_FIXED_STEP_S[fidelity]) if opts else dt
            # warm up the compiled kernels, then time a long run
            run_rig(damper, SineStroke(5.0, peak_velocity_mps=0.1, cycles=0.1), dt_s=h, **opts)
            counts = np.zeros(2, dtype=np.int64)
            t0 = time.perf_counter()
            run_rig(damper, speed_stroke, dt_s=h, **opts, **({} if opts else {"counts": counts}))
            wall = time.perf_counter() - t0
            errs = []
            for stroke, ref in zip(VALIDATION, refs):
                f_ref = ref.column("force_rig")
                if opts and h != dt:
                    f_ref = run_rig(damper, stroke, solver="reference", dt_s=h, rtol=1e-9).column("force_rig")
                f_fast = run_rig(damper, stroke, dt_s=h, **opts).column("force_rig")
                peak = max(abs(f_fast.max() / f_ref.max() - 1), abs(f_fast.min() / f_ref.min() - 1))
                errs.append((nrmse(f_fast, f_ref), peak))
            steps_per_s = (counts.sum() / speed_stroke.duration_s) if not opts else 1.0 / h
            rows.append({"solver": label, "fidelity": fidelity,
                         "rig_s_per_wall_s": speed_stroke.duration_s / wall,
                         # two stage evaluations per (tried) step, the Jacobian analytic
                         "rhs_per_rig_s": 2.0 * steps_per_s,
                         "nrmse_max": max(e[0] for e in errs), "peak_err_max": max(e[1] for e in errs)})
        # reference: one cycle of the speed stroke, counted
        stats: dict = {}
        t0 = time.perf_counter()
        one = SineStroke(5.0, peak_velocity_mps=0.1, cycles=1)
        run_rig(damper, one, solver="reference", dt_s=dt, rtol=1e-9, stats=stats)
        wall = time.perf_counter() - t0
        rows.append({"solver": "reference (Radau, rtol=1e-9)", "fidelity": fidelity,
                     "rig_s_per_wall_s": one.duration_s / wall,
                     "rhs_per_rig_s": (stats["nfev"] + stats["njev"]) / one.duration_s,
                     "nrmse_max": 0.0, "peak_err_max": 0.0})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter timing runs")
    ap.add_argument("--dt", type=float, default=None, help="fast-solver step [s] (default per fidelity)")
    args = ap.parse_args(argv)
    rows = run(args.quick, args.dt)
    print(f"{'solver':38s} {'fidelity':8s} {'rig s / wall s':>15s} {'RHS calls / rig s':>18s} "
          f"{'force NRMSE':>12s} {'peak error':>11s}")
    for r in rows:
        print(f"{r['solver']:38s} {r['fidelity']:8s} {r['rig_s_per_wall_s']:15.1f} {r['rhs_per_rig_s']:18.3g} "
              f"{r['nrmse_max']:12.3%} {r['peak_err_max']:11.3%}")
    fast = {r["fidelity"]: r["rig_s_per_wall_s"] for r in rows if r["solver"].startswith("fast (ROS2 rtol")}
    ref = {r["fidelity"]: r["rig_s_per_wall_s"] for r in rows if r["solver"].startswith("reference")}
    for fid in fast:
        print(f"speed-up of fast (error-controlled) over reference ({fid}): {fast[fid] / ref[fid]:.0f}x")
    print("errors: worst over the validation strokes (100 mm/s 5 Hz, 500 mm/s 10 Hz, 1 m/s 10 Hz) "
          "against Radau on the same fidelity")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
