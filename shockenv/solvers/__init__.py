"""Integrators for the damper's state equations, behind one small interface.

``solve(damper, t, inputs, u, solver=...)`` returns the states on the time grid ``t``:

* ``"fast"``: ROS2 compiled with numba. By default error-controlled (``mode="adaptive"``,
  ``rtol``, ``atol_scale``, ``ERROR_SCALES``): each grid interval is covered by as many steps as the tolerance
  needs, the last one landing on the grid point. ``mode="fixed"`` takes the grid spacing as the
  step and refuses spacings above ``MAX_FIXED_STEP_S`` (the largest step measured to keep the
  dyno cases within 2 % force NRMSE of the reference; scripts/bench_accuracy.py);
* ``"reference"``: scipy's ``solve_ivp`` (Radau by default) at tight tolerances, for validation.

``inputs(t) -> (x, v, a_tube)`` is the kinematic input (see ``shockenv.damper.model``).
A failure raises ``SolverError`` naming the time and the state; no solver returns NaN.
"""

from __future__ import annotations

from typing import Callable, Literal

import numpy as np

from ..damper import model
from ..damper.damper import Damper
from . import fast, reference

SolverName = Literal["fast", "reference"]
InputFn = Callable[[np.ndarray], np.ndarray]

__all__ = ["DEFAULT_ATOL_SCALE", "DEFAULT_RTOL", "MAX_FIXED_STEP_S", "SolverError", "SolverName", "solve",
           "solve_fast", "solve_reference"]

#: default relative tolerance of the error-controlled fast solver (meets the 0.5 % force NRMSE
#: bar of issue 11 on the validation strokes; scripts/bench_accuracy.py)
DEFAULT_RTOL = 2e-2
#: absolute tolerance per state = ``DEFAULT_ATOL_SCALE * rtol * Damper.state_scales``
DEFAULT_ATOL_SCALE = 1.0
#: error scales of the fast solver's states: ``atol = rtol * scale``, and whether the relative part
#: applies. The chamber pressures ride on the 2 MPa gas charge, so only an absolute error means
#: anything (2e5 Pa: ~4 N of force at rtol 2e-2); the gas volume likewise (1e-6 m^3, ~50 kPa of
#: gas pressure per unit); the floating piston at 0.3 m/s (its ~1 kHz ringing barely moves the
#: force); flows and valve pressures also relative to their own size. Tuned on the rig and road
#: cases of scripts/bench_accuracy.py: tighter scales cost ~15 % more steps on ISO roads for no
#: gain against the 0.5 % bar.
ERROR_SCALES = {"full": np.array([2e5, 2e5, 3e-5, 3e-5, 1e5, 1e5, 3e-1, 1e-6]),
                "reduced": np.array([2e5, 2e5, 3e-1, 1e-6])}
ERROR_RELATIVE = {"full": np.array([0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0]),
                  "reduced": np.array([0.0, 0.0, 1.0, 0.0])}
#: largest fixed step [s] per fidelity that keeps the dyno cases (0.1 m/s 5 Hz, 0.5 m/s 10 Hz)
#: within 2 % force NRMSE and peaks of the reference (scripts/bench_accuracy.py --fixed-sweep).
#: Measured, NRMSE / peak error at 5 Hz and 10 Hz (full): 0.20 / 0.01 % and 0.48 / 0.03 % at
#: 4e-4 s; 0.28 / 0.02 % and 1.10 / 4.1 % at 5e-4 s (the floating piston's lightly damped 1 kHz
#: mode sits at the Nyquist rate of 2 kHz); 8.5 / 62 % at 10 Hz, 7.5e-4 s; (reduced) 0.74 % and
#: 0.42 % at 4e-4 s, 1.12 % and 0.55 % at 5e-4 s, 2.4 % at 7.5e-4 s. The error is not monotone
#: in the step, so the bound stays below the first step with any sign of trouble.
MAX_FIXED_STEP_S = {"full": 4e-4, "reduced": 4e-4}


