"""Quarter car with the monotube damper: one stiff system for the fast solver.

States: ``z_s, zdot_s, z_u, zdot_u`` (sprung and unsprung vertical positions from static
equilibrium [m] and velocities [m/s]) followed by the damper's states (full: 8, reduced: 4, then
the mount's deflection if ``DamperParams.mount`` has a stiffness; ``gas_volume`` finds the gas).
Input: road height and rate under the tyre, ``inp = (z_r [m], zdot_r [m/s])``.

Coupling (docs/model.md): tube on the unsprung mass, rod on the sprung mass, so the damper stroke
is ``x = z_s - z_u``, its rate ``v = zdot_s - zdot_u``, and the tube acceleration that loads the
floating piston (Eq. 2.151) is the wheel's acceleration. The damper pushes the body up with
``F_d = P_h A_h - P_r A_r - P_atm A_rod + F_tau_p`` and the wheel down with the same force. The
coil spring acts in parallel, preloaded so the car rests at ride height (damper at mid-stroke)
with the gas force included; the tyre is a spring-damper that cannot pull (lift-off); the bump
stops are progressive.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._jit import NJIT
from ..damper import model as dm
from ..damper.params import DamperParams
from .params import VehicleParams

N_CAR = 4
(V_MS, V_MU, V_KS, V_FS0, V_KT, V_CT, V_FT0, V_CCOMP, V_CREB, V_KB1, V_KB3, V_G) = range(12)
N_VEHICLE = 12


def static_damper_force(damper: DamperParams) -> float:
    """Damper force on the body at rest at mid-stroke [N] (``damper.model.static_rod_force``)."""
    return dm.static_rod_force(damper)


def pack(vehicle: VehicleParams, damper: DamperParams) -> np.ndarray:
    """Vehicle constants followed by the damper's packed vector (``shockenv.damper.model.pack``)."""
    g = vehicle.gravity_mps2
    pv = np.zeros(N_VEHICLE)
    pv[V_MS] = vehicle.sprung_mass_kg
    pv[V_MU] = vehicle.unsprung_mass_kg
    pv[V_KS] = vehicle.spring_rate_npm
    pv[V_FS0] = vehicle.sprung_mass_kg * g - static_damper_force(damper)  # spring preload at ride height
    pv[V_KT] = vehicle.tyre_stiffness_npm
    pv[V_CT] = vehicle.tyre_damping_nspm
    pv[V_FT0] = vehicle.static_tyre_force_n
    pv[V_CCOMP] = vehicle.bump_stops.compression_clearance_m  # bump_stop_penetration's geometry
    pv[V_CREB] = vehicle.bump_stops.rebound_clearance_m
    pv[V_KB1] = vehicle.bump_stops.linear_rate_npm
    pv[V_KB3] = vehicle.bump_stops.cubic_rate_npm3
    pv[V_G] = g
    check_compatible(vehicle, damper)
    return np.concatenate([pv, dm.pack(damper)])


def check_compatible(vehicle: VehicleParams, damper: DamperParams, prefix: str = "") -> None:
    """The car and its damper fit together: both bump stops are reached inside the damper's
    stroke, and both feel one gravity. Errors name the key (after ``prefix``) and its value."""
    x_lo, x_hi = damper.stroke_limits_m
    bs = vehicle.bump_stops
    x_bump, x_droop = bs.contact_strokes_m
    if x_bump <= x_lo:
        raise ValueError(f"{prefix}vehicle.bump_stops.compression_clearance_m = {bs.compression_clearance_m!r}: "
                         f"must be shorter than the damper's compression stroke {-x_lo:.4g} m")
    if x_droop >= x_hi:
        raise ValueError(f"{prefix}vehicle.bump_stops.rebound_clearance_m = {bs.rebound_clearance_m!r}: "
                         f"must be shorter than the damper's rebound stroke {x_hi:.4g} m")
    if not math.isclose(vehicle.gravity_mps2, damper.gravity_mps2, rel_tol=1e-9, abs_tol=1e-12):
        raise ValueError(f"{prefix}vehicle.gravity_mps2 = {vehicle.gravity_mps2!r}: must equal "
                         f"damper.gravity_mps2 = {damper.gravity_mps2!r}")


def initial_state(damper: DamperParams, fidelity: dm.Fidelity) -> np.ndarray:
    """Static equilibrium at ride height: both masses at rest, the damper at mid-stroke."""
    return np.concatenate([np.zeros(N_CAR), dm.initial_state(damper, fidelity)])


