"""The monotube damper's state equations (thesis Ch. 2), full and reduced fidelity.

The model is a set of pure, numba-compiled functions of

* the state ``y`` (see ``FULL_STATES`` / ``REDUCED_STATES``),
* the kinematic input ``inp = (x [m], v [m/s], a_tube [m/s^2])``: stroke and stroke rate of
  the rod relative to the tube (positive = extension) and the tube's absolute acceleration,
  which loads the floating piston (Eq. 2.151),
* the packed parameter vector ``p`` (``pack``), and
* the valve command ``u = (P_bo rebound, P_bo compression [Pa], bleed area rebound,
  bleed area compression [m^2])``, which may change between any two steps.

``full_rhs`` / ``reduced_rhs`` fill the time derivative and, on request, its exact Jacobian.
``full_outputs`` / ``reduced_outputs`` give pressures, flows, forces and power terms.
For a system that carries the damper (the quarter car): ``rod_force`` is the force on the rod
with its partial derivatives, ``stroke_rate_partials`` the chambers' sensitivity to the stroke
rate; ``chamber_pressure``, ``gas_pressure_at`` and ``fp_load`` give the clamped chamber
pressure, the gas pressure and the floating piston's load from the states. Each law lives
here once (the element laws in ``elements``); nothing else re-derives them.

Chamber pressure states carry cavitation: a value below the vapour pressure ``P_v``
means the chamber holds a vapour cavity of volume ``(P_v - state) * C_cav`` while its
pressure stays at ``P_v`` (the clamp of Eqs. 2.60-2.61, with the vapour volume kept so
the fluid volume balance closes when the cavity collapses again).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit

from .._jit import NJIT
from .elements import blow_off_flow, chamber_compliance, gas_pressure, orifice_flow, port_loss, seal_friction
from .params import DamperParams, PortParams, ValveParams

Fidelity = Literal["full", "reduced"]

FULL_STATES = ("p_r", "p_h", "q_pr", "q_pc", "p_or", "p_oc", "v_fp", "v_g")
FULL_STATE_UNITS = ("Pa", "Pa", "m3/s", "m3/s", "Pa", "Pa", "m/s", "m3")
REDUCED_STATES = ("p_r", "p_h", "v_fp", "v_g")
REDUCED_STATE_UNITS = ("Pa", "Pa", "m/s", "m3")

# --- packed parameter vector -----------------------------------------------------------
(I_AR, I_AH, I_AROD, I_VR0, I_VH0, I_BETA_L, I_BETA_C, I_AIR_R, I_AIR_H, I_AIR_N, I_PATM,
 I_PVAP, I_PFLOOR, I_CCAV_R, I_CCAV_H, I_RHO, I_MU, I_GLEAK, I_AGX, I_RGX, I_MFP, I_FS, I_FD,
 I_DECAY, I_G, I_PG0, I_VG0, I_GAMMA, I_BVISC) = range(29)
# one block per flow direction
(D_NP, D_AP, D_CLAM, D_KIN, D_KBL, D_INERT, D_PSET, D_DHK, D_DELK, D_CD, D_AD2, D_CBC, D_CBO,
 D_KOPEN, D_CIRC, D_DELB) = range(16)
REB = 29
COM = REB + 16
# rod-guide seal (RodSealParams): Coulomb level, smoothing speed, viscous coefficient
I_SEAL_FC, I_SEAL_VS, I_SEAL_C = COM + 16, COM + 17, COM + 18
# mount bushing (MountParams): stiffness (0 = rigid, the flag every mounted path branches on),
# damping, and the rod force it carries at rest (its static installed length holds it)
I_MOUNT_K, I_MOUNT_C, I_MOUNT_F0 = COM + 19, COM + 20, COM + 21
# mass-conserving continuity (FluidParams.continuity, docs/model.md, "Mass-conserving continuity"): the growth of
# the oil's stored volume per pascal, 1/beta_l + 1/beta_c; 0 for the thesis's volume form
I_KAPPA = COM + 22
N_PARAMS = COM + 23
#: the packed entries that depend on the oil's viscosity (``set_viscosity`` rewrites them)
VISCOUS_ENTRIES = (I_MU, I_GLEAK, I_RGX, REB + D_CLAM, COM + D_CLAM)

#: damper-local state indices of the gas volume per fidelity; with a mount the deflection
#: ``delta_mount`` follows as the last state (``mount_index``)
GAS_INDEX = {"full": 7, "reduced": 3}
MOUNT_STATE, MOUNT_STATE_UNIT = "delta_mount", "m"

U_PBO_R, U_PBO_C, U_AK_R, U_AK_C = range(4)

# output vector of *_outputs
OUTPUTS = (
    ("p_r", "Pa"), ("p_h", "Pa"), ("p_g", "Pa"), ("p_or", "Pa"), ("p_oc", "Pa"),
    ("q_port_r", "m3/s"), ("q_port_c", "m3/s"), ("q_bleed_r", "m3/s"), ("q_blowoff_r", "m3/s"),
    ("q_bleed_c", "m3/s"), ("q_blowoff_c", "m3/s"), ("q_leak", "m3/s"),
    ("v_fp", "m/s"), ("v_g", "m3"), ("vol_r", "m3"), ("vol_h", "m3"),
    ("cavity_r", "m3"), ("cavity_h", "m3"), ("c_r", "m3/Pa"), ("c_h", "m3/Pa"),
    ("force_rig", "N"), ("force_gas", "N"), ("force_damping", "N"), ("force_shear", "N"),
    ("force_friction_fp", "N"),
    ("power_port", "W"), ("power_valve", "W"), ("power_leak", "W"), ("power_shear", "W"),
    ("power_friction", "W"), ("power_inertial", "W"),
    ("energy_gas", "J"), ("energy_valve", "J"), ("energy_kinetic", "J"), ("energy_potential", "J"),
    ("check_open_r", "1"), ("check_open_c", "1"), ("blowoff_open_r", "1"), ("blowoff_open_c", "1"),
    ("fp_stuck", "1"), ("re_port_r", "1"), ("re_port_c", "1"),
)
N_OUTPUTS = len(OUTPUTS)
OUT = {name: i for i, (name, _) in enumerate(OUTPUTS)}
(O_PR, O_PH, O_PG, O_POR, O_POC, O_QPR, O_QPC, O_QKR, O_QBR, O_QKC, O_QBC, O_QLEAK, O_VFP, O_VG,
 O_VOLR, O_VOLH, O_CAVR, O_CAVH, O_CR, O_CH, O_FRIG, O_FGAS, O_FDAMP, O_FSHEAR, O_FFRIC, O_WPORT,
 O_WVALVE, O_WLEAK, O_WSHEAR, O_WFRIC, O_WINERT, O_EGAS, O_EVALVE, O_EKIN, O_EPOT, O_CHKR, O_CHKC,
 O_BOR, O_BOC, O_STUCK, O_RER, O_REC) = range(N_OUTPUTS)

# status codes returned by the compiled functions
OK, NON_FINITE, BAD_VOLUME = 0, 1, 2


def _tube_bulk_modulus(params: DamperParams) -> float:
    """Tube wall reflected into the fluid domain, Eq. 2.23."""
    t = params.tube
    do2, di2, nu = t.outer_diameter_m**2, t.inner_diameter_m**2, t.poisson_ratio
    return 0.5 * t.youngs_modulus_pa * (do2 - di2) / ((1.0 + nu) * do2 + (1.0 - 2.0 * nu) * di2)


def _pack_direction(out: np.ndarray, base: int, port: PortParams, valve: ValveParams,
                    rho: float, mu: float) -> None:
    d = port.diameter_m
    a_port = math.pi / 4.0 * d * d
    out[base + D_NP] = port.count
    out[base + D_AP] = a_port
    out[base + D_KIN], out[base + D_KBL] = (1.5, 0.75) if port.inlet == "sharp" else (1.0, 1.25)
    out[base + D_INERT] = rho * port.length_to_diameter * d / a_port  # I = rho L / A, Eq. 2.81
    out[base + D_PSET] = port.check_valve_preload_pa
    out[base + D_DHK] = valve.bleed_hydraulic_diameter_m
    out[base + D_DELK] = (valve.laminar_coefficient_slit if valve.bleed_shape == "slit"
                          else valve.laminar_coefficient_round)
    out[base + D_CD] = valve.discharge_coefficient
    out[base + D_AD2] = valve.effective_area_m2**2  # reflection into the fluid domain, Eq. 2.137
    out[base + D_CBC] = valve.compliance_closed_mpn
    out[base + D_CBO] = valve.compliance_open_mpn
    # opening per pascal above blow-off: y_b = (C_ao/C_oo) C_bo A_d (P_o - P_bo)
    out[base + D_KOPEN] = valve.edge_to_load_compliance_ratio * valve.compliance_open_mpn * valve.effective_area_m2
    out[base + D_CIRC] = 2.0 * math.pi * valve.disk_radius_m
    out[base + D_DELB] = valve.laminar_coefficient_slit  # the opened disk gap is a slit


def pack(params: DamperParams) -> np.ndarray:
    """Derive the model constants of ``params`` into a flat float64 vector for the kernels."""
    p = np.zeros(N_PARAMS)
    fl, tube, pist, fp, gas = params.fluid, params.tube, params.piston, params.floating_piston, params.gas
    p[I_AROD] = params.rod_area_m2
    p[I_AH] = params.head_area_m2
    p[I_AR] = params.rod_side_area_m2
    p[I_VR0] = params.chambers.rod_side_volume_m3
    p[I_VH0] = params.chambers.head_side_volume_m3
    p[I_BETA_L] = fl.bulk_modulus_pa
    p[I_BETA_C] = _tube_bulk_modulus(params)
    p[I_KAPPA] = 1.0 / p[I_BETA_L] + 1.0 / p[I_BETA_C] if fl.continuity == "mass" else 0.0
    p[I_AIR_R] = fl.entrained_air_fraction * p[I_VR0]
    p[I_AIR_H] = fl.entrained_air_fraction * p[I_VH0]
    p[I_AIR_N] = fl.air_polytropic_index
    p[I_PATM] = params.atmospheric_pressure_pa
    p[I_PVAP] = fl.vapour_pressure_pa
    p[I_PFLOOR] = fl.vapour_pressure_pa + 1e3  # lowest pressure at which air bubbles are evaluated
    for i_cav, i_vol, i_air in ((I_CCAV_R, I_VR0, I_AIR_R), (I_CCAV_H, I_VH0, I_AIR_H)):
        p[i_cav] = chamber_compliance(p[I_PVAP], p[i_vol], p[i_air], p[I_BETA_L], p[I_BETA_C],
                                      p[I_AIR_N], p[I_PATM], p[I_PFLOOR])[0]
    p[I_RHO] = fl.density_kgpm3
    mu = fl.dynamic_viscosity_pas  # viscosity_pas, or Walther's at fluid.temperature_c
    p[I_AGX] = 0.5 * math.pi * tube.inner_diameter_m * pist.radial_gap_m  # Eq. 2.46
    p[I_MFP] = fp.mass_kg
    p[I_FS] = fp.static_friction_n
    p[I_FD] = fp.dynamic_friction_n
    # friction within 1 % of dynamic at the decay speed (Sect. 2.7.2)
    excess = fp.static_friction_n - fp.dynamic_friction_n
    p[I_DECAY] = (math.log(excess / (0.01 * fp.dynamic_friction_n)) / fp.friction_decay_speed_mps
                  if excess > 0.01 * fp.dynamic_friction_n else 0.0)
    p[I_BVISC] = fp.viscous_friction_nspm
    p[I_G] = params.gravity_mps2
    p[I_PG0] = gas.pressure_pa
    p[I_VG0] = gas.volume_m3
    p[I_GAMMA] = gas.ratio_of_specific_heats
    _pack_direction(p, REB, params.rebound_port, params.rebound_valve, fl.density_kgpm3, mu)
    _pack_direction(p, COM, params.compression_port, params.compression_valve, fl.density_kgpm3, mu)
    seal = params.rod_seal
    p[I_SEAL_FC], p[I_SEAL_VS], p[I_SEAL_C] = (seal.coulomb_friction_n, seal.smoothing_speed_mps,
                                               seal.viscous_friction_nspm)
    _pack_viscous(p, params, mu)
    if not params.mount.rigid:
        p[I_MOUNT_K], p[I_MOUNT_C] = params.mount.stiffness_npm, params.mount.damping_nspm
        p[I_MOUNT_F0] = static_rod_force(params)
    return p


def _pack_viscous(p: np.ndarray, params: DamperParams, mu: float) -> None:
    """The packed entries that depend on the dynamic viscosity ``mu`` [Pa s] (``VISCOUS_ENTRIES``),
    written here only: by ``pack`` and, as the oil temperature changes, by ``set_viscosity``."""
    di, g, lp = params.tube.inner_diameter_m, params.piston.radial_gap_m, params.piston.length_m
    p[I_MU] = mu
    p[I_GLEAK] = math.pi * di * g**3 / (12.0 * mu * lp)  # 1/R_gp, Eq. 2.51
    p[I_RGX] = mu * math.pi * di * lp / g if g > 0 else 0.0  # Eq. 2.47
    rho = params.fluid.density_kgpm3
    for base, port in ((REB, params.rebound_port), (COM, params.compression_port)):
        p[base + D_CLAM] = port.length_to_diameter * mu / (rho * port.diameter_m)  # Bender's z V, Eq. 2.79


def set_viscosity(p: np.ndarray, params: DamperParams, temperature_c: float) -> float:
    """Rewrite, in place, the viscosity-dependent entries of the packed damper vector ``p`` (of
    ``params``) for the oil at ``temperature_c`` (Walther law of ``params.fluid``); the oil
    temperature state of ``ThermalParams`` moves the viscosity this way. Returns the viscosity [Pa s]."""
    from dataclasses import replace

    fluid = replace(params.fluid, temperature_c=float(temperature_c))  # validates the range
    mu = fluid.dynamic_viscosity_pas
    _pack_viscous(p, params, mu)
    return mu


def nominal_command(params: DamperParams) -> np.ndarray:
    """The valve command ``u`` of the parameter set's own (passive) setting."""
    return np.array([params.rebound_valve.blow_off_pressure_pa, params.compression_valve.blow_off_pressure_pa,
                     params.rebound_valve.bleed_area_m2, params.compression_valve.bleed_area_m2])


