"""Would a third-order Rosenbrock pair pay for its extra stages in the env? ROS2 against Rodas3.

The env integrates with ROS2: two stages, an embedded first-order estimate, one right-hand side
with the Jacobian, one without, one factorisation and two solves per trial. A higher-order pair
estimates a smaller error at the same step, so it could take longer steps; its trials cost more.
This script measures both sides on the env's own car, road and valve commands:

* ROS2: the env itself (compiled), its trials from the info's ``solver_*`` counts;
* Rodas3 (Sandu et al. 1997; Hairer and Wanner's RODAS family): four stages, third order with an
  embedded second-order solution whose difference is the last stage, L-stable and stiffly
  accurate. It is stepped here in Python on the env's compiled right-hand side, projection,
  switch mask and error weights, with ``fast.ros2_interval``'s step-size rules (the 4x tighter
  tolerance across a switch, the growth and shrink limits, the interval's last step) at the
  exponent of its own order. The inputs (road rows) are linear within a physics step, so the
  non-autonomous term is ``(f(y, inp1) - f(y, inp0)) / h``, one more right-hand side per trial.

Both drive the same car over the same road under the same random valve commands and are
compared, in damper force at the control steps, with the env at ``solver_rtol=1e-6`` and the
same physics step (so the same road samples and the same 2.5e-4 s ... 1e-3 s step cap). A
trial's cost is the sum of its parts (right-hand sides, factorisation, solves) timed by
``bench_trial.run`` in the same run; that leaves out the per-step bookkeeping both pay alike.

    python scripts/bench_integrators.py            # full and reduced, physics steps 2.5e-4, 5e-4, 1e-3 s
    python scripts/bench_integrators.py --quick
    python scripts/bench_integrators.py --fidelity full --physics-step 1e-3 --rtol 1e-2
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import shockenv  # noqa: E402,F401  (registers MonoShock-v0)
from shockenv.damper import Damper  # noqa: E402
from shockenv.envs import kernel as kn  # noqa: E402
from shockenv.solvers import fast, fast_tolerances  # noqa: E402
from shockenv.solvers.fast import (GROW_MAX, N_TOL_HEAD, OK, SAFETY, SHRINK_MIN, SWITCH_GAIN,  # noqa: E402
                                   T_HMAX, T_HMIN)
from shockenv.vehicle import quarter_car as qc  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_trial  # noqa: E402
from bench_accuracy import nrmse, peak_error  # noqa: E402

MODEL = {"full": (qc.car_rhs_full, qc.car_project_full, qc.car_branches_full),
         "reduced": (qc.car_rhs_reduced, qc.car_project_reduced, qc.car_branches_reduced)}
#: Rodas3's gamma (Sandu et al. 1997); its other coefficients are in ``rodas3_step``
GAMMA3 = 0.5
REFERENCE_RTOL = 1e-6


class _Failed(Exception):
    def __init__(self, status: int) -> None:
        self.status = status


def rodas3_step(y, h, f0, dfdt, solve, rate, project):
    """One Rodas3 step from ``y``: ``(y_new, error estimate)``. ``f0`` is the rate at the start,
    ``dfdt`` its time derivative, ``solve(b)`` returns ``K`` of ``(I / (gamma h) - J) K = b``,
    ``rate(y)`` the rate at the step's end time, ``project(y_old, y_stage)`` the constraints."""
    k1 = solve(f0 + 0.5 * h * dfdt)
    k2 = solve(f0 + 4.0 / h * k1 + 1.5 * h * dfdt)
    y3 = y + 2.0 * k1
    project(y, y3)
    k3 = solve(rate(y3) + (k1 - k2) / h)
    y4 = y + 2.0 * k1 + k3
    project(y, y4)
    k4 = solve(rate(y4) + (k1 - k2 - 8.0 / 3.0 * k3) / h)
    return y4 + k4, k4