@njit(**NJIT)
def bump_stop_penetration(x: float, p: np.ndarray) -> float:
    """How far the stroke ``x`` is past either bump-stop clearance [m]; 0 between the stops."""
    return max(-x - p[V_CCOMP], x - p[V_CREB], 0.0)


@njit(**NJIT)
def bump_stop_force(x: float, p: np.ndarray) -> tuple[float, float]:
    """Bump-stop force on the body (+ up) at stroke ``x`` and its derivative d/dx.

    Progressive, ``k1 d + k3 d^3`` at the penetration ``d``; pushes the body up in bump
    (``x < 0``) and down in droop.
    """
    d = bump_stop_penetration(x, p)
    if d > 0.0:
        f, df = p[V_KB1] * d + p[V_KB3] * d ** 3, -(p[V_KB1] + 3.0 * p[V_KB3] * d * d)
        return (f, df) if x < 0.0 else (-f, df)
    return 0.0, 0.0


@njit(**NJIT)
def tyre_force(z_u: float, zdot_u: float, z_r: float, zdot_r: float, p: np.ndarray) -> tuple[float, float, float]:
    """Tyre contact force (>= 0: the tyre cannot pull) and its derivatives d/dz_u, d/dzdot_u."""
    f = p[V_FT0] + p[V_KT] * (z_r - z_u) + p[V_CT] * (zdot_r - zdot_u)
    if f > 0.0:
        return f, -p[V_KT], -p[V_CT]
    return 0.0, 0.0, 0.0


@njit(**NJIT)
def _car_rhs(y: np.ndarray, inp: np.ndarray, p: np.ndarray, u: np.ndarray, f: np.ndarray, jac: np.ndarray,
             want_jac: bool, full: bool) -> int:
    pv = p[:N_VEHICLE]
    pd = p[N_VEHICLE:]
    if pd[dm.I_MOUNT_K] > 0.0:  # a mount bushing between rod and body (DamperParams.mount)
        return _car_rhs_mounted(y, inp, p, u, f, jac, want_jac, full)
    zs, vs, zu, vu = y[0], y[1], y[2], y[3]
    x, v = zs - zu, vs - vu
    fd, dfd_r, dfd_h, dfd_v = dm.rod_force(y[4], y[5], v, pd)  # = -Eq. 2.173, + up on the body
    fb, dfb = bump_stop_force(x, pv)
    ft, dft_z, dft_v = tyre_force(zu, vu, inp[0], inp[1], pv)
    ms, mu = pv[V_MS], pv[V_MU]
    f_susp = fd + pv[V_FS0] - pv[V_KS] * x + fb  # everything between the masses, + up on the body
    acc_s = f_susp / ms - pv[V_G]
    acc_u = (ft - f_susp) / mu - pv[V_G]
    yd = y[N_CAR:]
    if full:
        st = dm.full_rhs_xva(yd, x, v, acc_u, pd, u, f[N_CAR:], jac[N_CAR:, N_CAR:], want_jac)
    else:
        st = dm.reduced_rhs_xva(yd, x, v, acc_u, pd, u, f[N_CAR:], jac[N_CAR:, N_CAR:], want_jac)
    if st != dm.OK:
        return st
    f[0], f[1], f[2], f[3] = vs, acc_s, vu, acc_u
    if want_jac:
        # the chambers see the stroke rate (Eqs. 2.54-2.55): the stiff hydraulic coupling
        gr, gh = dm.stroke_rate_partials(yd[0], yd[1], x, yd[-1], pd)
        _car_jacobian(jac, pv, dfb, dft_z, dft_v, dfd_r, dfd_h, dfd_v, 0.0, -1, gr, gh, 1.0)
    return st


