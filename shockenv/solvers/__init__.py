"""Integrators for the damper's state equations, behind one small interface.

``solve(damper, t, inputs, u, solver=...)`` returns the states on the time grid ``t``:

* ``"fast"``: fixed-step ROS2 compiled with numba (the grid spacing is the step);
* ``"reference"``: scipy's ``solve_ivp`` (Radau by default) at tight tolerances, for validation.

``inputs(t) -> (x, v, a_tube)`` is the kinematic input (see ``shockenv.damper.model``).
A failure raises ``SolverError`` naming the time and the state; no solver returns NaN.
"""

from __future__ import annotations

from typing import Callable, Literal

import numpy as np

from ..damper.damper import Damper
from . import fast, reference

SolverName = Literal["fast", "reference"]
InputFn = Callable[[np.ndarray], np.ndarray]

__all__ = ["SolverError", "SolverName", "solve", "solve_fast", "solve_reference"]


class SolverError(RuntimeError):
    """A numerical failure, with the time and the state where it happened."""

    def __init__(self, reason: str, t: float, state: np.ndarray, names: tuple[str, ...]) -> None:
        self.t = float(t)
        self.state = np.array(state, dtype=float)
        named = ", ".join(f"{n}={v:.6g}" for n, v in zip(names, self.state))
        super().__init__(f"{reason} at t = {self.t:.6g} s, state: {named}")


_REASONS = {
    fast.NON_FINITE: "non-finite state",
    fast.BAD_VOLUME: "a chamber or gas volume reached zero (stroke outside the damper)",
    fast.SINGULAR: "singular iteration matrix",
}


def _check_grid(t: np.ndarray) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ValueError("t must be a 1-D, finite, strictly increasing time grid of at least 2 points")
    return t


def solve_fast(damper: Damper, t: np.ndarray, inputs: np.ndarray, u: np.ndarray,
               y0: np.ndarray | None = None) -> np.ndarray:
    """Fixed-step ROS2 on a uniform grid ``t``; ``inputs`` sampled on the grid, shape (len(t), 3)."""
    t = _check_grid(t)
    h = t[1] - t[0]
    if not np.allclose(np.diff(t), h, rtol=1e-9, atol=0.0):
        raise ValueError("the fast solver needs a uniform time grid t")
    inputs = np.ascontiguousarray(inputs, dtype=float)
    y = np.array(damper.initial_state() if y0 is None else y0, dtype=float)
    record = np.zeros((t.size, damper.n_states))
    ws = fast.Workspace(damper.n_states)
    status, done = fast.integrate(damper.rhs, damper.project, y, h, inputs, damper.packed,
                                  np.asarray(u, dtype=float), record, ws.f, ws.jac, ws.w, ws.piv, ws.k1, ws.k2, ws.ytmp)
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
        if options:
            raise ValueError(f"the fast solver takes no options, got {sorted(options)}")
        t = _check_grid(t)
        return solve_fast(damper, t, inputs(t), u, y0)
    if solver == "reference":
        return solve_reference(damper, t, inputs, u, y0, **options)
    raise ValueError(f"solver = {solver!r}: must be 'fast' or 'reference'")