def check_order() -> float:
    """``rodas3_step``'s order, measured: the error ratio of halved fixed steps on a smooth,
    non-autonomous, nonlinear two-state problem (8 for third order)."""
    def fun(t, y):
        return np.array([-2.0 * y[0] + y[1] ** 2 + math.sin(t), y[0] - y[1] - 0.5 * y[1] ** 3])

    def run(h: float) -> np.ndarray:
        y, t = np.array([1.0, 0.5]), 0.0
        for _ in range(int(round(2.0 / h))):
            jac = np.array([[-2.0, 2.0 * y[1]], [1.0, -1.0 - 1.5 * y[1] ** 2]])
            w = np.eye(2) / (GAMMA3 * h) - jac
            y, _ = rodas3_step(y, h, fun(t, y), np.array([math.cos(t), 0.0]), lambda b: np.linalg.solve(w, b),
                               lambda z, t1=t + h: fun(t1, z), lambda a, b: None)
            t += h
        return y
    exact = run(1e-4)
    return float(np.abs(run(0.05) - exact).max() / np.abs(run(0.025) - exact).max())


class Rodas3:
    """Error-controlled Rodas3 over the physics steps of one car (the rules of ``fast.ros2_interval``
    without Jacobian reuse); counts its right-hand sides, factorisations and solves."""

    def __init__(self, fidelity: str, tol: np.ndarray, n: int) -> None:
        self.rhs, self.project, self.branches = MODEL[fidelity]
        self.tol, self.n = tol, n
        self.f, self.jac = np.zeros(n), np.zeros((n, n))
        self.w, self.piv = np.zeros((n, n)), np.zeros(n, dtype=np.int64)
        self.counts = dict(accepted=0, rejected=0, rhs_jac=0, rhs=0, factor=0, solve=0)

    def _eval(self, y, inp, p, u, want_jac: bool) -> tuple[int, np.ndarray]:
        out = np.zeros(self.n)
        st = self.rhs(y, inp, p, u, out, self.jac, want_jac)
        self.counts["rhs_jac" if want_jac else "rhs"] += 1
        return st, out

    def _solve(self, b: np.ndarray, h: float) -> np.ndarray:
        b = GAMMA3 * h * b  # (I - gamma h J) K = gamma h b  <=>  (I / (gamma h) - J) K = b
        fast.lu_solve(self.w, self.piv, b)
        self.counts["solve"] += 1
        return b

    def trial(self, y, h, inp0, inp1, p, u, f0):
        """One step from ``y`` (untouched): ``(status, y_new, err)``; ``f0`` is the rate at
        ``(y, inp0)`` and ``self.jac`` its Jacobian."""
        def rate(z):
            st, out = self._eval(z, inp1, p, u, False)
            if st != OK:
                raise _Failed(st)
            return out

        try:
            dfdt = (rate(y) - f0) / h  # the inputs are linear in time within the step
            self.counts["factor"] += 1
            if fast.factor_iteration_matrix(self.jac, GAMMA3 * h, self.w, self.piv) != OK:
                return fast.SINGULAR, None, math.inf
            y_new, k4 = rodas3_step(y, h, f0, dfdt, lambda b: self._solve(b, h), rate, self.project)
        except _Failed as failed:
            return failed.status, None, math.inf
        if not np.all(np.isfinite(y_new)):
            return fast.NON_FINITE, None, math.inf
        est = k4.copy()
        qc.car_weigh(y, y_new, inp1, p, est)
        n, tol = self.n, self.tol
        scale = tol[N_TOL_HEAD:N_TOL_HEAD + n] + tol[N_TOL_HEAD + n:] * np.maximum(np.abs(y), np.abs(y_new))
        self.project(y, y_new)
        return OK, y_new, float(np.max(np.abs(est) / scale))

    def interval(self, y, h_out, inp_a, inp_b, p, u, h_try) -> float:
        """Advance ``y`` in place over one physics step; returns the next step to try."""
        tol = self.tol
        t, h = 0.0, min(max(h_try, tol[T_HMIN]), tol[T_HMAX], h_out)
        last_rejected, f0 = False, None
        b_now = self.branches(y, p, u)
        while True:
            remaining = h_out - t
            last = h >= remaining * (1.0 - 1e-12) or t + 1.05 * h >= h_out
            h_step = remaining if last else h
            inp0 = inp_a + t / h_out * (inp_b - inp_a)
            inp1 = inp_b.copy() if last else inp_a + (t + h_step) / h_out * (inp_b - inp_a)
            if f0 is None:  # a retry from the same point keeps its rate and Jacobian
                st, f0 = self._eval(y, inp0, p, u, True)
                if st != OK:
                    raise RuntimeError(f"Rodas3: right-hand side failed at the step's start (status {st})")
            st, y_new, err = self.trial(y, h_step, inp0, inp1, p, u, f0)
            b_new = b_now
            if st == OK and err <= 1.0:
                b_new = self.branches(y_new, p, u)
                if b_new != b_now:
                    err *= SWITCH_GAIN
            if st == OK and err <= 1.0:
                self.counts["accepted"] += 1
                b_now = b_new
                y[:] = y_new
                f0 = None
                fac = GROW_MAX if err == 0.0 else min(GROW_MAX, max(SHRINK_MIN, SAFETY / err ** (1.0 / 3.0)))
                if last_rejected:
                    fac = min(fac, 1.0)
                last_rejected = False
                if last:
                    return min(h if h_step < h else h_step * fac, tol[T_HMAX])
                t += h_step
                h = min(h_step * fac, tol[T_HMAX])
            else:
                self.counts["rejected"] += 1
                last_rejected = True
                fac = SHRINK_MIN if st != OK else max(SHRINK_MIN, SAFETY / err ** (1.0 / 3.0))
                h = h_step * fac
                if h < tol[T_HMIN]:
                    raise RuntimeError(f"Rodas3: step underflow (status {st})")


