"""Compiled control step of the environment: actuator, physics substeps, reward sums.

One control step of one car (``advance_one``) runs the valve actuator and ``n_sub`` ROS2
substeps of the quarter car with its damper, filters the body acceleration with the ISO 2631-1
Wk weighting at the physics rate, and writes a ``report`` row (layout ``R_*``). The batched
form runs many cars in parallel over the cores; both call the same per-car code, so a car in
a batch follows exactly the trajectory it would follow alone.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .._jit import NJIT
from ..damper import model as dm
from .._nrt import borrowed
from ..solvers.fast import N_W_STATE, OK, T_HMAX, T_RTOL, reset_w_state, ros2_interval, ros2_step
from ..vehicle import quarter_car as qc

# report row layout (the last four: the solver's work in the control step, as counts)
(R_ZS, R_VS, R_ZU, R_VU, R_X, R_V, R_AS, R_AU, R_PR, R_PH, R_PG, R_FD, R_FT, R_U0, R_U1, R_U2, R_U3,
 R_AW2, R_AS2, R_TYRE2, R_BUMP2, R_ANY_BUMP, R_ANY_LIFT, R_ANY_CAV, R_ZR, R_BO_R, R_BO_C, R_POR, R_POC,
 R_PEAK_P, R_AW4, R_AWPEAK, R_EDISS, R_OIL, R_N_STEPS, R_N_REJECTED, R_N_FACTORS, R_N_AT_MIN) = range(38)
N_REPORT = 38

# actuator parameter layout
A_TAU_UP, A_TAU_DOWN, A_RATE = range(3)
# command map: one row per valve command slot (P_bo reb, P_bo comp, bleed reb, bleed comp)
M_CHAN, M_LO, M_HI, M_LOG, M_FIXED = range(5)


@njit(**NJIT)
def _command(c: np.ndarray, cmd_map: np.ndarray, u: np.ndarray) -> None:
    """Physical valve command from the normalised actuator states (0 soft .. 1 firm)."""
    for s in range(4):
        ch = int(cmd_map[s, M_CHAN])
        if ch < 0:
            u[s] = cmd_map[s, M_FIXED]
        elif cmd_map[s, M_LOG] > 0.0:
            u[s] = cmd_map[s, M_LO] * (cmd_map[s, M_HI] / cmd_map[s, M_LO]) ** c[ch]
        else:
            u[s] = cmd_map[s, M_LO] + (cmd_map[s, M_HI] - cmd_map[s, M_LO]) * c[ch]


@njit(**NJIT)
def _actuate(c: np.ndarray, target: np.ndarray, h: float, act: np.ndarray, gain_up: float, gain_down: float) -> bool:
    """First-order lag towards the held target with a rate limit (exact over one substep);
    ``gain_up``/``gain_down`` are ``1 - exp(-h / tau)`` of firming and softening, computed once
    per control step. Returns whether any actuator moved (the valve command is otherwise unchanged)."""
    moved = False
    lim = act[A_RATE] * h
    for i in range(c.shape[0]):
        err = target[i] - c[i]
        if err == 0.0:
            continue
        dc = err * (gain_up if err > 0.0 else gain_down)
        if dc > lim:
            dc = lim
        elif dc < -lim:
            dc = -lim
        c[i] += dc
        moved = True
    return moved


@njit(**NJIT)
def _wk(a: float, sos: np.ndarray, z: np.ndarray) -> float:
    """Cascade of biquads (transposed direct form II): the Wk weighting, sample by sample."""
    x = a
    for s in range(sos.shape[0]):
        b0, b1, b2, a1, a2 = sos[s, 0], sos[s, 1], sos[s, 2], sos[s, 4], sos[s, 5]
        out = b0 * x + z[s, 0]
        z[s, 0] = b1 * x - a1 * out + z[s, 1]
        z[s, 1] = b2 * x - a2 * out
        x = out
    return x


#: shape of a car's solver scratch ``inps`` (``advance_one``): two rows of road input, one ``w_state``
SCRATCH_ROWS, SCRATCH_WIDTH = 3, max(2, N_W_STATE)

#: typical magnitudes of the car's states (z_s [m], zdot_s [m/s], z_u [m], zdot_u [m/s]) for the
#: absolute tolerances of the error control
CAR_STATE_SCALES = np.array([1e-2, 1e-1, 1e-2, 1e-1])


def solver_tolerances(config) -> np.ndarray:
    """The ``tol`` vector of ``advance_one`` for an ``EnvConfig``: error control at
    ``config.solver_rtol`` (absolute tolerances ``rtol`` times the state scales) with
    ``config.solver_jacobian_reuse`` when ``config.solver_mode == "adaptive"``, all zero (fixed
    steps) when ``"fixed"``."""
    from ..damper import Damper
    from ..solvers import fast_tolerances

    damper = Damper(config.damper, config.fidelity)
    tol = fast_tolerances(damper, config.solver_rtol, car_scales=CAR_STATE_SCALES,
                          jacobian_reuse=config.solver_jacobian_reuse)
    tol[T_HMAX] = config.physics_step_s
    if config.solver_mode == "fixed":
        tol[:] = 0.0
    return tol


@njit(**NJIT)
def advance_one(full: bool, y: np.ndarray, k0: int, n_sub: int, h: float, road: np.ndarray, p: np.ndarray,
                target: np.ndarray, c: np.ndarray, act: np.ndarray, cmd_map: np.ndarray, sos: np.ndarray,
                wk_z: np.ndarray, u: np.ndarray, f: np.ndarray, jac: np.ndarray, w: np.ndarray, piv: np.ndarray,
                k1: np.ndarray, k2: np.ndarray, ytmp: np.ndarray, report: np.ndarray, tol: np.ndarray,
                inps: np.ndarray) -> int:
    """One control step of one car; returns a solver status (0 = ok).

    ``tol`` selects the stepping (``shockenv.solvers.fast.tolerances``): with ``tol[T_RTOL] > 0``
    each physics substep ``h`` is covered by error-controlled ROS2 steps (``ros2_interval``, the
    road linear within the substep), the car's own step size and factorised iteration matrix (for
    up to ``tol[T_REUSE]`` steps) carried from substep to substep within the control step; with
    ``tol[T_RTOL] == 0`` every substep is one fixed ROS2 step. ``inps`` (``SCRATCH_ROWS`` x
    ``SCRATCH_WIDTH``) is the car's solver scratch: two rows for the road input within a
    substep (the road's width of them) and ``ros2_interval``'s ``w_state``.
    """
    # the rows, slices and arguments taken below skip numba's reference counts (_nrt.borrowed): entered
    # from Python (advance_serial), the physics of 256 cars ran 1.5x faster, as fast as the batch
    y, road, p, target, c, act, cmd_map = borrowed(y), borrowed(road), borrowed(p), borrowed(target), borrowed(c), \
        borrowed(act), borrowed(cmd_map)
    sos, wk_z, u, f, jac, w, piv = borrowed(sos), borrowed(wk_z), borrowed(u), borrowed(f), borrowed(jac), \
        borrowed(w), borrowed(piv)
    k1, k2, ytmp, report, tol, inps = borrowed(k1), borrowed(k2), borrowed(ytmp), borrowed(report), borrowed(tol), \
        borrowed(inps)
    adaptive = tol[T_RTOL] > 0.0
    h_try = h
    pv = p[:qc.N_VEHICLE]
    pd = p[qc.N_VEHICLE:]
    w_state = inps[2]  # what w and piv hold (ros2_interval): nothing yet
    reset_w_state(w_state, dm.jacobian_reuse_allowed(pd))
    n_last = road.shape[0] - 1
    pvap = pd[dm.I_PVAP]
    i_por, i_poc = qc.N_CAR + 4, qc.N_CAR + 5
    aw2 = aw4 = aw_peak = e_diss = as2 = tyre2 = bump2 = 0.0
    any_bump = any_lift = any_cav = 0.0
    bo_r = bo_c = 0.0
    peak_p = 0.0
    # accepted ROS2 steps, rejected trials, W factorised, steps taken at the minimum over the tolerance
    n_steps = n_rejected = n_factors = n_at_min = 0
    vs_start, vu_start = y[1], y[3]
    oil_start = qc.car_chamber_oil(y, p)
    gain_up = 1.0 - math.exp(-h / act[A_TAU_UP])
    gain_down = 1.0 - math.exp(-h / act[A_TAU_DOWN])
    for j in range(n_sub):
        if _actuate(c, target, h, act, gain_up, gain_down) or j == 0:
            _command(c, cmd_map, u)
        ka = min(k0 + j, n_last)
        kb = min(k0 + j + 1, n_last)
        vs0 = y[1]
        n_acc, n_rej, n_lu, n_min = 1, 0, 1, 0  # a fixed step; the error-controlled ones count their own
        if adaptive and full:
            st, h_try, n_acc, n_rej, n_lu, n_min = ros2_interval(
                qc.car_rhs_full, qc.car_project_full, qc.car_branches_full, qc.car_weigh, y, h, road[ka],
                road[kb], p, u, f, jac, w, piv, k1, k2, ytmp, inps[0], inps[1], tol, h_try, w_state)
        elif adaptive:
            st, h_try, n_acc, n_rej, n_lu, n_min = ros2_interval(
                qc.car_rhs_reduced, qc.car_project_reduced, qc.car_branches_reduced, qc.car_weigh, y, h, road[ka],
                road[kb], p, u, f, jac, w, piv, k1, k2, ytmp, inps[0], inps[1], tol, h_try, w_state)
        elif full:
            st = ros2_step(qc.car_rhs_full, qc.car_project_full, y, h, road[ka], road[kb], p, u, f, jac, w, piv,
                           k1, k2, ytmp)
        else:
            st = ros2_step(qc.car_rhs_reduced, qc.car_project_reduced, y, h, road[ka], road[kb], p, u, f, jac, w,
                           piv, k1, k2, ytmp)
        if st != OK:
            return st
        n_steps += n_acc
        n_rejected += n_rej
        n_factors += n_lu
        n_at_min += n_min
        acc_sub = (y[1] - vs0) / h  # mean body acceleration over the substep
        aw = _wk(acc_sub, sos, wk_z)
        aw2 += aw * aw
        aw4 += aw * aw * aw * aw
        aw_peak = max(aw_peak, abs(aw))
        as2 += acc_sub * acc_sub
        ft, _, _ = qc.tyre_force(y[2], y[3], road[kb, 0], road[kb, 1], pv)
        rel = ft / pv[qc.V_FT0] - 1.0
        tyre2 += rel * rel
        if ft <= 0.0:
            any_lift = 1.0
        x = y[0] - y[2]
        v_rel = y[1] - y[3]
        fd_j, _ = qc.strut_force(y, p)  # through the mount, if any
        e_diss -= fd_j * v_rel * h  # work the car does on the damper (its gas part nets out)
        d = qc.bump_stop_penetration(x, pv)
        if d > 0.0:
            any_bump = 1.0
            bump2 += d * d
        if y[qc.N_CAR] < pvap or y[qc.N_CAR + 1] < pvap:
            any_cav = 1.0
        peak_p = max(peak_p, y[qc.N_CAR], y[qc.N_CAR + 1])
        if full:
            if y[i_por] > u[dm.U_PBO_R]:
                bo_r = 1.0
            if y[i_poc] > u[dm.U_PBO_C]:
                bo_c = 1.0
    inv = 1.0 / n_sub
    # accelerometers report the mean over the control step (integrate-and-dump anti-aliasing)
    acc_s = (y[1] - vs_start) / (n_sub * h)
    acc_u = (y[3] - vu_start) / (n_sub * h)
    kb = min(k0 + n_sub, n_last)
    x, v = y[0] - y[2], y[1] - y[3]
    s_r, s_h = y[qc.N_CAR], y[qc.N_CAR + 1]
    fd, _ = qc.strut_force(y, p)  # on the body, + up (= -Eq. 2.173; through the mount, if any)
    ft, _, _ = qc.tyre_force(y[2], y[3], road[kb, 0], road[kb, 1], pv)
    v_g = qc.gas_volume(y, p)  # the last state, or the one before a mount's deflection
    report[R_ZS], report[R_VS], report[R_ZU], report[R_VU] = y[0], y[1], y[2], y[3]
    report[R_X], report[R_V], report[R_AS], report[R_AU] = x, v, acc_s, acc_u
    report[R_PR], report[R_PH] = dm.chamber_pressure(s_r, pd)[0], dm.chamber_pressure(s_h, pd)[0]
    report[R_PG] = dm.gas_pressure_at(v_g, pd)[0]  # Eq. 2.164
    report[R_FD], report[R_FT] = fd, ft
    report[R_U0], report[R_U1], report[R_U2], report[R_U3] = u[0], u[1], u[2], u[3]
    report[R_AW2], report[R_AS2], report[R_TYRE2], report[R_BUMP2] = aw2 * inv, as2 * inv, tyre2 * inv, bump2 * inv
    report[R_ANY_BUMP], report[R_ANY_LIFT], report[R_ANY_CAV] = any_bump, any_lift, any_cav
    report[R_ZR] = road[kb, 0]
    report[R_BO_R], report[R_BO_C] = bo_r, bo_c
    report[R_POR] = y[i_por] if full else 0.0
    report[R_POC] = y[i_poc] if full else 0.0
    report[R_PEAK_P] = peak_p
    report[R_AW4], report[R_AWPEAK], report[R_EDISS] = aw4 * inv, aw_peak, e_diss
    report[R_OIL] = qc.car_chamber_oil(y, p) - oil_start  # zero but for solver error (car_health)
    report[R_N_STEPS], report[R_N_REJECTED], report[R_N_FACTORS] = n_steps, n_rejected, n_factors
    report[R_N_AT_MIN] = n_at_min
    return OK


@njit(**NJIT)
def _advance_car(i: int, full: bool, ys: np.ndarray, ks: np.ndarray, n_sub: int, h: float, roads: np.ndarray,
                 ps: np.ndarray, targets: np.ndarray, cs: np.ndarray, act: np.ndarray, cmd_maps: np.ndarray,
                 sos: np.ndarray, wk_zs: np.ndarray, us: np.ndarray, fs: np.ndarray, jacs: np.ndarray, ws: np.ndarray,
                 pivs: np.ndarray, k1s: np.ndarray, k2s: np.ndarray, ytmps: np.ndarray, reports: np.ndarray,
                 status: np.ndarray, tol: np.ndarray, inps: np.ndarray) -> None:
    """Car ``i`` of a batch: ``advance_one``, then its health (``car_health``) into ``status[i]``;
    a healthy car's road index ``ks[i]`` moves on by the step's substeps."""
    st = advance_one(full, ys[i], ks[i], n_sub, h, roads[i], ps[i], targets[i], cs[i], act, cmd_maps[i], sos,
                     wk_zs[i], us[i], fs[i], jacs[i], ws[i], pivs[i], k1s[i], k2s[i], ytmps[i], reports[i], tol,
                     inps[i])
    if st == OK:
        st = car_health(ys[i], reports[i], ps[i])
    status[i] = st
    if st == OK:
        ks[i] += n_sub


@njit(parallel=True, **NJIT)
def advance_batch(full: bool, active: np.ndarray, ys: np.ndarray, ks: np.ndarray, n_sub: int, h: float,
                  roads: np.ndarray, ps: np.ndarray, targets: np.ndarray, cs: np.ndarray, act: np.ndarray,
                  cmd_maps: np.ndarray, sos: np.ndarray, wk_zs: np.ndarray, us: np.ndarray, fs: np.ndarray,
                  jacs: np.ndarray, ws: np.ndarray, pivs: np.ndarray, k1s: np.ndarray, k2s: np.ndarray,
                  ytmps: np.ndarray, reports: np.ndarray, status: np.ndarray,
                  tol: np.ndarray, inps: np.ndarray) -> int:
    """One control step of every active car (``_advance_car``), in parallel over the cores: each car
    with its own packed parameters ``ps[i]`` and command map ``cmd_maps[i]`` (``inps``: the solver
    scratch of each car, ``advance_one``; each car keeps its own step size). Returns how many active cars failed
    (solver or health guard; their ``status`` says why, their ``ks`` stay)."""
    for i in prange(ys.shape[0]):
        if active[i]:
            _advance_car(i, full, ys, ks, n_sub, h, roads, ps, targets, cs, act, cmd_maps, sos, wk_zs, us, fs, jacs,
                         ws, pivs, k1s, k2s, ytmps, reports, status, tol, inps)
    return _failures(active, status)


@njit(**NJIT)
def advance_serial(full: bool, active: np.ndarray, ys: np.ndarray, ks: np.ndarray, n_sub: int, h: float,
                   roads: np.ndarray, ps: np.ndarray, targets: np.ndarray, cs: np.ndarray, act: np.ndarray,
                   cmd_maps: np.ndarray, sos: np.ndarray, wk_zs: np.ndarray, us: np.ndarray, fs: np.ndarray,
                   jacs: np.ndarray, ws: np.ndarray, pivs: np.ndarray, k1s: np.ndarray, k2s: np.ndarray,
                   ytmps: np.ndarray, reports: np.ndarray, status: np.ndarray,
                   tol: np.ndarray, inps: np.ndarray) -> int:
    """``advance_batch`` on one core (no thread start-up: the single environment's path)."""
    for i in range(ys.shape[0]):
        if active[i]:
            _advance_car(i, full, ys, ks, n_sub, h, roads, ps, targets, cs, act, cmd_maps, sos, wk_zs, us, fs, jacs,
                         ws, pivs, k1s, k2s, ytmps, reports, status, tol, inps)
    return _failures(active, status)


@njit(**NJIT)
def _failures(active: np.ndarray, status: np.ndarray) -> int:
    bad = 0
    for i in range(status.shape[0]):
        if active[i] and status[i] != OK:
            bad += 1
    return bad


# --- health guard (issue 11): what no accepted step may hand to an observation, reward or info ---
#: status codes of ``check_health`` (the solver's own codes, shockenv.solvers.fast, stay below 16)
H_NON_FINITE, H_VOLUME, H_PRESSURE, H_OIL = 16, 17, 18, 19
#: the linearised oil state equation (Eq. 2.18) holds for P << bulk modulus: pressures above this
#: fraction of the oil's bulk modulus are outside the model's validity
VALIDITY_PRESSURE_FRACTION = 0.1
#: the oil the chambers hold changes only by solver error (the ports and valves move it between
#: them): more than this in one control step [m^3] is a failed integration. Measured per control
#: step, error-controlled: <= 8.4e-9 on the aerated heavy car on class D and <= 5.5e-9 in the
#: training env with its randomised cars and events at the default rtol 2e-2 (<= 4e-9 at 1e-2);
#: <= 1.1e-8 with fixed 2.5e-4 s steps without entrained air; up to 2e-5 with fixed steps on an
#: aerated car, which loses its oil until the head side runs dry.
OIL_STEP_LIMIT_M3 = 1e-7


@njit(**NJIT)
def car_health(y: np.ndarray, report: np.ndarray, p: np.ndarray) -> int:
    """Status of a car after a step the solver accepted: non-finite state or report row
    (``H_NON_FINITE``), a chamber or the gas at zero volume (``H_VOLUME``), a chamber, valve or
    peak pressure above ``VALIDITY_PRESSURE_FRACTION`` x the oil's bulk modulus (``H_PRESSURE``),
    the chambers' oil changed by more than ``OIL_STEP_LIMIT_M3`` in the step (``H_OIL``)."""
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return H_NON_FINITE
    pd = p[qc.N_VEHICLE:]
    x, v_g = qc.damper_stroke(y, p), qc.gas_volume(y, p)
    vol_r, vol_h = dm.chamber_volumes(x, v_g, pd)
    if not (vol_r > 0.0 and vol_h > 0.0 and v_g > 0.0):
        return H_VOLUME
    for i in range(report.shape[0]):
        if not math.isfinite(report[i]):
            return H_NON_FINITE
    p_max = VALIDITY_PRESSURE_FRACTION * pd[dm.I_BETA_L]
    if (report[R_PEAK_P] > p_max or report[R_PR] > p_max or report[R_PH] > p_max or report[R_PG] > p_max
            or report[R_POR] > p_max or report[R_POC] > p_max):
        return H_PRESSURE
    if abs(report[R_OIL]) > OIL_STEP_LIMIT_M3:
        return H_OIL
    return OK
