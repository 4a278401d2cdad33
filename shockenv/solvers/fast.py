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
All linear algebra is an in-place, allocation-free LU: of the iteration matrix ``W`` without
pivoting while its pivots stay near its diagonal (``factor_iteration_matrix``), else with partial
pivoting.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._jit import NJIT, NJIT_UNCACHED
from .._nrt import borrowed

GAMMA = 1.0 + 1.0 / math.sqrt(2.0)

OK, NON_FINITE, BAD_VOLUME, SINGULAR = 0, 1, 2, 3
#: ``_factor_w``'s answer that ``W`` needs partial pivoting (never returned by the solver)
NEEDS_PIVOTING = -1

# --- error-control settings: one flat float vector (``tolerances``) ---------------------------
#: layout of the settings vector: relative tolerance, smallest step [s], largest step [s], how many
#: steps may reuse one factorised iteration matrix (``ros2_interval``; 0: a fresh Jacobian every
#: step), then one absolute tolerance per state, then one weight per state of the relative part
#: (0: the state's absolute level means nothing, e.g. a chamber pressure sitting on the gas charge)
T_RTOL, T_HMIN, T_HMAX, T_REUSE = range(4)
N_TOL_HEAD = 4
#: step-size controller: safety factor, largest growth and shrink per step (Hairer-Wanner II, IV.8)
SAFETY, GROW_MAX, SHRINK_MIN = 0.9, 4.0, 0.2
#: a step across a branch switch must meet tolerances this many times tighter
SWITCH_GAIN = 4.0
#: a step within this factor of the smallest (``tol[T_HMIN]``) counts as the smallest (rounding)
MIN_STEP_SLACK = 1.0 + 1e-9
#: the most steps ``tolerances`` lets reuse one factorised iteration matrix
MAX_JACOBIAN_REUSE = 64
#: with reuse on, a step that the controller would grow by less than this factor keeps its size,
#: so that the next step can reuse its factorisation (the rule of Hairer and Wanner's RADAU5)
REUSE_HOLD = 1.2
#: layout of ``ros2_interval``'s record of the factorised iteration matrix in ``w``/``piv``: its step
#: size (0: none to reuse), the branch bitmask where its Jacobian was taken, the steps that reused it,
#: and whether the system allows reuse at all (1, set by the caller; ``reset_w_state``)
W_H, W_BRANCHES, W_USES, W_ALLOW = range(4)
N_W_STATE = 4


def tolerances(rtol: float, atol: np.ndarray, relative: np.ndarray | None = None, h_min_s: float = 1e-9,
               h_max_s: float = 1.0, jacobian_reuse: int = 0) -> np.ndarray:
    """Pack the error-control settings into the flat vector the compiled stepper reads: a state's
    error is measured against ``atol_i + rtol * relative_i * |y_i|`` (``relative`` defaults to 1);
    ``jacobian_reuse`` steps may follow each factorisation of the iteration matrix (``ros2_interval``)."""
    check_jacobian_reuse(jacobian_reuse)
    atol = np.asarray(atol, dtype=float)
    rel = np.ones(atol.size) if relative is None else np.asarray(relative, dtype=float)
    if not (0.0 < rtol < 1.0) or not np.all(atol > 0.0) or not (0.0 < h_min_s < h_max_s) or rel.shape != atol.shape:
        raise ValueError(f"tolerances: need 0 < rtol < 1, atol > 0, one relative weight per state and "
                         f"0 < h_min < h_max (got rtol={rtol!r}, h_min_s={h_min_s!r}, h_max_s={h_max_s!r})")
    n = atol.size
    out = np.empty(N_TOL_HEAD + 2 * n)
    out[T_RTOL], out[T_HMIN], out[T_HMAX], out[T_REUSE] = rtol, h_min_s, h_max_s, jacobian_reuse
    out[N_TOL_HEAD:N_TOL_HEAD + n] = atol
    out[N_TOL_HEAD + n:] = rtol * rel
    return out