@njit(**NJIT)
def _car_jacobian(jac: np.ndarray, pv: np.ndarray, dfb: float, dft_z: float, dft_v: float, df_r: float, df_h: float,
                  df_v: float, df_d: float, i_m: int, gr: float, gh: float, dvd_v: float) -> None:
    """The car's rows and columns of the Jacobian (the damper's block is already in place): the
    strut force's partials ``df_r, df_h`` (chamber states), ``df_v`` (stroke rate) and ``df_d``
    (a mount's deflection, state ``i_m``; -1 without a mount), the chambers' pressure rates per
    unit damper stroke rate ``gr, gh`` and the damper's stroke rate per unit strut rate ``dvd_v``
    (1 without a mount, whose deflection then takes the rest)."""
    n = jac.shape[0]
    ms, mu = pv[V_MS], pv[V_MU]
    for i in range(N_CAR):
        for j in range(n):
            jac[i, j] = 0.0
    for i in range(N_CAR, n):
        for j in range(N_CAR):
            jac[i, j] = 0.0
    dsusp_x = -pv[V_KS] + dfb
    jac[0, 1] = 1.0
    jac[2, 3] = 1.0
    jac[1, 0] = dsusp_x / ms
    jac[1, 2] = -dsusp_x / ms
    jac[1, 1] = df_v / ms
    jac[1, 3] = -df_v / ms
    jac[1, 4] = df_r / ms
    jac[1, 5] = df_h / ms
    jac[3, 0] = -dsusp_x / mu
    jac[3, 2] = (dsusp_x + dft_z) / mu
    jac[3, 1] = -df_v / mu
    jac[3, 3] = (df_v + dft_v) / mu
    jac[3, 4] = -df_r / mu
    jac[3, 5] = -df_h / mu
    jac[4, 1], jac[4, 3] = gr * dvd_v, -gr * dvd_v
    jac[5, 1], jac[5, 3] = gh * dvd_v, -gh * dvd_v
    if i_m >= 0:
        jac[1, i_m] = df_d / ms
        jac[3, i_m] = -df_d / mu
        jac[i_m, 1], jac[i_m, 3] = 1.0 - dvd_v, dvd_v - 1.0


@njit(**NJIT)
def _car_rhs_mounted(y: np.ndarray, inp: np.ndarray, p: np.ndarray, u: np.ndarray, f: np.ndarray, jac: np.ndarray,
                     want_jac: bool, full: bool) -> int:
    """``_car_rhs`` with the mount bushing in series between the rod and the body: its deflection
    ``delta`` is the last state, the damper strokes by ``x - delta`` at the rate ``v_d`` that
    balances the mount's and the damper's force (``model.mounted_rhs_xva``), and the body and
    wheel feel that force. Spring, bump stops and tyre act as in the rigid car (on ``x``)."""
    pv = p[:N_VEHICLE]
    pd = p[N_VEHICLE:]
    n = y.shape[0]
    i_m = n - 1
    zs, vs, zu, vu = y[0], y[1], y[2], y[3]
    x, v = zs - zu, vs - vu
    ms, mu = pv[V_MS], pv[V_MU]
    # the tube's acceleration (the wheel's) depends on the force through the mount, which follows
    # from the damper's states: one pass for the force, then the damper's rates with it
    vd, dvd_r, dvd_h, dvd_d, dvd_v = dm.mount_stroke_rate(y[4], y[5], y[i_m], v, pd)
    fd, dfd_r, dfd_h, dfd_v = dm.rod_force(y[4], y[5], vd, pd)  # through the mount, + up on the body
    fb, dfb = bump_stop_force(x, pv)
    ft, dft_z, dft_v = tyre_force(zu, vu, inp[0], inp[1], pv)
    f_susp = fd + pv[V_FS0] - pv[V_KS] * x + fb
    acc_s = f_susp / ms - pv[V_G]
    acc_u = (ft - f_susp) / mu - pv[V_G]
    st, _, _, _, _, _ = dm.mounted_rhs_xva(full, y[N_CAR:], x, v, acc_u, pd, u, f[N_CAR:], jac[N_CAR:, N_CAR:],
                                           want_jac)
    if st != dm.OK:
        return st
    f[0], f[1], f[2], f[3] = vs, acc_s, vu, acc_u
    if want_jac:
        # the force through the mount, chained through v_d; the chambers see the stroke rate
        # through v_d, the mount the rest of it
        df_r, df_h, df_d, df_v = dfd_r + dfd_v * dvd_r, dfd_h + dfd_v * dvd_h, dfd_v * dvd_d, dfd_v * dvd_v
        gr, gh = dm.stroke_rate_partials(y[4], y[5], x - y[i_m], y[i_m - 1], pd)
        _car_jacobian(jac, pv, dfb, dft_z, dft_v, df_r, df_h, df_v, df_d, i_m, gr, gh, dvd_v)
    return st