def initial_state(params: DamperParams, fidelity: Fidelity = "full") -> np.ndarray:
    """Rest at mid-stroke: both chambers at the gas charge pressure, no flow."""
    p0, v0 = params.gas.pressure_pa, params.gas.volume_m3
    if fidelity == "full":
        y = [p0, p0, 0.0, 0.0, 0.0, 0.0, 0.0, v0]
    elif fidelity == "reduced":
        y = [p0, p0, 0.0, v0]
    else:
        raise ValueError(f"fidelity = {fidelity!r}: must be 'full' or 'reduced'")
    if not params.mount.rigid:
        y.append(0.0)  # the mount at its static installed length (it carries the rest force)
    return np.array(y)


def state_names(params: DamperParams, fidelity: Fidelity) -> tuple[str, ...]:
    """The damper's state names: the fidelity's, then the mount deflection if there is a mount."""
    names = FULL_STATES if fidelity == "full" else REDUCED_STATES
    return names if params.mount.rigid else names + (MOUNT_STATE,)


def state_units(params: DamperParams, fidelity: Fidelity) -> tuple[str, ...]:
    units = FULL_STATE_UNITS if fidelity == "full" else REDUCED_STATE_UNITS
    return units if params.mount.rigid else units + (MOUNT_STATE_UNIT,)