class SolverError(RuntimeError):
    """A numerical failure, with the time and the state where it happened."""

    def __init__(self, reason: str, t: float, state: np.ndarray, names: tuple[str, ...]) -> None:
        self.reason = reason
        self.t = float(t)
        self.state = np.array(state, dtype=float)
        self.names = tuple(names)
        named = ", ".join(f"{n}={v:.6g}" for n, v in zip(names, self.state))
        super().__init__(f"{reason} at t = {self.t:.6g} s, state: {named}")


_REASONS = {
    fast.NON_FINITE: "non-finite state",
    fast.BAD_VOLUME: "a chamber or gas volume reached zero (stroke outside the damper)",
    fast.SINGULAR: "singular iteration matrix",
}


def check_fixed_step(h_s: float, fidelity: str, what: str = "fixed step") -> None:
    """Refuse a fixed ROS2 step above ``MAX_FIXED_STEP_S[fidelity]`` (silently inaccurate)."""
    if h_s > MAX_FIXED_STEP_S[fidelity] * (1.0 + 1e-9):
        raise ValueError(f"{what} = {h_s!r} s: at most {MAX_FIXED_STEP_S[fidelity]:g} s for the {fidelity} "
                         f"fidelity (larger fixed steps leave the 2 % accuracy bar; use the error-controlled "
                         f"mode)")


def fast_tolerances(damper: Damper, rtol: float = DEFAULT_RTOL, atol_scale: float = DEFAULT_ATOL_SCALE,
                    car_scales: np.ndarray | None = None, jacobian_reuse: int = 0) -> np.ndarray:
    """The fast solver's packed error-control settings for ``damper`` (``fast.tolerances``);
    ``car_scales`` prepends the scales of states a system adds in front of the damper's;
    ``jacobian_reuse``: steps that may reuse one factorised iteration matrix (``fast.ros2_interval``)."""
    if not (isinstance(rtol, (int, float)) and 1e-8 <= rtol <= 1e-1):
        raise ValueError(f"rtol = {rtol!r}: must be in [1e-8, 0.1]")
    if not (isinstance(atol_scale, (int, float)) and atol_scale > 0):
        raise ValueError(f"atol_scale = {atol_scale!r}: must be > 0")
    own, rel = ERROR_SCALES[damper.fidelity], ERROR_RELATIVE[damper.fidelity]
    if damper.n_states > own.size:  # a mount's deflection follows the damper's states (Damper.state_scales)
        extra = damper.state_scales[own.size:]
        own, rel = np.concatenate([own, extra]), np.concatenate([rel, np.ones(extra.size)])
    if car_scales is not None:
        own, rel = np.concatenate([car_scales, own]), np.concatenate([np.ones(len(car_scales)), rel])
    return fast.tolerances(float(rtol), atol_scale * rtol * own, rel, jacobian_reuse=jacobian_reuse)


def _check_grid(t: np.ndarray) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ValueError("t must be a 1-D, finite, strictly increasing time grid of at least 2 points")
    return t


