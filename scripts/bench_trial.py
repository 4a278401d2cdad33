"""The parts of one error-controlled ROS2 trial of the env's quarter car, timed in isolation.

A trial (``fast.ros2_trial``) evaluates the right-hand side twice (once with the Jacobian),
builds and factorises ``W = I - gamma h J`` and solves with it twice. This script records the
car's states and valve commands along an episode of random actions, then times each part over
them in a compiled loop on one core: the right-hand side with and without the Jacobian, ``W``
built and factorised without pivoting (``fast.factor_iteration_matrix``, the solver's) and with
partial pivoting (``fast.lu_factor``), and one solve with either's factors. Nanoseconds per call;
the figures of one run are comparable with each other, not across machines. It also prints how
many trials the episode's control steps took (the info's ``solver_*`` counts): parts times
trials is the physics' share of a control step.

    python scripts/bench_trial.py             # both fidelities
    python scripts/bench_trial.py --quick
    python scripts/bench_trial.py --override physics_step_s=5e-4   # the episode's steps at another setting
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Sequence

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

import shockenv  # noqa: E402,F401  (registers MonoShock-v0)
from shockenv._nrt import borrowed  # noqa: E402
from shockenv.envs import kernel as kn  # noqa: E402
from shockenv.solvers import fast  # noqa: E402
from shockenv.vehicle import quarter_car as qc  # noqa: E402

RHS = {"full": qc.car_rhs_full, "reduced": qc.car_rhs_reduced}


def episode_states(fidelity: str, n: int, seed: int = 0, overrides: Sequence[str] = ()) -> tuple[np.ndarray, ...]:
    """States, road inputs, valve commands and Jacobians along ``n`` control steps of random
    actions, the packed car, and the solver's work per control step there (accepted steps,
    rejected steps, factorisations: the mean of the info's counts)."""
    env = gym.make("MonoShock-v0", fidelity=fidelity, overrides=list(overrides))
    env.reset(seed=seed)
    env.action_space.seed(seed)
    core = env.unwrapped._core
    m = core.n_states
    ys, inps, us, jacs = [], [], [], []
    u, f, jac = np.zeros(4), np.zeros(m), np.zeros((m, m))
    work = np.zeros(3)
    for k in range(n):
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        work += (info["solver_steps"], info["solver_rejected_steps"], info["solver_factorisations"])
        if terminated or truncated:
            env.reset()
        kn._command(core.cs[0], core.cmd_map, u)
        y, inp = core.ys[0].copy(), core.roads[0][min(int(core.ks[0]), core.roads[0].shape[0] - 1), :2].copy()
        if RHS[fidelity](y, inp, core.p, u, f, jac, True) != fast.OK:
            raise RuntimeError(f"the right-hand side failed at step {k} (state {y})")
        ys.append(y), inps.append(inp), us.append(u.copy()), jacs.append(jac.copy())
    p = core.p.copy()
    env.close()
    return np.array(ys), np.array(inps), np.array(us), np.array(jacs), p, work / n


def _rhs_loop(rhs):
    @njit(cache=False)
    def loop(ys, inps, us, p, f, jac, want_jac, reps):
        ys, inps, us, p, f, jac = borrowed(ys), borrowed(inps), borrowed(us), borrowed(p), borrowed(f), borrowed(jac)
        s = 0.0
        for _ in range(reps):
            for k in range(ys.shape[0]):
                rhs(ys[k], inps[k], p, us[k], f, jac, want_jac)
                s += f[1]
        return s
    return loop


@njit(cache=False)
def _factor_loop(jacs, gh, w, piv, pivoted, reps):
    jacs, w, piv = borrowed(jacs), borrowed(w), borrowed(piv)
    n = w.shape[0]
    s = 0.0
    for _ in range(reps):
        for k in range(jacs.shape[0]):
            if pivoted:
                fast._build_w(jacs[k], gh, w, n)
                fast.lu_factor(w, piv)
            else:
                fast.factor_iteration_matrix(jacs[k], gh, w, piv)
            s += w[n - 1, n - 1]
    return s


