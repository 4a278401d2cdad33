"""Reference solver: scipy's implicit ``solve_ivp`` methods at tight tolerances.

It integrates the very same compiled right-hand side as the fast solver, with its exact
Jacobian and adaptive error control. The floating piston's stick-slip is integrated as a
hybrid system with located events: a sliding piston sticks where its relative speed
crosses zero; a stuck one breaks away where its load reaches the static friction. It is
slow (thousands of Python calls per cycle) and serves to validate the fast path.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..damper import model

_BREAKAWAY_SPEED = 1e-12  # m/s, seeds the sliding direction after a located breakaway


def solve(damper, t: np.ndarray, inputs, u: np.ndarray, y0: np.ndarray | None, error_cls,
          method: str = "Radau", rtol: float = 1e-8, atol_scale: float | None = None,
          max_step: float | None = None, stats: dict | None = None) -> np.ndarray:
    """Integrate on ``[t[0], t[-1]]`` and return the states at ``t``.

    ``atol`` per state is ``atol_scale * damper.state_scales`` (default ``atol_scale = rtol``).
    ``damper`` may also be a system that carries the damper's states last (the quarter car):
    it then gives ``head_index`` (of the head-side pressure state), ``damper_packed`` and
    ``tube_acceleration(t, y)`` besides the ``Damper`` attributes used here.
    If a dict ``stats`` is given, it receives the counts ``nfev``, ``njev``, ``nlu`` and
    ``segments`` (integrations between stick-slip events).
    """
    if method not in ("Radau", "BDF"):
        raise ValueError(f"method = {method!r}: must be an implicit method with a Jacobian, 'Radau' or 'BDF'")
    if not (0.0 < rtol < 1e-2):
        raise ValueError(f"rtol = {rtol!r}: must be in (0, 1e-2)")
    n = damper.n_states
    p, rhs, i_fp = damper.packed, damper.rhs, damper.fp_index
    # a system that carries the damper (the quarter car) names where the damper's head-side
    # pressure sits, its own packed damper parameters and the tube's acceleration (its states)
    i_gas, i_head = getattr(damper, "gas_index", n - 1), getattr(damper, "head_index", 1)
    pd = getattr(damper, "damper_packed", p)
    tube_acceleration = getattr(damper, "tube_acceleration", None)
    f_static = damper.params.floating_piston.static_friction_n
    f, jac = np.zeros(n), np.zeros((n, n))
    failure: list = []
    stuck = [False]
    direction = [0.0]  # sliding direction of the current segment

    def a_tube(tt: float, y: np.ndarray) -> float:
        if tube_acceleration is not None:
            return tube_acceleration(tt, y)
        return inputs(np.array([tt]))[0][2]

    def evaluate(tt: float, y: np.ndarray, want_jac: bool) -> None:
        status = rhs(y, inputs(np.array([tt]))[0], p, u, f, jac, want_jac)
        if status != model.OK:
            failure.append((tt, y.copy()))
            raise _Abort
        if stuck[0]:
            f[i_fp] = 0.0
            jac[i_fp, :] = 0.0
        else:  # keep the friction of this segment's direction, smooth through v_fp = 0
            acc, d_v, d_ph, d_vg = model.fp_sliding(y[i_fp], y[i_gas], y[i_head], a_tube(tt, y), pd, direction[0])
            f[i_fp] = acc
            if want_jac:
                jac[i_fp, i_fp], jac[i_fp, i_head], jac[i_fp, i_gas] = d_v, d_ph, d_vg

    def fun(tt: float, y: np.ndarray) -> np.ndarray:
        evaluate(tt, y, False)
        return f.copy()

    def jacobian(tt: float, y: np.ndarray) -> np.ndarray:
        evaluate(tt, y, True)
        return jac.copy()

    def load(tt: float, y: np.ndarray) -> float:
        return model.fp_load(y[i_gas], y[i_head], a_tube(tt, y), pd)

    def sticks(tt: float, y: np.ndarray) -> float:
        return y[i_fp]

    def breaks_away(tt: float, y: np.ndarray) -> float:
        return abs(load(tt, y)) - f_static

    sticks.terminal = True
    breaks_away.terminal = True
    breaks_away.direction = 1.0

    y = np.array(damper.initial_state() if y0 is None else y0, dtype=float)
    atol = (rtol if atol_scale is None else atol_scale) * damper.state_scales
    kwargs = {} if max_step is None else {"max_step": max_step}
    states = np.full((t.size, n), np.nan)
    t_now, k = float(t[0]), 0
    if t_now == t[0]:
        states[0], k = y, 1
    while k < t.size:
        if y[i_fp] == 0.0 and abs(load(t_now, y)) > f_static:
            y[i_fp] = np.sign(load(t_now, y)) * _BREAKAWAY_SPEED
        stuck[0] = y[i_fp] == 0.0
        direction[0] = np.sign(y[i_fp])
        event = breaks_away if stuck[0] else sticks
        try:
            sol = solve_ivp(fun, (t_now, t[-1]), y, method=method, t_eval=t[k:], rtol=rtol, atol=atol,
                            jac=jacobian, events=event, **kwargs)
        except _Abort:
            tt, yy = failure[-1]
            raise error_cls("a chamber or gas volume reached zero", tt, yy, damper.state_names) from None
        if sol.status == -1:
            y_last = sol.y[:, -1] if sol.y.size else y
            raise error_cls(f"solve_ivp failed ({sol.message})", sol.t[-1] if sol.t.size else t_now, y_last,
                            damper.state_names)
        if stats is not None:
            for key in ("nfev", "njev", "nlu"):
                stats[key] = stats.get(key, 0) + int(getattr(sol, key))
            stats["segments"] = stats.get("segments", 0) + 1
        m = len(sol.t)
        if m:
            states[k:k + m] = np.asarray(sol.y).T
        k += m
        if sol.status == 1:  # an event ended the segment
            t_now = float(sol.t_events[0][0])
            y = np.array(sol.y_events[0][0], dtype=float)
            # breakaway: slide off in the load's direction; a sliding piston stops here
            y[i_fp] = np.sign(load(t_now, y)) * _BREAKAWAY_SPEED if stuck[0] else 0.0
            if k < t.size and t[k] == t_now:
                states[k], k = y, k + 1
        elif k < t.size:
            raise error_cls("solve_ivp stopped early", sol.t[-1], sol.y[:, -1], damper.state_names)
    if not np.all(np.isfinite(states)):
        bad = int(np.argmax(~np.all(np.isfinite(states), axis=1)))
        raise error_cls("non-finite state", t[bad], states[bad], damper.state_names)
    return states


class _Abort(Exception):
    pass