@njit(**NJIT)
def gas_index(n_damper_states: int, p: np.ndarray) -> int:
    """Index of the gas volume among ``n_damper_states`` damper states (the last one, or the one
    before the mount deflection)."""
    return n_damper_states - 2 if p[I_MOUNT_K] > 0.0 else n_damper_states - 1


# --- shared pieces -----------------------------------------------------------------------

def static_rod_force(params: DamperParams) -> float:
    """Force of the damper on the rod at rest at mid-stroke [N], + = extension (pushes the car's
    body up): the charge pressure on the rod area above atmosphere, Eq. 2.170 at rest (~ +197 N)."""
    return (params.gas.pressure_pa - params.atmospheric_pressure_pa) * params.rod_area_m2


@njit(**NJIT)
def chamber_pressure(state: float, p: np.ndarray) -> tuple[float, float]:
    """Pressure of a chamber from its pressure state, clamped at the vapour pressure while a
    cavity is open (Eqs. 2.60-2.61), and d(pressure)/d(state). Returns ``(P [Pa], dP/dstate)``."""
    if state > p[I_PVAP]:
        return state, 1.0
    return p[I_PVAP], 0.0


@njit(**NJIT)
def gas_pressure_at(v_g: float, p: np.ndarray) -> tuple[float, float]:
    """Gas pressure of the packed parameter set at gas volume ``v_g`` (adiabatic, Eq. 2.164).
    Returns ``(P_g [Pa], dP_g/dV_g [Pa/m^3])``."""
    return gas_pressure(v_g, p[I_PG0], p[I_VG0], p[I_GAMMA])


@njit(**NJIT)
def shear_force(p_r: float, p_h: float, v: float, p: np.ndarray) -> float:
    """Force of the piston-gap oil film on the piston, ``F_tau_p`` of Eq. 2.45 [N]
    (pressure-driven and sheared parts; pressures after the cavitation clamp)."""
    return -p[I_AGX] * (p_r - p_h) - p[I_RGX] * v


@njit(**NJIT)
def rod_force(s_r: float, s_h: float, v: float, p: np.ndarray) -> tuple[float, float, float, float]:
    """Force of the damper on its rod [N], + = extension, and its partial derivatives.

    ``F_d = P_h A_h - P_r A_r - P_atm A_rod + F_tau_p``: the installed force on the car's body
    (Eq. 2.170, + up; docs/model.md), the negative of the rig force of Eq. 2.173 (tension +). About
    +197 N at rest: the gas pushes the rod out. ``s_r``, ``s_h`` are the chamber pressure states
    (below the vapour pressure they hold a cavity at ``P_v``), ``v`` the stroke rate [m/s]. The
    force does not depend on the stroke itself or on the other states.
    Returns ``(F_d, dF_d/ds_r [m^2], dF_d/ds_h [m^2], dF_d/dv [N s/m])``.
    """
    pr, dpr = chamber_pressure(s_r, p)
    ph, dph = chamber_pressure(s_h, p)
    agx = p[I_AGX]
    f_tau_p = shear_force(pr, ph, v, p)  # Eq. 2.45
    f = ph * p[I_AH] - pr * p[I_AR] - p[I_PATM] * p[I_AROD] + f_tau_p
    df_dv = -p[I_RGX]
    if p[I_SEAL_FC] != 0.0 or p[I_SEAL_C] != 0.0:  # rod-guide seal (off in the thesis set)
        f_seal, df_seal = rod_seal_force(v, p)
        f -= f_seal
        df_dv -= df_seal
    return f, -(p[I_AR] + agx) * dpr, (p[I_AH] + agx) * dph, df_dv


@njit(**NJIT)
def rod_seal_force(v: float, p: np.ndarray) -> tuple[float, float]:
    """Rod-guide seal friction resisting the stroke rate ``v`` [N] (+ when ``v > 0``) and its
    derivative: ``F_c tanh(v / v_s) + c v`` (``RodSealParams``; not in the thesis)."""
    th = math.tanh(v / p[I_SEAL_VS])
    return p[I_SEAL_FC] * th + p[I_SEAL_C] * v, p[I_SEAL_FC] * (1.0 - th * th) / p[I_SEAL_VS] + p[I_SEAL_C]


# --- mount bushing in series with the rod (MountParams; not in the thesis) ----------------------

@njit(**NJIT)
def mount_stroke_rate(s_r: float, s_h: float, delta: float, v: float,
                      p: np.ndarray) -> tuple[float, float, float, float, float]:
    """Damper-side stroke rate ``v_d`` behind a mount of deflection ``delta`` [m] when the whole
    strut strokes at ``v`` [m/s], and its partial derivatives.

    The mount and the damper carry one force (massless rod and bushing, in series):
    ``F_0 - k delta - c (v - v_d) = F_d(s_r, s_h, v_d)`` with ``F_d`` the force on the rod
    (``rod_force``, + = extension) and ``F_0`` its value at rest, which the mount's installed length
    holds. ``F_d`` falls with ``v_d`` (film shear, rod seal), so the residual
    ``g(v_d) = k delta + c (v - v_d) + F_d(v_d) - F_0`` falls strictly (slope <= -c) and has one
    root: a safeguarded Newton iteration (exact in one step without the seal's Coulomb level, whose
    bounded ``tanh`` brackets the root within ``+-F_c / (c + dF/dv)``). Returns
    ``(v_d, dv_d/ds_r, dv_d/ds_h, dv_d/ddelta, dv_d/dv)`` by the implicit function theorem.
    """
    k, c = p[I_MOUNT_K], p[I_MOUNT_C]
    a = k * delta + c * v - p[I_MOUNT_F0]
    w = v
    f, dfr, dfh, dfv = rod_force(s_r, s_h, w, p)
    g = a - c * w + f
    dg = dfv - c
    # bracket: the seal's tanh part is at most F_c, the rest of g is affine in v_d
    slope = c + p[I_RGX] + p[I_SEAL_C]
    f_lin = g + (c + p[I_RGX] + p[I_SEAL_C]) * w  # g + slope w, the value of the affine part at v_d = 0
    if p[I_SEAL_FC] != 0.0:
        f_lin += p[I_SEAL_FC] * math.tanh(w / p[I_SEAL_VS])
    lo, hi = (f_lin - p[I_SEAL_FC]) / slope, (f_lin + p[I_SEAL_FC]) / slope
    tol = 1e-13 * (1.0 + abs(v))
    step_old = hi - lo
    for _ in range(200):
        nxt = w - g / dg
        if p[I_SEAL_FC] == 0.0:  # affine: the Newton step is exact
            w = nxt
            f, dfr, dfh, dfv = rod_force(s_r, s_h, w, p)
            dg = dfv - c
            break
        if g > 0.0:  # g falls: the root lies above w
            lo = max(lo, w)
        else:
            hi = min(hi, w)
        # Newton while it stays strictly inside the bracket and shrinks fast enough, else bisect
        # (rtsafe, Press et al., Numerical Recipes Sect. 9.4): the tanh's knee can make plain
        # Newton cycle between the bracket's ends
        if lo < nxt < hi and abs(2.0 * g) <= abs(step_old * dg):
            step_old = abs(nxt - w)
            w_new = nxt
        else:
            step_old = hi - lo
            w_new = 0.5 * (lo + hi)
        done = abs(w_new - w) <= tol or hi - lo <= tol
        w = w_new
        f, dfr, dfh, dfv = rod_force(s_r, s_h, w, p)
        g = a - c * w + f
        dg = dfv - c
        if done or g == 0.0:
            break
    inv = -1.0 / dg
    return w, dfr * inv, dfh * inv, k * inv, c * inv


