"""Fast fixed-step solver: the two-stage Rosenbrock method ROS2, compiled with numba.

ROS2 (Verwer, Spee, Blom and Hundsdorfer, SIAM J. Sci. Comput. 20, 1999) is L-stable and
second order for any Jacobian approximation (a W-method), so the stiff valve and chamber
modes (eigenvalues down to about -6e6 1/s, docs/model.md) are damped at steps of 1e-4 s and the
order survives the non-smooth switches (check valves, blow-off, stiction, cavitation).
With ``gamma = 1 + 1/sqrt(2)`` and ``W = I - gamma h J``::

    W k1 = f(t_n, y_n)
    W k2 = f(t_n + h, y_n + h k1) - 2 k1
    y_{n+1} = y_n + h (3/2 k1 + 1/2 k2)

Time-dependent inputs enter through the stage inputs at ``t_n`` and ``t_n + h`` (the method
treated as a W-method of the autonomised system, with the time column of ``J`` dropped).
All linear algebra is an in-place, allocation-free LU with partial pivoting.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._jit import CACHE

GAMMA = 1.0 + 1.0 / math.sqrt(2.0)

OK, NON_FINITE, BAD_VOLUME, SINGULAR = 0, 1, 2, 3


@njit(cache=CACHE)
def lu_factor(a: np.ndarray, piv: np.ndarray) -> int:
    """In-place LU factorisation with partial pivoting; returns SINGULAR on a zero pivot."""
    n = a.shape[0]
    for k in range(n):
        best, imax = abs(a[k, k]), k
        for i in range(k + 1, n):
            if abs(a[i, k]) > best:
                best, imax = abs(a[i, k]), i
        piv[k] = imax
        if best == 0.0 or not math.isfinite(best):
            return SINGULAR
        if imax != k:
            for j in range(n):
                a[k, j], a[imax, j] = a[imax, j], a[k, j]
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            if a[i, k] != 0.0:
                a[i, k] *= inv
                lik = a[i, k]
                for j in range(k + 1, n):
                    a[i, j] -= lik * a[k, j]
    return OK


@njit(cache=CACHE)
def lu_solve(a: np.ndarray, piv: np.ndarray, b: np.ndarray) -> None:
    """Solve ``A z = b`` in place with the factors of ``lu_factor``."""
    n = a.shape[0]
    for k in range(n):
        ip = piv[k]
        if ip != k:
            b[k], b[ip] = b[ip], b[k]
    for i in range(1, n):
        s = b[i]
        for j in range(i):
            s -= a[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= a[i, j] * b[j]
        b[i] = s / a[i, i]


class Workspace:
    """Preallocated arrays of one ROS2 integration (n states)."""

    def __init__(self, n: int) -> None:
        self.f = np.zeros(n)
        self.jac = np.zeros((n, n))
        self.w = np.zeros((n, n))
        self.piv = np.zeros(n, dtype=np.int64)
        self.k1 = np.zeros(n)
        self.k2 = np.zeros(n)
        self.ytmp = np.zeros(n)


@njit(cache=False)  # takes compiled functions as arguments: numba cannot cache those
def ros2_step(rhs, project, y: np.ndarray, h: float, inp0: np.ndarray, inp1: np.ndarray, p: np.ndarray,
              u: np.ndarray, f: np.ndarray, jac: np.ndarray, w: np.ndarray, piv: np.ndarray,
              k1: np.ndarray, k2: np.ndarray, ytmp: np.ndarray) -> int:
    """Advance ``y`` in place by one ROS2 step of size ``h``.

    ``rhs(y, inp, p, u, f, jac, want_jac) -> status`` is a compiled right-hand side;
    ``inp0``/``inp1`` are its inputs at the start and end of the step;
    ``project(y_old, y_new)`` applies the model's constraints after the step (closed check
    valves, stiction).
    Returns a status code; ``y`` is left unchanged unless the step succeeded.
    """
    n = y.shape[0]
    st = rhs(y, inp0, p, u, f, jac, True)
    if st != OK:
        return st
    gh = GAMMA * h
    for i in range(n):
        for j in range(n):
            w[i, j] = -gh * jac[i, j]
        w[i, i] += 1.0
    if lu_factor(w, piv) != OK:
        return SINGULAR
    for i in range(n):
        k1[i] = f[i]
    lu_solve(w, piv, k1)
    for i in range(n):
        ytmp[i] = y[i] + h * k1[i]
    # the stage state obeys the constraints too, so no stage evaluates friction or valve flow
    # beyond a switch that the step has not yet decided to take
    project(y, ytmp)
    st = rhs(ytmp, inp1, p, u, f, jac, False)
    if st != OK:
        return st
    for i in range(n):
        k2[i] = f[i] - 2.0 * k1[i]
    lu_solve(w, piv, k2)
    for i in range(n):
        yi = y[i] + h * (1.5 * k1[i] + 0.5 * k2[i])
        if not math.isfinite(yi):
            return NON_FINITE
        ytmp[i] = yi
    project(y, ytmp)
    for i in range(n):
        y[i] = ytmp[i]
    return OK


@njit(cache=False)  # takes compiled functions as arguments: numba cannot cache those
def integrate(rhs, project, y: np.ndarray, h: float, inputs: np.ndarray, p: np.ndarray, u: np.ndarray,
              record: np.ndarray, f: np.ndarray, jac: np.ndarray, w: np.ndarray,
              piv: np.ndarray, k1: np.ndarray, k2: np.ndarray, ytmp: np.ndarray) -> tuple[int, int]:
    """Integrate over a grid of inputs ``inputs[k] = inp(t0 + k h)`` with fixed steps.

    Writes the state after every step into ``record[k]`` (``record[0]`` = initial state).
    Returns ``(status, steps_done)``; on failure ``y`` holds the last good state.
    """
    n_steps = inputs.shape[0] - 1
    record[0, :] = y
    for k in range(n_steps):
        st = ros2_step(rhs, project, y, h, inputs[k], inputs[k + 1], p, u, f, jac, w, piv, k1, k2, ytmp)
        if st != OK:
            return st, k
        record[k + 1, :] = y
    return OK, n_steps