@njit(**NJIT)
def strut_force(y: np.ndarray, p: np.ndarray) -> tuple[float, float]:
    """Force of the damper (through its mount, if any) on the body [N], + up, and the damper-side
    stroke rate [m/s], at the car's state ``y`` (packed car ``p``)."""
    pd = p[N_VEHICLE:]
    v = y[1] - y[3]
    if pd[dm.I_MOUNT_K] > 0.0:
        v = dm.mount_stroke_rate(y[N_CAR], y[N_CAR + 1], y[y.shape[0] - 1], v, pd)[0]
    return dm.rod_force(y[N_CAR], y[N_CAR + 1], v, pd)[0], v


@njit(**NJIT)
def damper_stroke(y: np.ndarray, p: np.ndarray) -> float:
    """The damper's own stroke [m]: ``z_s - z_u`` less a mount's deflection (if any)."""
    x = y[0] - y[2]
    if p[N_VEHICLE + dm.I_MOUNT_K] > 0.0:
        x -= y[y.shape[0] - 1]
    return x


@njit(**NJIT)
def gas_volume(y: np.ndarray, p: np.ndarray) -> float:
    """The damper's gas volume [m^3] in the car's state ``y`` (``model.gas_index``)."""
    return y[N_CAR + dm.gas_index(y.shape[0] - N_CAR, p[N_VEHICLE:])]


@njit(**NJIT)
def car_rhs_full(y, inp, p, u, f, jac, want_jac):
    """Quarter car with the full (8-state) damper."""
    return _car_rhs(y, inp, p, u, f, jac, want_jac, True)


@njit(**NJIT)
def car_rhs_reduced(y, inp, p, u, f, jac, want_jac):
    """Quarter car with the reduced (4-state) damper."""
    return _car_rhs(y, inp, p, u, f, jac, want_jac, False)


@njit(**NJIT)
def car_project_full(y_old, y):
    dm.full_project(y_old[N_CAR:], y[N_CAR:])


@njit(**NJIT)
def car_project_reduced(y_old, y):
    dm.reduced_project(y_old[N_CAR:], y[N_CAR:])


@njit(**NJIT)
def car_chamber_oil(y: np.ndarray, p: np.ndarray) -> float:
    """The oil the damper's chambers hold [m^3] in the car's state ``y`` (``model.chamber_oil``)."""
    return dm.chamber_oil(y[N_CAR:], damper_stroke(y, p), p[N_VEHICLE:])


@njit(**NJIT)
def car_weigh(y: np.ndarray, y_new: np.ndarray, inp: np.ndarray, p: np.ndarray, err: np.ndarray) -> None:
    """The error weights of either damper fidelity in the car (``model.weigh_chamber_errors``;
    the car's own states keep theirs)."""
    dm.weigh_chamber_errors(y[N_CAR:], y_new[N_CAR:], damper_stroke(y_new, p), p[N_VEHICLE:], err[N_CAR:])


@njit(**NJIT)
def car_branches_full(y: np.ndarray, p: np.ndarray, u: np.ndarray) -> int:
    """Switch bitmask (event-aware step control) of the car with the full damper
    (``model.full_branches``; bump-stop contact 128)."""
    b = dm.full_branches(y[N_CAR:], p[N_VEHICLE:], u)
    if bump_stop_penetration(y[0] - y[2], p[:N_VEHICLE]) > 0.0:
        b |= 128
    return b


@njit(**NJIT)
def car_branches_reduced(y: np.ndarray, p: np.ndarray, u: np.ndarray) -> int:
    """``car_branches_full`` with the reduced damper (``model.reduced_branches``)."""
    b = dm.reduced_branches(y[N_CAR:], p[N_VEHICLE:], u)
    if bump_stop_penetration(y[0] - y[2], p[:N_VEHICLE]) > 0.0:
        b |= 128
    return b


def vehicle_summary(vehicle: VehicleParams) -> str:
    return (f"{vehicle.name}: {vehicle.sprung_mass_kg:g} kg / {vehicle.unsprung_mass_kg:g} kg, "
            f"body {vehicle.body_frequency_hz:.2f} Hz, wheel hop {vehicle.wheel_hop_frequency_hz:.1f} Hz")


__all__ = ["N_CAR", "bump_stop_force", "bump_stop_penetration", "car_branches_full", "car_branches_reduced",
           "car_chamber_oil", "car_project_full", "car_project_reduced", "car_rhs_full", "car_rhs_reduced",
           "car_weigh", "damper_stroke", "gas_volume", "initial_state", "pack", "static_damper_force",
           "strut_force", "tyre_force", "vehicle_summary"]