@njit(**NJIT)
def mounted_rhs_xva(full: bool, y: np.ndarray, x: float, v: float, a_t: float, p: np.ndarray, u: np.ndarray,
                    f: np.ndarray, jac: np.ndarray, want_jac: bool) -> tuple[int, float, float, float, float, float]:
    """The damper behind a mount: its rates (``full_rhs_xva`` / ``reduced_rhs_xva``) at the damper-side
    stroke ``x - delta`` and rate ``v_d`` (``mount_stroke_rate``), and the mount's
    ``d(delta)/dt = v - v_d``; ``delta`` is the last state of ``y``. The Jacobian adds the chain
    rule through ``v_d`` (chambers, Eqs. 2.54-2.55, see ``stroke_rate_partials``, and the
    deflection's own row); like the rigid model's stroke, the deflection's small effect on the
    chamber volumes stays out of it (ROS2 is a W-method: a Jacobian approximation costs no order).
    Returns ``(status, v_d, dv_d/ds_r, dv_d/ds_h, dv_d/ddelta, dv_d/dv)`` for the caller (the
    quarter car) to chain the rod force and the stroke rate.
    """
    i_m = y.shape[0] - 1
    delta = y[i_m]
    vd, dr, dh, dd, dv = mount_stroke_rate(y[0], y[1], delta, v, p)
    xd = x - delta
    if full:
        st = full_rhs_xva(y, xd, vd, a_t, p, u, f, jac, want_jac)
        i_g = 7
    else:
        st = reduced_rhs_xva(y, xd, vd, a_t, p, u, f, jac, want_jac)
        i_g = 3
    f[i_m] = v - vd
    if want_jac and st == OK:
        gr, gh = stroke_rate_partials(y[0], y[1], xd, y[i_g], p)
        jac[0, 0] += gr * dr
        jac[0, 1] += gr * dh
        jac[0, i_m] += gr * dd
        jac[1, 0] += gh * dr
        jac[1, 1] += gh * dh
        jac[1, i_m] += gh * dd
        jac[i_m, 0] = -dr
        jac[i_m, 1] = -dh
        jac[i_m, i_m] = -dd
    return st, vd, dr, dh, dd, dv


@njit(**NJIT)
def full_mount_rhs(y: np.ndarray, inp: np.ndarray, p: np.ndarray, u: np.ndarray, f: np.ndarray,
                   jac: np.ndarray, want_jac: bool) -> int:
    """``full_rhs`` of the damper behind a mount (9 states: the 8 and ``delta_mount``); ``inp`` is
    the whole strut's stroke, rate and tube acceleration (the rig's motion)."""
    return mounted_rhs_xva(True, y, inp[0], inp[1], inp[2], p, u, f, jac, want_jac)[0]


@njit(**NJIT)
def reduced_mount_rhs(y: np.ndarray, inp: np.ndarray, p: np.ndarray, u: np.ndarray, f: np.ndarray,
                      jac: np.ndarray, want_jac: bool) -> int:
    """``reduced_rhs`` of the damper behind a mount (5 states)."""
    return mounted_rhs_xva(False, y, inp[0], inp[1], inp[2], p, u, f, jac, want_jac)[0]