def check_jacobian_reuse(value, name: str = "jacobian_reuse") -> int:
    """``value`` if it is a whole number of steps in [0, ``MAX_JACOBIAN_REUSE``]; else ``ValueError``
    naming ``name`` and the value."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 0 <= value <= MAX_JACOBIAN_REUSE:
        raise ValueError(f"{name} = {value!r}: must be a whole number of steps from 0 (a fresh Jacobian every "
                         f"step) to {MAX_JACOBIAN_REUSE}")
    return int(value)


@njit(**NJIT)
def reset_w_state(w_state: np.ndarray, allow_reuse: bool) -> None:
    """Set ``ros2_interval``'s ``w_state`` (``N_W_STATE`` entries) to nothing factorised yet, reuse
    allowed or not. (The env kernel keeps it in a preallocated row: an array allocated in the
    compiled control step made the whole step 13 % slower in paired rounds.)"""
    for i in range(N_W_STATE):
        w_state[i] = 0.0
    w_state[W_ALLOW] = 1.0 if allow_reuse else 0.0


@njit(inline="always", **NJIT)
def _eliminate(a: np.ndarray, k: int, n: int) -> None:
    # column k below its pivot a[k, k]: the multipliers, and the rows below updated with them
    # (a row whose multiplier is zero is skipped: the models' W are sparse)
    inv = 1.0 / a[k, k]
    for i in range(k + 1, n):
        if a[i, k] != 0.0:
            a[i, k] *= inv
            lik = a[i, k]
            for j in range(k + 1, n):
                a[i, j] -= lik * a[k, j]


@njit(inline="always", **NJIT)
def _factor(a: np.ndarray, piv: np.ndarray, n: int) -> int:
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
        _eliminate(a, k, n)
    return OK


#: the unpivoted factorisation of ``W`` is kept while every pivot stays within these factors of
#: the diagonal entry it came from, else ``W`` is factorised again with partial pivoting. The
#: factors' rounding error grows about as the pivot's departure (a pivot 1e6 x its entry carries
#: ~1e-10 of relative error); the models' pivots stayed within 0.058 and 2.0e3 of theirs on the
#: env's roads, events and entrained air at steps of 1e-7 to 1e-3 s (2e3: the floating piston's
#: row at 1e-3 s, its inertia eliminated against the head-side oil)
PIVOT_SHRINK, PIVOT_GROWTH = 1e-6, 1e6


@njit(inline="always", **NJIT)
def _build_w(jac: np.ndarray, gh: float, w: np.ndarray, n: int) -> None:
    # the diagonal as one expression: with the size a constant (the loops unrolled) LLVM would
    # otherwise fuse -gh J_ii and the + 1 into one multiply-add where the general loop rounds twice
    for i in range(n):
        for j in range(n):
            w[i, j] = -gh * jac[i, j]
        w[i, i] = 1.0 - gh * jac[i, i]


@njit(inline="always", **NJIT)
def _factor_w(jac: np.ndarray, gh: float, w: np.ndarray, piv: np.ndarray, n: int) -> int:
    # W = I - gh J in w, eliminated in its own order. Partial pivoting picks rows by the sizes of
    # entries in mixed units (Pa, m, m^3/s), which says nothing about stability: a diagonal
    # scaling of the states leaves this elimination (and each pivot) the same. A pivot that has
    # left the range of its diagonal entry says the order is unsafe, and the caller pivots.
    _build_w(jac, gh, w, n)
    for k in range(n):
        piv[k] = k
    for k in range(n):
        d, d0 = abs(w[k, k]), abs(1.0 - gh * jac[k, k])
        if not (d > PIVOT_SHRINK * d0 and d < PIVOT_GROWTH * d0):  # NaN fails it too
            return NEEDS_PIVOTING
        _eliminate(w, k, n)
    return OK


@njit(inline="always", **NJIT)
def _solve(a: np.ndarray, piv: np.ndarray, b: np.ndarray, n: int) -> None:
    # column by column: each solved entry updates those after it, independent updates instead
    # of one long chain of sums per entry. A zero entry updates nothing (b - a * 0 is b), so
    # it is not tested for, and the loops of a constant size unroll.
    for k in range(n):
        ip = piv[k]
        if ip != k:
            b[k], b[ip] = b[ip], b[k]
    for j in range(n - 1):
        bj = b[j]
        for i in range(j + 1, n):
            b[i] -= a[i, j] * bj
    for j in range(n - 1, -1, -1):
        bj = b[j] / a[j, j]
        b[j] = bj
        for i in range(j):
            b[i] -= a[i, j] * bj


def _lu_kernels(n: int):
    """``(factor, solve, factor_w)`` of ``n x n`` systems: ``_factor``, ``_solve`` and ``_factor_w`` compiled with the
    size a constant, so LLVM unrolls their loops (a solve of the 12-state car took 205 ns with
    the size read at run time, 112 ns unrolled). The arithmetic and its order are the same.

    Each copy gets a name of its own, hence a numba cache index of its own: copies that shared
    one (same name and line, same signature, told apart by their closure's ``n`` only) could be
    given one data file by two processes compiling at once (numba numbers the data files from
    the index each process read), and a third process then loaded the 8-state kernel for the
    12-state one: the benchmark's process pool failed every episode on a cold cache."""

    def factor(a: np.ndarray, piv: np.ndarray) -> int:
        return _factor(a, piv, n)

    def solve(a: np.ndarray, piv: np.ndarray, b: np.ndarray) -> None:
        _solve(a, piv, b, n)

    def factor_w(jac: np.ndarray, gh: float, w: np.ndarray, piv: np.ndarray) -> int:
        return _factor_w(jac, gh, w, piv, n)

    factor.__name__ = factor.__qualname__ = f"lu_factor_{n}"
    solve.__name__ = solve.__qualname__ = f"lu_solve_{n}"
    factor_w.__name__ = factor_w.__qualname__ = f"factor_w_{n}"
    return njit(**NJIT)(factor), njit(**NJIT)(solve), njit(**NJIT)(factor_w)


# the models' state counts: the damper alone (reduced 4, full 8) and in the quarter car (+4),
# each also with a mount bushing (+1); other sizes read their size at run time
_factor_4, _solve_4, _factor_w_4 = _lu_kernels(4)
_factor_5, _solve_5, _factor_w_5 = _lu_kernels(5)
_factor_8, _solve_8, _factor_w_8 = _lu_kernels(8)
_factor_9, _solve_9, _factor_w_9 = _lu_kernels(9)
_factor_12, _solve_12, _factor_w_12 = _lu_kernels(12)
_factor_13, _solve_13, _factor_w_13 = _lu_kernels(13)


@njit(**NJIT)
def lu_factor(a: np.ndarray, piv: np.ndarray) -> int:
    """In-place LU factorisation with partial pivoting; returns SINGULAR on a zero pivot."""
    n = a.shape[0]
    if n == 12:
        return _factor_12(a, piv)
    if n == 8:
        return _factor_8(a, piv)
    if n == 4:
        return _factor_4(a, piv)
    if n == 13:
        return _factor_13(a, piv)
    if n == 9:
        return _factor_9(a, piv)
    if n == 5:
        return _factor_5(a, piv)
    return _factor(a, piv, n)


@njit(**NJIT)
def _unpivoted_w(jac: np.ndarray, gh: float, w: np.ndarray, piv: np.ndarray) -> int:
    n = w.shape[0]
    if n == 12:
        return _factor_w_12(jac, gh, w, piv)
    if n == 8:
        return _factor_w_8(jac, gh, w, piv)
    if n == 4:
        return _factor_w_4(jac, gh, w, piv)
    if n == 13:
        return _factor_w_13(jac, gh, w, piv)
    if n == 9:
        return _factor_w_9(jac, gh, w, piv)
    if n == 5:
        return _factor_w_5(jac, gh, w, piv)
    return _factor_w(jac, gh, w, piv, n)


@njit(**NJIT)
def factor_iteration_matrix(jac: np.ndarray, gh: float, w: np.ndarray, piv: np.ndarray) -> int:
    """``W = I - gh J`` factorised in place into ``w``/``piv`` for ``lu_solve``; returns OK or SINGULAR.

    Eliminated without pivoting (``piv`` the identity) while every pivot stays within
    ``PIVOT_SHRINK`` .. ``PIVOT_GROWTH`` of its diagonal entry, else rebuilt and factorised with
    partial pivoting (``lu_factor``). The unpivoted factorisation of the models' ``W`` took about
    half the time of the pivoted one (no row exchange fills the sparse pattern;
    scripts/bench_trial.py). A rounding error of the factors is the exact factorisation of a
    nearby ``W``, i.e. of a nearby Jacobian, which ROS2, a W-method, tolerates at its full order.
    """
    st = _unpivoted_w(jac, gh, w, piv)
    if st == OK:
        return OK
    n = w.shape[0]
    _build_w(jac, gh, w, n)
    return lu_factor(w, piv)


@njit(**NJIT)
def lu_solve(a: np.ndarray, piv: np.ndarray, b: np.ndarray) -> None:
    """Solve ``A z = b`` in place with the factors of ``lu_factor``."""
    n = a.shape[0]
    if n == 12:
        _solve_12(a, piv, b)
    elif n == 8:
        _solve_8(a, piv, b)
    elif n == 4:
        _solve_4(a, piv, b)
    elif n == 13:
        _solve_13(a, piv, b)
    elif n == 9:
        _solve_9(a, piv, b)
    elif n == 5:
        _solve_5(a, piv, b)
    else:
        _solve(a, piv, b, n)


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


@njit(**NJIT_UNCACHED)  # takes compiled functions as arguments: numba cannot cache those
def _ros2_stages(rhs, project, y: np.ndarray, h: float, inp0: np.ndarray, inp1: np.ndarray, p: np.ndarray,
                 u: np.ndarray, f: np.ndarray, jac: np.ndarray, w: np.ndarray, piv: np.ndarray, k1: np.ndarray,
                 k2: np.ndarray, ytmp: np.ndarray, have_jac: bool, reuse_w: bool = False) -> int:
    """The two stages of one ROS2 step of size ``h`` from ``y`` (untouched): the new state in
    ``ytmp`` (not yet projected), the stage increments in ``k1`` and ``k2``. Returns a status.
    ``f`` and ``jac`` are left holding the rate and Jacobian at ``(y, inp0)``; ``have_jac`` says
    they already do (a retry of a rejected step from the same point), which saves evaluating them.
    ``reuse_w``: ``w`` and ``piv`` already hold ``I - gamma h J`` factorised for this ``h`` with a
    Jacobian taken earlier; only the rate is evaluated (``jac`` is left as it was)."""
    n = y.shape[0]
    if reuse_w or not have_jac:  # one call site: the right-hand side is inlined once per call site
        st = rhs(y, inp0, p, u, f, jac, not reuse_w)
        if st != OK:
            return st
    if not reuse_w and factor_iteration_matrix(jac, GAMMA * h, w, piv) != OK:
        return SINGULAR
    for i in range(n):
        k1[i] = f[i]
    lu_solve(w, piv, k1)
    for i in range(n):
        ytmp[i] = y[i] + h * k1[i]
    # the stage state obeys the constraints too, so no stage evaluates friction or valve flow
    # beyond a switch that the step has not yet decided to take
    project(y, ytmp)
    st = rhs(ytmp, inp1, p, u, k2, jac, False)  # the stage rate into k2: f stays the first stage's
    if st != OK:
        return st
    for i in range(n):
        k2[i] -= 2.0 * k1[i]
    lu_solve(w, piv, k2)
    for i in range(n):
        yi = y[i] + h * (1.5 * k1[i] + 0.5 * k2[i])
        if not math.isfinite(yi):
            return NON_FINITE
        ytmp[i] = yi
    return OK


@njit(**NJIT_UNCACHED)  # takes compiled functions as arguments: numba cannot cache those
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
    st = _ros2_stages(rhs, project, y, h, inp0, inp1, p, u, f, jac, w, piv, k1, k2, ytmp, False)
    if st != OK:
        return st
    project(y, ytmp)
    for i in range(y.shape[0]):
        y[i] = ytmp[i]
    return OK


@njit(**NJIT_UNCACHED)  # takes compiled functions as arguments: numba cannot cache those
def ros2_trial(rhs, project, weigh, y: np.ndarray, h: float, inp0: np.ndarray, inp1: np.ndarray, p: np.ndarray,
               u: np.ndarray, f: np.ndarray, jac: np.ndarray, w: np.ndarray, piv: np.ndarray, k1: np.ndarray,
               k2: np.ndarray, ytmp: np.ndarray, tol: np.ndarray, have_jac: bool,
               reuse_w: bool = False) -> tuple[int, float]:
    """One ROS2 step of size ``h`` from ``y`` into ``ytmp`` (``y`` untouched) with its error.

    The embedded first-order solution is the linearly implicit Euler step ``y + h k1`` that
    ROS2 computes on the way (Verwer et al. 1999, Sect. 2), so the local error estimate is
    ``h (k1 + k2) / 2`` at no extra cost. ``weigh(y, y_new, inp1, p, est)`` may scale the
    estimate's components in place first (the damper measures its chamber pressures by the oil
    volume they stand for, ``model.weigh_chamber_errors``). Returned as its largest component
    scaled by ``atol_i + rtol_i max(|y_i|, |y_new_i|)`` (max norm: no state can hide in an
    average); ``err <= 1`` accepts the step. ``have_jac``: ``f`` and ``jac`` already hold the
    rate and Jacobian at ``(y, inp0)``; ``reuse_w``: ``w`` and ``piv`` hold the iteration matrix
    factorised for ``h`` (``_ros2_stages``). Returns ``(status, err)``.
    """
    st = _ros2_stages(rhs, project, y, h, inp0, inp1, p, u, f, jac, w, piv, k1, k2, ytmp, have_jac, reuse_w)
    if st != OK:
        return st, math.inf
    n = y.shape[0]
    # the estimate, kept in k2. (Filtering it through W^-1, Shampine's remedy for stiff
    # components, was measured to hide cavitation errors: 2.9 % force NRMSE at 75 Hz.)
    for i in range(n):
        k2[i] = 0.5 * h * (k1[i] + k2[i])
    weigh(y, ytmp, inp1, p, k2)
    err = 0.0
    for i in range(n):
        e = abs(k2[i]) / (tol[N_TOL_HEAD + i] + tol[N_TOL_HEAD + n + i] * max(abs(y[i]), abs(ytmp[i])))
        if e > err:
            err = e
    project(y, ytmp)
    return OK, err


@njit(**NJIT_UNCACHED)  # takes compiled functions as arguments: numba cannot cache those
def ros2_interval(rhs, project, branches, weigh, y: np.ndarray, h_out: float, inp_a: np.ndarray, inp_b: np.ndarray,
                  p: np.ndarray, u: np.ndarray, f: np.ndarray, jac: np.ndarray, w: np.ndarray, piv: np.ndarray,
                  k1: np.ndarray, k2: np.ndarray, ytmp: np.ndarray, inp0: np.ndarray, inp1: np.ndarray,
                  tol: np.ndarray, h_try: float, w_state: np.ndarray) -> tuple[int, float, int, int, int, int]:
    """Advance ``y`` in place over one output interval ``h_out`` with error-controlled ROS2 steps.

    The inputs vary linearly from ``inp_a`` to ``inp_b`` over the interval (``inp0``/``inp1``
    are scratch rows of the same length); the last step lands exactly on its end. Each step is
    accepted when its error estimate (``ros2_trial``, scaled by ``weigh``) is within the
    tolerances ``tol`` (``tolerances``) and, if a valve, check-valve, stiction or cavitation branch
    (``branches(y, p, u) -> bitmask``) switched within it, also its error against four times
    tighter tolerances: the estimate of a step across a switch sees only the smooth parts on
    either side, so such steps are kept short. A step that fails (a chamber volume or a
    non-finite state at a trial point) is retried shorter. ``h_try`` is the first step tried.

    The smallest step ``tol[T_HMIN]`` is the resolution of the control: a step it would shorten
    below that is tried at ``tol[T_HMIN]``, and a trial of that size that succeeds is taken
    whatever its estimate (and counted); the interval fails only if it does not succeed. At the
    model's non-smooth points the rate itself jumps (a valve's compliance as its disk lifts:
    1.4e9 against 2.8e8 Pa/s on either side of a blow-off; Coulomb friction at rest; a check valve
    closing), so the estimate of a step across one is of the order of the step times the jump,
    not of its square: at tight tolerances (rtol ~1e-6) no step above the minimum meets it, and a
    1e-9 s step across the blow-off moves its valve pressure by about 1 Pa.

    Jacobian reuse (``tol[T_REUSE]`` > 0): ROS2 keeps its order with any approximation of the
    Jacobian in ``W = I - gamma h J`` (a W-method, Verwer et al. 1999), so a step of the same size
    on the same side of every switch may reuse the factorised ``W`` of an earlier step, up to
    ``tol[T_REUSE]`` times: it evaluates the rate only (no Jacobian, no factorisation). A stale
    ``W`` shows in the error estimate like any other error; a reusing step that is rejected or
    fails is retried at the same size with a fresh Jacobian. A step the controller would grow by
    less than ``REUSE_HOLD`` keeps its size instead, so that its factorisation can be reused.
    ``w_state`` (``reset_w_state``: ``W_H``, ``W_BRANCHES``, ``W_USES``, ``W_ALLOW``) records what
    ``w`` and ``piv`` hold, so the caller keeps it with them from interval to interval and zeroes
    ``W_H`` when anything else writes them; ``W_ALLOW`` = 0 turns reuse off for this system.

    Returns ``(status, next step to try, accepted steps, rejected steps, factorisations, steps
    taken at the minimum over the tolerance)``; on a failure (the status of a trial of the
    smallest step that failed: a chamber volume or a non-finite state at a trial point, a singular
    ``W``) ``y`` holds the last accepted state.
    """
    h_min, h_max = tol[T_HMIN], tol[T_HMAX]
    max_uses = tol[T_REUSE] if w_state[W_ALLOW] > 0.0 else 0.0
    m = inp_a.shape[0]
    t = 0.0
    h = min(max(h_try, h_min), h_max, h_out)
    n_acc, n_rej, n_lu, n_min = 0, 0, 0, 0
    last_rejected = False
    have_jac = False  # f and jac hold the rate and Jacobian at (y, inp0): a retry reuses them
    b_now = branches(y, p, u)
    while True:
        remaining = h_out - t
        last = h >= remaining * (1.0 - 1e-12) or t + 1.05 * h >= h_out
        h_step = remaining if last else h
        th0 = t / h_out
        th1 = 1.0 if last else (t + h_step) / h_out
        for i in range(m):
            inp0[i] = inp_a[i] + th0 * (inp_b[i] - inp_a[i])
            inp1[i] = inp_a[i] + th1 * (inp_b[i] - inp_a[i])
        reuse = (not have_jac and w_state[W_USES] < max_uses and w_state[W_H] == h_step
                 and w_state[W_BRANCHES] == b_now)
        st, err = ros2_trial(rhs, project, weigh, y, h_step, inp0, inp1, p, u, f, jac, w, piv, k1, k2, ytmp, tol,
                             have_jac, reuse)
        if reuse:
            w_state[W_USES] += 1.0
        else:
            n_lu += 1
            # a failed stage may have left w unfactorised (or holding an earlier step's W)
            w_state[W_H] = h_step if st == OK else 0.0
            w_state[W_BRANCHES], w_state[W_USES] = b_now, 0.0
        b_new = b_now
        if st == OK and err <= 1.0:
            b_new = branches(ytmp, p, u)
            if b_new != b_now:
                err *= SWITCH_GAIN  # a switch inside the step: hold it to tighter tolerances (see above)
        at_min = st == OK and err > 1.0 and not reuse and h_step <= h_min * MIN_STEP_SLACK
        if at_min:  # the smallest step, over the tolerance: taken (see above)
            b_new = branches(ytmp, p, u)
            n_min += 1
        if st == OK and (err <= 1.0 or at_min):
            b_now = b_new
            for i in range(y.shape[0]):
                y[i] = ytmp[i]
            n_acc += 1
            fac = GROW_MAX if err == 0.0 else min(GROW_MAX, max(SHRINK_MIN, SAFETY / math.sqrt(err)))
            if last_rejected:
                fac = min(fac, 1.0)
            if at_min:
                fac = 1.0  # its estimate says nothing of the next step's: that starts from the smallest
            last_rejected = False
            have_jac = False
            if max_uses > 0 and 1.0 <= fac <= REUSE_HOLD:
                fac = 1.0  # hold the size that has a factorisation (an accepted step's W is for h_step)
            if last:  # the next interval starts from the proposal, not a shortened final step
                return OK, min(h if h_step < h else h_step * fac, h_max), n_acc, n_rej, n_lu, n_min
            h_new = min(h_step * fac, h_max)
            t += h_step
            h = h_new
        else:
            n_rej += 1
            last_rejected = True
            if reuse:  # the reused W may be to blame: the same step again with a fresh Jacobian
                w_state[W_H] = 0.0
                continue
            # a retry starts from the same state and inputs (t stays): the first stage's rate and
            # Jacobian are still valid unless that stage itself failed (its status is not OK then)
            have_jac = st == OK
            fac = SHRINK_MIN if st != OK else max(SHRINK_MIN, SAFETY / math.sqrt(err))
            h = h_step * fac
            if h < h_min:
                # a trial of the smallest step that got here failed (st != OK): one that succeeded was taken
                if h_step <= h_min * MIN_STEP_SLACK:
                    return st, h, n_acc, n_rej, n_lu, n_min
                h = h_min  # the smallest step gets its trial before the interval fails


@njit(**NJIT_UNCACHED)  # takes compiled functions as arguments: numba cannot cache those
def integrate_adaptive(rhs, project, branches, weigh, y: np.ndarray, h: float, inputs: np.ndarray, p: np.ndarray,
                       u: np.ndarray, record: np.ndarray, f: np.ndarray, jac: np.ndarray, w: np.ndarray,
                       piv: np.ndarray, k1: np.ndarray, k2: np.ndarray, ytmp: np.ndarray, inp0: np.ndarray,
                       inp1: np.ndarray, tol: np.ndarray, counts: np.ndarray,
                       allow_reuse: bool = True) -> tuple[int, int]:
    """``integrate`` with error control: the grid of ``inputs`` (spacing ``h``) is the output
    grid, each interval covered by ``ros2_interval`` (inputs linear in between). ``counts``
    receives the accepted and rejected steps and, if it has a third entry, the factorisations
    of the iteration matrix, a fourth, the steps taken at the minimum over the tolerance
    (``ros2_interval``); ``allow_reuse`` = False takes a fresh Jacobian every step whatever
    ``tol[T_REUSE]`` says. Returns ``(status, intervals_done)``."""
    # the rows taken below skip numba's reference counts (_nrt.borrowed)
    y, inputs, p, u, record, f, jac, w = borrowed(y), borrowed(inputs), borrowed(p), borrowed(u), borrowed(record), \
        borrowed(f), borrowed(jac), borrowed(w)
    piv, k1, k2, ytmp, inp0, inp1, tol = borrowed(piv), borrowed(k1), borrowed(k2), borrowed(ytmp), borrowed(inp0), \
        borrowed(inp1), borrowed(tol)
    n_steps = inputs.shape[0] - 1
    record[0, :] = y
    h_try = h
    w_state = np.empty(N_W_STATE)
    reset_w_state(w_state, allow_reuse)
    for k in range(n_steps):
        st, h_try, acc, rej, lu, at_min = ros2_interval(rhs, project, branches, weigh, y, h, inputs[k],
                                                        inputs[k + 1], p, u, f, jac, w, piv, k1, k2, ytmp, inp0,
                                                        inp1, tol, h_try, w_state)
        counts[0] += acc
        counts[1] += rej
        if counts.shape[0] > 2:
            counts[2] += lu
        if counts.shape[0] > 3:
            counts[3] += at_min
        if st != OK:
            return st, k
        record[k + 1, :] = y
    return OK, n_steps


@njit(**NJIT_UNCACHED)  # takes compiled functions as arguments: numba cannot cache those
def integrate(rhs, project, y: np.ndarray, h: float, inputs: np.ndarray, p: np.ndarray, u: np.ndarray,
              record: np.ndarray, f: np.ndarray, jac: np.ndarray, w: np.ndarray,
              piv: np.ndarray, k1: np.ndarray, k2: np.ndarray, ytmp: np.ndarray) -> tuple[int, int]:
    """Integrate over a grid of inputs ``inputs[k] = inp(t0 + k h)`` with fixed steps.

    Writes the state after every step into ``record[k]`` (``record[0]`` = initial state).
    Returns ``(status, steps_done)``; on failure ``y`` holds the last good state.
    """
    y, inputs, p, u, record, f, jac, w = borrowed(y), borrowed(inputs), borrowed(p), borrowed(u), borrowed(record), \
        borrowed(f), borrowed(jac), borrowed(w)
    piv, k1, k2, ytmp = borrowed(piv), borrowed(k1), borrowed(k2), borrowed(ytmp)
    n_steps = inputs.shape[0] - 1
    record[0, :] = y
    for k in range(n_steps):
        st = ros2_step(rhs, project, y, h, inputs[k], inputs[k + 1], p, u, f, jac, w, piv, k1, k2, ytmp)
        if st != OK:
            return st, k
        record[k + 1, :] = y
    return OK, n_steps