def _make(fidelity: str, physics_step: float, rtol: float):
    return gym.make("MonoShock-v0", overrides=[f"fidelity={fidelity}", f"physics_step_s={physics_step}",
                                                f"solver_rtol={rtol}"])


def episode(fidelity: str, physics_step: float, rtol: float, seed: int, steps: int) -> dict:
    """One episode's damper forces and solver work per control step: the env (ROS2), Rodas3
    alongside it, and the env at ``REFERENCE_RTOL``."""
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (steps, 2)).astype(np.float32)
    env, ref = _make(fidelity, physics_step, rtol), _make(fidelity, physics_step, REFERENCE_RTOL)
    env.reset(seed=seed)
    ref.reset(seed=seed)
    core = env.unwrapped._core
    n = core.n_states
    tol = fast_tolerances(Damper(core.config.damper, fidelity), rtol, car_scales=kn.CAR_STATE_SCALES)
    tol[T_HMAX] = physics_step
    r3 = Rodas3(fidelity, tol, n)
    y, c, u = core.ys[0].copy(), core.cs[0].copy(), core.us[0].copy()
    p, road, cmd_map, act = core.ps[0].copy(), core.roads[0], core.cmd_maps[0], core.act
    gain_up, gain_down = 1.0 - math.exp(-core.h / act[kn.A_TAU_UP]), 1.0 - math.exp(-core.h / act[kn.A_TAU_DOWN])
    out = {k: [] for k in ("ros2", "rodas3", "reference")}
    ros2_work = np.zeros(3)
    done = 0
    for a in actions[:steps]:
        a = a[:env.action_space.shape[0]]
        k0 = int(core.ks[0])
        _, _, term, trunc, info = env.step(a)
        _, _, term_r, trunc_r, info_r = ref.step(a)
        ros2_work += [info["solver_steps"], info["solver_rejected_steps"], info["solver_factorisations"]]
        target = core.targets[0].copy()  # the env's own valve targets for this action
        h_try = core.h
        for j in range(core.n_sub):  # the kernel's actuator and command (kernel.advance_one)
            if kn._actuate(c, target, core.h, act, gain_up, gain_down) or j == 0:
                kn._command(c, cmd_map, u)
            ka, kb = min(k0 + j, road.shape[0] - 1), min(k0 + j + 1, road.shape[0] - 1)
            h_try = r3.interval(y, core.h, road[ka].copy(), road[kb].copy(), p, u, h_try)
        out["ros2"].append(info["damper_force_n"])
        out["reference"].append(info_r["damper_force_n"])
        out["rodas3"].append(qc.strut_force(y, p)[0])
        done += 1
        if term or trunc or term_r or trunc_r:
            break
    acc, rej, lu = ros2_work
    counts = r3.counts
    return {"forces": {k: np.array(v) for k, v in out.items()}, "steps": done,
            "work": {"ros2": dict(accepted=acc, rejected=rej, rhs_jac=acc, rhs=acc + rej, factor=lu,
                                  solve=2.0 * (acc + rej)),
                     "rodas3": {k: float(v) for k, v in counts.items()}}}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one episode of 100 control steps per setting")
    ap.add_argument("--fidelity", choices=("full", "reduced"), action="append", help="default: both")
    ap.add_argument("--physics-step", type=float, action="append", help="[s]; default 2.5e-4, 5e-4 and 1e-3")
    ap.add_argument("--rtol", type=float, default=2e-2, help="both methods' tolerance (default: the env's 2e-2)")
    ap.add_argument("--episodes", type=int, default=2, help="episodes (road seeds) per setting")
    ap.add_argument("--steps", type=int, default=400, help="control steps per episode")
    args = ap.parse_args(argv)
    fidelities = args.fidelity or ["full", "reduced"]
    physics_steps = args.physics_step or [2.5e-4, 5e-4, 1e-3]
    episodes, steps = (1, 100) if args.quick else (args.episodes, args.steps)
    order = check_order()
    if not 7.0 < order < 9.0:
        raise RuntimeError(f"Rodas3 as implemented here is not third order: error ratio {order:.2f} on halving")
    print(f"Rodas3's order check: error ratio {order:.2f} on halving the step (8 for third order)")

    parts_rows, _ = bench_trial.run(100 if args.quick else 300, 500 if args.quick else 2000)
    parts = {(fid, name): ns for fid, name, ns in parts_rows}
    print(f"per control step, {episodes} episode(s) of {steps} random valve commands, rtol {args.rtol:g}; "
          f"trial cost from its parts timed in this run (ns); force errors against the env at rtol "
          f"{REFERENCE_RTOL:g} with the same physics step")
    print(f"{'fidelity':8s} {'step [s]':>8s} {'method':7s} {'accepted':>8s} {'rejected':>8s} {'rhs':>6s} "
          f"{'W':>5s} {'solves':>6s} {'est. ns':>8s} {'/ ROS2':>6s} {'NRMSE %':>8s} {'peak %':>7s}")
    for fid in fidelities:
        cost = {"rhs_jac": parts[(fid, "right-hand side + Jacobian")], "rhs": parts[(fid, "right-hand side")],
                "factor": parts[(fid, "W built + factorised, unpivoted")],
                "solve": parts[(fid, "one solve, unpivoted factors")]}
        for hp in physics_steps:
            runs = [episode(fid, hp, args.rtol, seed, steps) for seed in range(episodes)]
            n_ctl = sum(r["steps"] for r in runs)
            ns = {}
            for method in ("ros2", "rodas3"):
                work = {k: sum(r["work"][method][k] for r in runs) / n_ctl
                        for k in ("accepted", "rejected", "rhs_jac", "rhs", "factor", "solve")}
                ns[method] = sum(work[k] * cost[k] for k in cost)
                errs = [(nrmse(r["forces"][method], r["forces"]["reference"]),
                         peak_error(r["forces"][method], r["forces"]["reference"])) for r in runs]
                print(f"{fid:8s} {hp:8.2e} {method:7s} {work['accepted']:8.2f} {work['rejected']:8.2f} "
                      f"{work['rhs_jac'] + work['rhs']:6.1f} {work['factor']:5.1f} {work['solve']:6.1f} "
                      f"{ns[method]:8.0f} {ns[method] / ns['ros2']:6.2f} {100 * max(e[0] for e in errs):8.3f} "
                      f"{100 * max(e[1] for e in errs):7.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