@njit(**NJIT)
def damper_inputs(states: np.ndarray, inputs: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """The damper-side kinematic input ``(x - delta, v_d, a_tube)`` of each row of a mounted
    trajectory (``states`` with ``delta`` last, ``inputs`` the strut's ``(x, v, a_tube)``)."""
    i_m = states.shape[1] - 1
    for k in range(states.shape[0]):
        out[k, 0] = inputs[k, 0] - states[k, i_m]
        out[k, 1] = mount_stroke_rate(states[k, 0], states[k, 1], states[k, i_m], inputs[k, 1], p)[0]
        out[k, 2] = inputs[k, 2]


@njit(**NJIT)
def _chamber(state: float, volume: float, air: float, c_cav: float, p: np.ndarray) -> tuple[float, float, float, float]:
    """Pressure, d(pressure)/d(state), compliance and d(compliance)/d(state) of a chamber."""
    pres, dpres = chamber_pressure(state, p)
    if dpres > 0.0:
        c, dc = chamber_compliance(state, volume, air, p[I_BETA_L], p[I_BETA_C], p[I_AIR_N], p[I_PATM],
                                   p[I_PFLOOR])
        return pres, dpres, c, dc
    return pres, dpres, c_cav, 0.0


@njit(**NJIT)
def _valve_flow(po: float, p: np.ndarray, b: int, p_bo: float, a_k: float) -> tuple[float, float, float]:
    """Bleed and blow-off flows of one valve and the derivative of their sum (Eq. 2.133)."""
    qk, dqk = orifice_flow(po, a_k, p[b + D_DHK], p[b + D_DELK], p[b + D_CD], p[I_RHO], p[I_MU])
    qb, dqb = blow_off_flow(po, p_bo, p[b + D_KOPEN], p[b + D_CIRC], p[b + D_DELB], p[b + D_CD], p[I_RHO],
                            p[I_MU])
    return qk, qb, dqk + dqb


@njit(**NJIT)
def fp_load_partials(v_g: float, p_h: float, a_tube: float, p: np.ndarray) -> tuple[float, float, float, float]:
    """Load on the floating piston apart from friction [N], Eq. 2.151: gas minus head-side oil
    pressure on ``A_h``, its weight and the tube's acceleration ``a_tube`` (+ = extension side).

    ``p_h`` is the head-side pressure after the cavitation clamp. Returns
    ``(load [N], dload/dp_h [m^2], dload/dV_g [N/m^3], P_g [Pa])``.
    """
    pg, dpg = gas_pressure_at(v_g, p)
    a = p[I_AH]
    return a * (pg - p_h) - p[I_MFP] * (p[I_G] + a_tube), -a, a * dpg, pg


@njit(**NJIT)
def fp_load(v_g: float, p_h_state: float, a_tube: float, p: np.ndarray) -> float:
    """``fp_load_partials``'s load [N] from the head-side pressure *state* (clamped here)."""
    return fp_load_partials(v_g, chamber_pressure(p_h_state, p)[0], a_tube, p)[0]


@njit(**NJIT)
def _fp_friction(v_fp: float, direction: float, p: np.ndarray) -> tuple[float, float]:
    """The seal friction law (Eqs. 2.149-2.150) with the packed parameters."""
    return seal_friction(v_fp, direction, p[I_FS], p[I_FD], p[I_DECAY], p[I_BVISC])


@njit(**NJIT)
def _fp_accel(v_fp: float, v_g: float, ph: float, a_tube: float, p: np.ndarray):
    """Floating piston (Eqs. 2.151-2.153): acceleration relative to the tube and its partials.

    A piston at exactly zero relative speed sticks while the applied load stays within the
    static friction (2.152): the friction then balances the load and the piston holds. Beyond
    it the piston breaks away against the static friction, in the load's direction.
    ``ph`` is the head-side pressure after the cavitation clamp.
    Returns ``(acc, dacc/dv_fp, dacc/dp_h, dacc/dv_g, P_g, friction force)``.
    """
    applied, dl_ph, dl_vg, pg = fp_load_partials(v_g, ph, a_tube, p)
    if v_fp == 0.0:
        if abs(applied) <= p[I_FS]:
            return 0.0, 0.0, 0.0, 0.0, pg, applied
        direction = 1.0 if applied > 0.0 else -1.0
    else:
        direction = 1.0 if v_fp > 0.0 else -1.0
    ff, dff = _fp_friction(v_fp, direction, p)
    if v_fp == 0.0:
        ff = direction * p[I_FS]  # breakaway: the static limit of Eq. 2.152 (the law at v = 0)
    m = p[I_MFP]
    return (applied - ff) / m, -dff / m, dl_ph / m, dl_vg / m, pg, ff


@njit(**NJIT)
def fp_sliding(v_fp: float, v_g: float, p_h_state: float, a_tube: float, p: np.ndarray,
               direction: float) -> tuple[float, float, float, float]:
    """Acceleration of a piston sliding in ``direction`` (+1/-1), continued smoothly through
    ``v_fp = 0`` so an event-locating integrator can find where it stops.

    Returns ``(acc, dacc/dv_fp, dacc/dp_h_state, dacc/dv_g)``.
    """
    ph, dph = chamber_pressure(p_h_state, p)
    applied, dl_ph, dl_vg, _ = fp_load_partials(v_g, ph, a_tube, p)
    ff, dff = _fp_friction(v_fp, direction, p)
    m = p[I_MFP]
    return (applied - ff) / m, -dff / m, dl_ph * dph / m, dl_vg / m


@njit(**NJIT)
def _stick_projection(v_old: float, v_new: float) -> float:
    """A sliding piston whose relative speed passes through zero within a step sticks."""
    if v_old != 0.0 and v_old * v_new <= 0.0:
        return 0.0
    return v_new


@njit(**NJIT)
def full_project(y_old: np.ndarray, y: np.ndarray) -> None:
    """Post-step constraints of the full model: closed check valves hold zero flow, a disk
    valve's pressure drop is never negative (the seat carries the disk and the check valve
    blocks reverse flow, so the valve volume cannot be sucked below its seat pressure;
    Eq. 2.133 only decays towards zero), stiction."""
    y[2] = max(y[2], 0.0)
    y[3] = max(y[3], 0.0)
    y[4] = max(y[4], 0.0)
    y[5] = max(y[5], 0.0)
    y[6] = _stick_projection(y_old[6], y[6])


@njit(**NJIT)
def full_branches(y: np.ndarray, p: np.ndarray, u: np.ndarray) -> int:
    """Which side of each switch the full model is on, as a bitmask (for event-aware step
    control): check valves carrying flow (rebound 1, compression 2), blow-off open (4, 8),
    floating piston stuck (16), chambers cavitating (rod side 32, head side 64)."""
    b = 0
    if y[2] > 0.0:
        b |= 1
    if y[3] > 0.0:
        b |= 2
    if y[4] > u[U_PBO_R]:
        b |= 4
    if y[5] > u[U_PBO_C]:
        b |= 8
    if y[6] == 0.0:
        b |= 16
    if y[0] <= p[I_PVAP]:
        b |= 32
    if y[1] <= p[I_PVAP]:
        b |= 64
    return b


@njit(**NJIT)
def reduced_branches(y: np.ndarray, p: np.ndarray, u: np.ndarray) -> int:
    """``full_branches`` of the reduced model: a check valve counts as open while the pressure
    difference exceeds its preload (the quasi-static chain flows); stuck 16, cavitation 32, 64."""
    pr = chamber_pressure(y[0], p)[0]
    ph = chamber_pressure(y[1], p)[0]
    b = 0
    if pr - ph > p[REB + D_PSET]:
        b |= 1
    if ph - pr > p[COM + D_PSET]:
        b |= 2
    if y[2] == 0.0:
        b |= 16
    if y[0] <= p[I_PVAP]:
        b |= 32
    if y[1] <= p[I_PVAP]:
        b |= 64
    return b


@njit(**NJIT)
def reduced_project(y_old: np.ndarray, y: np.ndarray) -> None:
    """Post-step constraint of the reduced model: stiction of the floating piston."""
    y[2] = _stick_projection(y_old[2], y[2])


@njit(**NJIT)
def chamber_volumes(x: float, v_g: float, p: np.ndarray) -> tuple[float, float]:
    """Rod- and head-side chamber volumes [m^3] at stroke x (2.34): the head side also gives way
    to the gas (volume v_g)."""
    return p[I_VR0] - p[I_AR] * x, p[I_VH0] + p[I_AH] * x - (v_g - p[I_VG0])


@njit(**NJIT)
def _chambers(s_r: float, s_h: float, x: float, v: float, v_g: float, p: np.ndarray):
    """Both chambers: whether their volumes (and the gas's) are positive, each pressure and
    compliance with its derivative, and the piston-gap leakage rod -> head (Eq. 2.37)."""
    vol_r, vol_h = chamber_volumes(x, v_g, p)
    ok = vol_r > 0.0 and vol_h > 0.0 and v_g > 0.0
    pr, dpr, cr, dcr = _chamber(s_r, vol_r, p[I_AIR_R], p[I_CCAV_R], p)
    ph, dph, ch, dch = _chamber(s_h, vol_h, p[I_AIR_H], p[I_CCAV_H], p)
    q_leak = p[I_GLEAK] * (pr - ph) + p[I_AGX] * v
    return ok, pr, dpr, cr, dcr, ph, dph, ch, dch, q_leak


@njit(**NJIT)
def _oil_volume_weight(state: float, volume: float, volume0: float, air: float, c_cav: float,
                       p: np.ndarray) -> float:
    """The oil volume a unit error of a chamber's pressure state stands for, relative to what it
    stands for in air-free oil: ``C / C_oil`` (1 without entrained air). Entrained air makes a
    chamber near the vapour pressure far more compliant (Eqs. 2.24-2.27: bubbles of ``V_a ~ 1/P``
    at ``beta_a = n P``), so a pressure error that costs nothing in force there moves oil."""
    c = _chamber(state, volume, air, c_cav, p)[2]
    if state > p[I_PVAP]:
        c_oil = chamber_compliance(state, volume, 0.0, p[I_BETA_L], p[I_BETA_C], p[I_AIR_N], p[I_PATM],
                                   p[I_PFLOOR])[0]
    else:  # a cavity: the compliance C_cav of the air-free oil at the vapour pressure (pack)
        c_oil = chamber_compliance(p[I_PVAP], volume0, 0.0, p[I_BETA_L], p[I_BETA_C], p[I_AIR_N], p[I_PATM],
                                   p[I_PFLOOR])[0]
    return max(c / c_oil, 1.0)


@njit(**NJIT)
def has_entrained_air(p: np.ndarray) -> bool:
    """Does either chamber carry entrained air (Eqs. 2.24-2.27)?"""
    return p[I_AIR_R] != 0.0 or p[I_AIR_H] != 0.0


@njit(**NJIT)
def jacobian_reuse_allowed(p: np.ndarray) -> bool:
    """May the fast solver reuse a factorised iteration matrix over steps (``fast.ros2_interval``)?
    Not with entrained air: a chamber's compliance then changes by orders of magnitude with its
    pressure near the vapour pressure (Eqs. 2.24-2.27), and a stale Jacobian let the aerated heavy
    car's oil drift 3-5x more than fresh ones (tests/physics/test_solver_v2.py)."""
    return not has_entrained_air(p)


@njit(**NJIT)
def weigh_chamber_errors(y: np.ndarray, y_new: np.ndarray, x: float, p: np.ndarray, err: np.ndarray) -> None:
    """Scale the error estimates ``err`` of the two chamber pressure states (the first two of
    the damper's states ``y`` -> ``y_new`` at stroke ``x``) to the oil volume they stand for
    (``_oil_volume_weight``, the larger of the step's two ends), so that the solver's pressure
    tolerance keeps the oil's volume balance wherever entrained air softens a chamber. Without
    entrained air it changes nothing. Why: with a little air (0.06 %), a heavy car on a rough
    road lost ~50 cm^3 of oil per violent cycle at the pressure tolerance alone (rod side near
    the vapour pressure), until the floating piston reached the main piston (issue 11)."""
    if not has_entrained_air(p):
        return
    i_g = gas_index(y.shape[0], p)
    w_r, w_h = 1.0, 1.0
    for z in (y, y_new):
        vol_r, vol_h = chamber_volumes(x, z[i_g], p)
        w_r = max(w_r, _oil_volume_weight(z[0], vol_r, p[I_VR0], p[I_AIR_R], p[I_CCAV_R], p))
        w_h = max(w_h, _oil_volume_weight(z[1], vol_h, p[I_VH0], p[I_AIR_H], p[I_CCAV_H], p))
    err[0] *= w_r
    err[1] *= w_h


@njit(**NJIT)
def _chamber_oil(state: float, volume: float, air: float, c_cav: float, p: np.ndarray) -> float:
    """The oil a chamber holds [m^3], as the volume it would fill at zero pressure: the quantity
    whose rate the mass-conserving continuity makes the chamber's net inflow (docs/model.md),
    ``S = V (1 + kappa P) + S_air(P)`` with ``dS_air/dP`` the air's part of the compliance
    (Eqs. 2.24-2.27: ``-V_a - n/(n-1) V_a P / beta_l`` above the air floor, linear below it), less
    a vapour cavity's volume. ``kappa`` is the oil's and tube's ``1/beta_l + 1/beta_c`` at either
    continuity (the thesis's volume form then creeps by its documented ``kappa P dV``)."""
    b_l, pv = p[I_BETA_L], p[I_PVAP]
    pres = state if state > pv else pv
    oil = volume * (1.0 + (1.0 / b_l + 1.0 / p[I_BETA_C]) * pres)
    if air > 0.0:
        n, floor = p[I_AIR_N], p[I_PFLOOR]
        pe = max(pres, floor)
        v_a = air * (p[I_PATM] / pe) ** (1.0 / n)
        oil -= v_a + n / (n - 1.0) * v_a * pe / b_l
        if pres < floor:
            oil += (v_a / (n * pe) - v_a / b_l) * (pres - floor)
    if state <= pv:
        oil += c_cav * (state - pv)
    return oil


@njit(**NJIT)
def chamber_oil(y: np.ndarray, x: float, p: np.ndarray) -> float:
    """The oil both chambers hold [m^3] (``_chamber_oil``) in the damper's states ``y`` at stroke
    ``x``. The ports and valves exchange oil between them, so without a solver error it changes
    only by what the disk valves' small compliance holds in passing (``C A_d^2 P_o``, below
    1e-8 m^3 at the default valves)."""
    vol_r, vol_h = chamber_volumes(x, y[gas_index(y.shape[0], p)], p)
    return (_chamber_oil(y[0], vol_r, p[I_AIR_R], p[I_CCAV_R], p)
            + _chamber_oil(y[1], vol_h, p[I_AIR_H], p[I_CCAV_H], p))


@njit(**NJIT)
def damper_weigh(y: np.ndarray, y_new: np.ndarray, inp: np.ndarray, p: np.ndarray, err: np.ndarray) -> None:
    """``weigh_chamber_errors`` for the damper on its own (the rig): the stroke from the input,
    less a mount's deflection (the last state) if there is one."""
    x = inp[0] - y_new[y_new.shape[0] - 1] if p[I_MOUNT_K] > 0.0 else inp[0]
    weigh_chamber_errors(y, y_new, x, p, err)


@njit(**NJIT)
def stroke_rate_partials(s_r: float, s_h: float, x: float, v_g: float, p: np.ndarray) -> tuple[float, float]:
    """Partial derivatives of the two chamber-pressure rates with respect to the stroke rate.

    Only the chambers see ``v`` (Eqs. 2.54-2.55, with the piston-gap film's share of the
    leakage, Eq. 2.37); no other state's rate depends on it, at either fidelity. This is the
    stiff hydraulic coupling a system that drives the stroke (the quarter car) needs in its
    Jacobian. Returns ``(d(ds_r/dt)/dv, d(ds_h/dt)/dv)`` [Pa/m].
    """
    vol_r, vol_h = chamber_volumes(x, v_g, p)
    pr, _, cr, _ = _chamber(s_r, vol_r, p[I_AIR_R], p[I_CCAV_R], p)
    ph, _, ch, _ = _chamber(s_h, vol_h, p[I_AIR_H], p[I_CCAV_H], p)
    k = p[I_KAPPA]
    return (p[I_AR] * (1.0 + k * pr) - p[I_AGX]) / cr, (p[I_AGX] - p[I_AH] * (1.0 + k * ph)) / ch


@njit(**NJIT)
def _shared_rates(y: np.ndarray, i_fp: int, v: float, a_t: float, q_out: float, q_in: float, cond: float,
                  dpr: float, cr: float, dcr: float, ph: float, dph: float, ch: float, dch: float, q_leak: float,
                  p: np.ndarray, f: np.ndarray, jac: np.ndarray, want_jac: bool) -> None:
    """The rates both fidelities share, written once: chamber continuity (Eqs. 2.54-2.55, 2.55
    with the relative velocity, docs/model.md correction 1) with the port flows ``q_out`` leaving
    and ``q_in`` entering the rod side, the floating piston (2.151-2.153) at state ``i_fp`` and
    the gas volume (2.154) after it. With ``want_jac`` the Jacobian is zeroed and these rows
    filled (``cond`` = d(flow rod -> head side)/d(p_r - p_h)); the caller adds its port terms.
    """
    a_h = p[I_AH]
    i_g = i_fp + 1
    acc, dacc_v, dacc_ph, dacc_vg, _, _ = _fp_accel(y[i_fp], y[i_g], ph, a_t, p)
    # The chambers' volume changes, -dV/dt, each scaled by the chamber's (1 + kappa p): with it
    # the oil's stored volume (the volume it would take at zero pressure) is conserved exactly;
    # without it (kappa = 0, the thesis's form) each cycle loses W / beta of oil for the
    # work W dissipated (docs/model.md, "Mass-conserving continuity")
    k = p[I_KAPPA]
    pr = chamber_pressure(y[0], p)[0]
    sweep_r = p[I_AR] * v * (1.0 + k * pr)
    sweep_h = (a_h * y[i_fp] - a_h * v) * (1.0 + k * ph)
    flow_r = sweep_r - q_out + q_in - q_leak
    flow_h = sweep_h + q_out - q_in + q_leak
    f[0] = flow_r / cr
    f[1] = flow_h / ch
    f[i_fp] = acc
    f[i_g] = a_h * y[i_fp]  # Eq. 2.154
    if want_jac:
        jac[:, :] = 0.0
        jac[0, 0] = (p[I_AR] * v * k * dpr - cond * dpr) / cr - flow_r * dcr / (cr * cr)
        jac[0, 1] = cond * dph / cr
        jac[1, 0] = cond * dpr / ch
        jac[1, 1] = ((a_h * y[i_fp] - a_h * v) * k * dph - cond * dph) / ch - flow_h * dch / (ch * ch)
        jac[1, i_fp] = a_h * (1.0 + k * ph) / ch
        if dph > 0.0:  # the head volume shrinks as the gas grows
            jac[1, i_g] = flow_h / (ch * ch) * (1.0 / p[I_BETA_L] + 1.0 / p[I_BETA_C])
        jac[i_fp, 1] = dacc_ph * dph
        jac[i_fp, i_fp] = dacc_v
        jac[i_fp, i_g] = dacc_vg
        jac[i_g, i_fp] = a_h


# --- full fidelity (8 states) ------------------------------------------------------------

@njit(**NJIT)
def _port_full(q: float, po: float, drive: float, p: np.ndarray, b: int, p_bo: float, a_k: float):
    """One port-valve chain: the port flow (2.82-2.87) and the valve pressure (2.133).

    Returns the two derivatives and their partials with respect to (q, drive, po).
    A check valve is open while it carries flow or while its driving pressure is positive
    (docs/model.md, correction 2); closed, the flow holds at zero.
    """
    n, inert = p[b + D_NP], p[b + D_INERT]
    q_on = q > 0.0
    qe = q if q_on else 0.0
    loss, dloss = port_loss(qe, p[b + D_AP], p[b + D_CLAM], p[b + D_KIN], p[b + D_KBL], p[I_RHO])
    head = drive - po - p[b + D_PSET] - loss
    # the branch the flow takes next: open while it carries flow or is being pushed open. The
    # Jacobian is the derivative on that side, so a step that opens the valve linearises the
    # open chain (port flow into the chambers and the valve); the closed-branch derivative
    # (all zero) made ROS2 integrate the stiff opening explicitly (issue 11).
    opening = q_on or head > 0.0
    if opening:
        dq, dq_q, dq_drive, dq_po = head / inert, -dloss / inert, 1.0 / inert, -1.0 / inert
    else:
        dq, dq_q, dq_drive, dq_po = 0.0, 0.0, 0.0, 0.0
    qk, qb, dqv = _valve_flow(po, p, b, p_bo, a_k)
    cad = (p[b + D_CBO] if po > p_bo else p[b + D_CBC]) * p[b + D_AD2]
    dpo = (n * qe - qk - qb) / cad
    return dq, dq_q, dq_drive, dq_po, dpo, (n / cad if opening else 0.0), -dqv / cad, qe, opening


@njit(**NJIT)
def full_rhs(y: np.ndarray, inp: np.ndarray, p: np.ndarray, u: np.ndarray, f: np.ndarray, jac: np.ndarray,
             want_jac: bool) -> int:
    """Time derivative of the 8 full-fidelity states (and its Jacobian if ``want_jac``)."""
    return full_rhs_xva(y, inp[0], inp[1], inp[2], p, u, f, jac, want_jac)


@njit(**NJIT)
def full_rhs_xva(y: np.ndarray, x: float, v: float, a_t: float, p: np.ndarray, u: np.ndarray, f: np.ndarray,
                 jac: np.ndarray, want_jac: bool) -> int:
    """``full_rhs`` with the kinematic input as scalars (stroke, stroke rate, tube acceleration)."""
    ok, pr, dpr, cr, dcr, ph, dph, ch, dch, q_leak = _chambers(y[0], y[1], x, v, y[7], p)
    if not ok:
        return BAD_VOLUME
    g = p[I_GLEAK]
    nr, nc = p[REB + D_NP], p[COM + D_NP]
    dqr, dqr_q, dqr_d, dqr_po, dpor, dpor_q, dpor_po, qer, open_r = _port_full(
        y[2], y[4], pr - ph, p, REB, u[U_PBO_R], u[U_AK_R])
    dqc, dqc_q, dqc_d, dqc_po, dpoc, dpoc_q, dpoc_po, qec, open_c = _port_full(
        y[3], y[5], ph - pr, p, COM, u[U_PBO_C], u[U_AK_C])
    _shared_rates(y, 6, v, a_t, nr * qer, nc * qec, g, dpr, cr, dcr, ph, dph, ch, dch, q_leak, p, f, jac,
                  want_jac)
    f[2] = dqr
    f[3] = dqc
    f[4] = dpor
    f[5] = dpoc
    if want_jac:
        on_r = 1.0 if open_r else 0.0  # one-sided: the side of the valve's next motion
        on_c = 1.0 if open_c else 0.0
        jac[0, 2] = -nr * on_r / cr
        jac[0, 3] = nc * on_c / cr
        jac[1, 2] = nr * on_r / ch
        jac[1, 3] = -nc * on_c / ch
        jac[2, 0] = dqr_d * dpr
        jac[2, 1] = -dqr_d * dph
        jac[2, 2] = dqr_q
        jac[2, 4] = dqr_po
        jac[3, 0] = -dqc_d * dpr
        jac[3, 1] = dqc_d * dph
        jac[3, 3] = dqc_q
        jac[3, 5] = dqc_po
        jac[4, 2] = dpor_q
        jac[4, 4] = dpor_po
        jac[5, 3] = dpoc_q
        jac[5, 5] = dpoc_po
    return OK


# --- reduced fidelity (4 states, quasi-static port-valve chains, Sect. 5.4) -----------------

#: residual of the chain balance, relative to its head, at which ``chain_flow`` takes its last
#: Newton step (quadratic convergence: the step leaves ~ its square)
CHAIN_NEWTON_TOL = 1e-6

@njit(**NJIT)
def chain_flow(drive: float, p: np.ndarray, b: int, p_bo: float, a_k: float) -> tuple[float, float, float]:
    """Quasi-static flow through a port-valve chain for a pressure difference ``drive``.

    Solves ``drive = P_set + P_o + dP_port(Q/N) `` with ``Q = Q_bleed(P_o) + Q_blowoff(P_o)``
    for the valve pressure ``P_o``: the residual is increasing in ``P_o`` on
    ``[0, drive - P_set]``, so a safeguarded Newton iteration always converges. It stops once
    the residual is below ``CHAIN_NEWTON_TOL`` x the head and applies that last Newton step to
    ``P_o`` and, linearly, to ``Q``: Newton's error is then the square of the residual's, so the
    chain balances to ~1e-12 of the head one flow evaluation sooner (the reduced model's right-
    hand side spends most of its time here).
    Returns ``(Q [m^3/s], dQ/d(drive), P_o)``; zero while the check valve is shut.
    """
    head = drive - p[b + D_PSET]
    if head <= 0.0:
        return 0.0, 0.0, 0.0
    n = p[b + D_NP]
    lo, hi = 0.0, head
    po = head
    tol = CHAIN_NEWTON_TOL * head + 1e-9
    qv, dqv, dr = 0.0, 0.0, 1.0
    for _ in range(100):
        qk, qb, dqv = _valve_flow(po, p, b, p_bo, a_k)
        qv = qk + qb
        loss, dloss = port_loss(qv / n, p[b + D_AP], p[b + D_CLAM], p[b + D_KIN], p[b + D_KBL], p[I_RHO])
        r = po + loss - head
        dr = 1.0 + dloss * dqv / n
        if abs(r) <= tol:
            step = r / dr
            if step < po:  # the last Newton step, unless it would leave the valve's range
                po -= step
                qv -= dqv * step
            break
        if r > 0.0:
            hi = po
        else:
            lo = po
        nxt = po - r / dr
        po = nxt if lo < nxt < hi else 0.5 * (lo + hi)
    return qv, dqv / dr, po


@njit(**NJIT)
def reduced_rhs(y: np.ndarray, inp: np.ndarray, p: np.ndarray, u: np.ndarray, f: np.ndarray, jac: np.ndarray,
                want_jac: bool) -> int:
    """Time derivative of the 4 reduced states (p_r, p_h, v_fp, v_g) and its Jacobian."""
    return reduced_rhs_xva(y, inp[0], inp[1], inp[2], p, u, f, jac, want_jac)


@njit(**NJIT)
def reduced_rhs_xva(y: np.ndarray, x: float, v: float, a_t: float, p: np.ndarray, u: np.ndarray, f: np.ndarray,
                    jac: np.ndarray, want_jac: bool) -> int:
    """``reduced_rhs`` with the kinematic input as scalars."""
    ok, pr, dpr, cr, dcr, ph, dph, ch, dch, q_leak = _chambers(y[0], y[1], x, v, y[3], p)
    if not ok:
        return BAD_VOLUME
    g = p[I_GLEAK]
    q_reb, dq_reb, _ = chain_flow(pr - ph, p, REB, u[U_PBO_R], u[U_AK_R])
    q_com, dq_com, _ = chain_flow(ph - pr, p, COM, u[U_PBO_C], u[U_AK_C])
    cond = dq_reb + dq_com + g  # d(internal flow r->h)/d(p_r - p_h)
    _shared_rates(y, 2, v, a_t, q_reb, q_com, cond, dpr, cr, dcr, ph, dph, ch, dch, q_leak, p, f, jac, want_jac)
    return OK


# --- outputs -------------------------------------------------------------------------------

@njit(**NJIT)
def _common_outputs(pr: float, ph: float, s_r: float, s_h: float, v_fp: float, v_g: float, inp: np.ndarray,
                    p: np.ndarray, out: np.ndarray) -> None:
    """Outputs shared by both fidelities: pressures, volumes, forces, gas and piston terms."""
    x, v, a_t = inp[0], inp[1], inp[2]
    vol_r, vol_h = chamber_volumes(x, v_g, p)
    pr_, _, cr, _ = _chamber(s_r, vol_r, p[I_AIR_R], p[I_CCAV_R], p)
    ph_, _, ch, _ = _chamber(s_h, vol_h, p[I_AIR_H], p[I_CCAV_H], p)
    _, _, _, _, pg, ff = _fp_accel(v_fp, v_g, ph, a_t, p)
    out[O_PR], out[O_PH], out[O_PG] = pr, ph, pg
    out[O_VOLR], out[O_VOLH] = vol_r, vol_h
    out[O_CR], out[O_CH] = cr, ch
    out[O_CAVR] = max(p[I_PVAP] - s_r, 0.0) * p[I_CCAV_R]
    out[O_CAVH] = max(p[I_PVAP] - s_h, 0.0) * p[I_CCAV_H]
    out[O_VFP], out[O_VG] = v_fp, v_g
    dp = pr - ph
    q_leak = p[I_GLEAK] * dp + p[I_AGX] * v
    out[O_QLEAK] = q_leak
    f_tau_p = shear_force(pr, ph, v, p)  # shear force on the piston, Eq. 2.45
    a_rod, a_r = p[I_AROD], p[I_AR]
    out[O_FGAS] = -a_rod * (ph - p[I_PATM])
    out[O_FDAMP] = a_r * dp
    out[O_FSHEAR] = -f_tau_p
    out[O_FRIG] = -rod_force(s_r, s_h, v, p)[0]  # Eq. 2.173 (W_p = 0): tension +
    out[O_FFRIC] = ff
    # power absorbed by the piston gap: pressure-driven leakage and the sheared film
    out[O_WLEAK] = dp * q_leak
    out[O_WSHEAR] = -f_tau_p * v
    out[O_WFRIC] = ff * v_fp  # floating-piston seal
    if p[I_SEAL_FC] != 0.0 or p[I_SEAL_C] != 0.0:
        out[O_WFRIC] += rod_seal_force(v, p)[0] * v  # and the rod-guide seal
    m = p[I_MFP]
    out[O_WINERT] = -m * a_t * v_fp  # work of the tube's acceleration on the floating piston
    gam = p[I_GAMMA]
    out[O_EGAS] = pg * v_g / (gam - 1.0)
    out[O_EPOT] = m * p[I_G] * (v_g - p[I_VG0]) / p[I_AH]
    out[O_STUCK] = 1.0 if v_fp == 0.0 else 0.0
    out[O_EKIN] = 0.5 * m * v_fp * v_fp


@njit(**NJIT)
def _valve_energy(po: float, p_bo: float, ad2: float, c_closed: float, c_open: float) -> float:
    """Energy stored in a disk valve's compliance, integral of P_o d(C A_d^2 P_o)."""
    if po <= p_bo:
        return 0.5 * c_closed * ad2 * po * po
    return 0.5 * ad2 * (c_closed * p_bo * p_bo + c_open * (po * po - p_bo * p_bo))


@njit(**NJIT)
def _reynolds(q: float, p: np.ndarray, b: int) -> float:
    d = math.sqrt(4.0 * p[b + D_AP] / math.pi)
    return p[I_RHO] * d * (q / p[b + D_AP]) / p[I_MU]


@njit(**NJIT)
def full_outputs(y: np.ndarray, inp: np.ndarray, p: np.ndarray, u: np.ndarray, out: np.ndarray) -> None:
    """Derived quantities of a full-fidelity state (see ``OUTPUTS`` for names and units)."""
    pr = chamber_pressure(y[0], p)[0]
    ph = chamber_pressure(y[1], p)[0]
    _common_outputs(pr, ph, y[0], y[1], y[6], y[7], inp, p, out)
    qr, qc = max(y[2], 0.0), max(y[3], 0.0)
    nr, nc = p[REB + D_NP], p[COM + D_NP]
    out[O_POR], out[O_POC] = y[4], y[5]
    out[O_QPR], out[O_QPC] = nr * qr, nc * qc
    qk, qb, _ = _valve_flow(y[4], p, REB, u[U_PBO_R], u[U_AK_R])
    out[O_QKR], out[O_QBR] = qk, qb
    w_valve = y[4] * (qk + qb)
    qk, qb, _ = _valve_flow(y[5], p, COM, u[U_PBO_C], u[U_AK_C])
    out[O_QKC], out[O_QBC] = qk, qb
    w_valve += y[5] * (qk + qb)
    out[O_WVALVE] = w_valve
    w_port = 0.0
    for b, q, n in ((REB, qr, nr), (COM, qc, nc)):
        loss, _ = port_loss(q, p[b + D_AP], p[b + D_CLAM], p[b + D_KIN], p[b + D_KBL], p[I_RHO])
        w_port += n * q * (loss + p[b + D_PSET])  # the check valve's preload dissipates too
    out[O_WPORT] = w_port
    out[O_EVALVE] = (_valve_energy(y[4], u[U_PBO_R], p[REB + D_AD2], p[REB + D_CBC], p[REB + D_CBO])
                     + _valve_energy(y[5], u[U_PBO_C], p[COM + D_AD2], p[COM + D_CBC], p[COM + D_CBO]))
    out[O_EKIN] += 0.5 * (nr * p[REB + D_INERT] * qr * qr + nc * p[COM + D_INERT] * qc * qc)
    out[O_CHKR], out[O_CHKC] = (1.0 if y[2] > 0.0 else 0.0), (1.0 if y[3] > 0.0 else 0.0)
    out[O_BOR], out[O_BOC] = (1.0 if y[4] > u[U_PBO_R] else 0.0), (1.0 if y[5] > u[U_PBO_C] else 0.0)
    out[O_RER], out[O_REC] = _reynolds(qr, p, REB), _reynolds(qc, p, COM)


@njit(**NJIT)
def reduced_outputs(y: np.ndarray, inp: np.ndarray, p: np.ndarray, u: np.ndarray, out: np.ndarray) -> None:
    """Derived quantities of a reduced-fidelity state (same layout as ``full_outputs``)."""
    pr = chamber_pressure(y[0], p)[0]
    ph = chamber_pressure(y[1], p)[0]
    _common_outputs(pr, ph, y[0], y[1], y[2], y[3], inp, p, out)
    w_valve, w_port = 0.0, 0.0
    for b, drive, i_bo, i_ak, o_po, o_qp, o_qk, o_qb, o_chk, o_bo, o_re in (
            (REB, pr - ph, U_PBO_R, U_AK_R, O_POR, O_QPR, O_QKR, O_QBR, O_CHKR, O_BOR, O_RER),
            (COM, ph - pr, U_PBO_C, U_AK_C, O_POC, O_QPC, O_QKC, O_QBC, O_CHKC, O_BOC, O_REC)):
        q, _, po = chain_flow(drive, p, b, u[i_bo], u[i_ak])
        qk, qb, _ = _valve_flow(po, p, b, u[i_bo], u[i_ak])
        out[o_po], out[o_qp], out[o_qk], out[o_qb] = po, q, qk, qb
        w_valve += po * (qk + qb)
        n = p[b + D_NP]
        loss, _ = port_loss(q / n, p[b + D_AP], p[b + D_CLAM], p[b + D_KIN], p[b + D_KBL], p[I_RHO])
        w_port += q * (loss + p[b + D_PSET])
        out[o_chk] = 1.0 if q > 0.0 else 0.0
        out[o_bo] = 1.0 if po > u[i_bo] else 0.0
        out[o_re] = _reynolds(q / n, p, b)
    out[O_WVALVE], out[O_WPORT] = w_valve, w_port
    out[O_EVALVE] = 0.0