def solve_fast(damper: Damper, t: np.ndarray, inputs: np.ndarray, u: np.ndarray,
               y0: np.ndarray | None = None, mode: str = "adaptive", rtol: float = DEFAULT_RTOL,
               atol_scale: float = DEFAULT_ATOL_SCALE, counts: np.ndarray | None = None,
               jacobian_reuse: int = 0) -> np.ndarray:
    """ROS2 on a uniform grid ``t``; ``inputs`` sampled on the grid, shape (len(t), 3).

    ``mode="adaptive"``: error-controlled steps within each grid interval (inputs linear in
    between), tolerance ``rtol`` and ``atol = atol_scale * rtol * ERROR_SCALES``, up to
    ``jacobian_reuse`` steps on one factorised iteration matrix (``fast.ros2_interval``; a damper
    with entrained air takes a fresh one every step, ``model.jacobian_reuse_allowed``);
    ``counts`` (int64, 2, 3 or 4) receives the accepted and rejected steps (and the factorisations,
    and the steps taken at the smallest step over the tolerance: ``fast.ros2_interval``).
    ``mode="fixed"``: the grid spacing is the step, at most ``MAX_FIXED_STEP_S[fidelity]``.
    """
    t = _check_grid(t)
    h = t[1] - t[0]
    if not np.allclose(np.diff(t), h, rtol=1e-9, atol=0.0):
        raise ValueError("the fast solver needs a uniform time grid t")
    if mode not in ("adaptive", "fixed"):
        raise ValueError(f"mode = {mode!r}: must be 'adaptive' or 'fixed'")
    fast.check_jacobian_reuse(jacobian_reuse)
    if mode == "fixed" and jacobian_reuse:
        raise ValueError(f"jacobian_reuse = {jacobian_reuse!r}: must be 0 with mode 'fixed' (a reused Jacobian "
                         f"needs the error control that rejects a step it spoils)")
    if counts is not None and not (isinstance(counts, np.ndarray) and counts.dtype == np.int64
                                   and counts.shape in ((2,), (3,), (4,))):
        raise ValueError(f"counts = {counts!r}: must be an int64 array of 2, 3 or 4 entries")
    inputs = np.ascontiguousarray(inputs, dtype=float)
    y = np.array(damper.initial_state() if y0 is None else y0, dtype=float)
    record = np.zeros((t.size, damper.n_states))
    ws = fast.Workspace(damper.n_states)
    u = np.asarray(u, dtype=float)
    if mode == "fixed":
        check_fixed_step(h, damper.fidelity, "fixed step (the grid spacing)")
        status, done = fast.integrate(damper.rhs, damper.project, y, h, inputs, damper.packed, u, record, ws.f,
                                      ws.jac, ws.w, ws.piv, ws.k1, ws.k2, ws.ytmp)
    else:
        tol = fast_tolerances(damper, rtol, atol_scale, jacobian_reuse=jacobian_reuse)
        branches = model.full_branches if damper.full else model.reduced_branches
        cnt = np.zeros(2, dtype=np.int64) if counts is None else counts
        status, done = fast.integrate_adaptive(damper.rhs, damper.project, branches, model.damper_weigh, y, h, inputs,
                                               damper.packed, u, record, ws.f, ws.jac, ws.w, ws.piv, ws.k1, ws.k2,
                                               ws.ytmp, np.zeros(3), np.zeros(3), tol, cnt,
                                               model.jacobian_reuse_allowed(damper.packed))
    if status != fast.OK:
        raise SolverError(_REASONS.get(status, f"status {status}"), t[done], y, damper.state_names)
    return record


def solve_reference(damper: Damper, t: np.ndarray, inputs: InputFn, u: np.ndarray,
                    y0: np.ndarray | None = None, **options) -> np.ndarray:
    """scipy ``solve_ivp`` with the model's exact Jacobian; see ``reference.solve``."""
    return reference.solve(damper, _check_grid(t), inputs, np.asarray(u, dtype=float), y0, SolverError, **options)


def solve(damper: Damper, t: np.ndarray, inputs: InputFn, u: np.ndarray | None = None,
          solver: SolverName = "fast", y0: np.ndarray | None = None, **options) -> np.ndarray:
    """States of ``damper`` on the grid ``t`` under the kinematic input ``inputs(t)``."""
    u = damper.nominal_command() if u is None else np.asarray(u, dtype=float)
    if solver == "fast":
        unknown = sorted(set(options) - {"mode", "rtol", "atol_scale", "counts", "jacobian_reuse"})
        if unknown:
            raise ValueError(f"the fast solver takes the options mode, rtol, atol_scale, counts and jacobian_reuse, "
                             f"got {unknown}")
        t = _check_grid(t)
        return solve_fast(damper, t, inputs(t), u, y0, **options)
    if solver == "reference":
        return solve_reference(damper, t, inputs, u, y0, **options)
    raise ValueError(f"solver = {solver!r}: must be 'fast' or 'reference'")