@njit(cache=False)
def _solve_loop(ws, pivs, b, reps):
    ws, pivs, b = borrowed(ws), borrowed(pivs), borrowed(b)
    s = 0.0
    for _ in range(reps):
        for k in range(ws.shape[0]):
            for i in range(b.shape[0]):
                b[i] = 1.0 + i
            fast.lu_solve(ws[k], pivs[k], b)
            s += b[0]
    return s


def _per_call(fn, args, calls: int, reps: int) -> float:
    fn(*args, 1)  # compile and warm up
    best = np.inf
    for _ in range(3):  # the best of three: the least disturbed by other processes
        t0 = time.perf_counter()
        fn(*args, reps)
        best = min(best, time.perf_counter() - t0)
    return best / (reps * calls) * 1e9


#: the states timed: spread over the episode, few enough that their matrices stay in the core's
#: own cache (500 of them, 1.1 kB each, made the solves measure the memory instead)
N_TIMED = 32


def run(n_states: int = 500, reps: int = 3000, h: float = 2.5e-4,
        overrides: Sequence[str] = ()) -> tuple[list[tuple[str, str, float]], dict]:
    """The parts' nanoseconds per call, ``(fidelity, part, ns)``, and each fidelity's solver work
    per control step along the recorded episode (``episode_states``)."""
    rows, work = [], {}
    gh = fast.GAMMA * h
    for fidelity in ("full", "reduced"):
        ys, inps, us, jacs, p, work[fidelity] = episode_states(fidelity, n_states, overrides=overrides)
        pick = np.linspace(0, n_states - 1, N_TIMED).astype(int)
        ys, inps, us, jacs = ys[pick], inps[pick], us[pick], jacs[pick]
        m = ys.shape[1]
        f, jac = np.zeros(m), np.zeros((m, m))
        loop = _rhs_loop(RHS[fidelity])
        rows.append((fidelity, "right-hand side", _per_call(loop, (ys, inps, us, p, f, jac, False), len(ys), reps)))
        rows.append((fidelity, "right-hand side + Jacobian",
                     _per_call(loop, (ys, inps, us, p, f, jac, True), len(ys), reps)))
        w, piv = np.zeros((m, m)), np.zeros(m, dtype=np.int64)
        for pivoted, name in ((False, "unpivoted"), (True, "pivoted")):
            rows.append((fidelity, f"W built + factorised, {name}",
                         _per_call(_factor_loop, (jacs, gh, w, piv, pivoted), len(ys), reps)))
            ws, pivs = np.zeros((len(ys), m, m)), np.zeros((len(ys), m), dtype=np.int64)
            for k in range(len(ys)):
                if pivoted:
                    fast._build_w(jacs[k], gh, ws[k], m)
                    fast.lu_factor(ws[k], pivs[k])
                else:
                    fast.factor_iteration_matrix(jacs[k], gh, ws[k], pivs[k])
            rows.append((fidelity, f"one solve, {name} factors",
                         _per_call(_solve_loop, (ws, pivs, np.zeros(m)), len(ys), reps)))
    return rows, work


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="100 states, fewer repetitions")
    ap.add_argument("--step", type=float, default=2.5e-4, help="step size h of W [s] (default 2.5e-4)")
    ap.add_argument("--override", action="append", default=[], metavar="KEY=VALUE",
                    help="an EnvConfig override for the recorded episode, e.g. physics_step_s=5e-4 (repeatable)")
    args = ap.parse_args(argv)
    n_states = 100 if args.quick else 500
    rows, work = run(n_states, 500 if args.quick else 3000, args.step, args.override)
    print(f"one ROS2 trial's parts on the env's quarter car, h = {args.step:g} s, {N_TIMED} states along an "
          "episode of random actions, one core (best of three)")
    for fidelity, part, ns in rows:
        print(f"  {fidelity:8s} {part:40s} {ns:7.1f} ns")
    print(f"the solver's work per control step of that episode ({n_states} steps; info's solver_* counts; "
          f"overrides {args.override or 'none'}):")
    for fidelity, (steps, rejected, factors) in work.items():
        print(f"  {fidelity:8s} {steps:5.2f} steps accepted, {rejected:4.2f} rejected, {factors:5.2f} factorisations")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
