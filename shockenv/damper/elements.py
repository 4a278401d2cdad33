"""Constitutive laws of the damper's elements, compiled with numba.

Each function is pure and returns a value together with its derivative, so the
model can assemble an exact Jacobian for the implicit solvers. Equation numbers
are those of the thesis; corrections follow docs/model.md.
"""

from __future__ import annotations

import math

from numba import njit

from .._jit import NJIT

# Bender's entrance-length interpolation constants (Eqs. 2.74-2.79).
_BL_SQRT = 13.74
_BL_LAM = 64.0
_BL_BLEND = 0.00018


@njit(**NJIT)
def orifice_flow(dp: float, area: float, d_h: float, delta: float, cd_ult: float, rho: float,
                 mu: float) -> tuple[float, float]:
    """Flow through a sharp-edged orifice with Viersma's discharge coefficient.

    ``Cd = min(delta*sqrt(Re), Cd_ult)`` (Eqs. 2.97-2.98) gives two asymptotes,
    laminar ``q = 2 delta^2 A D_h dp / mu`` and turbulent ``q = Cd_ult A sqrt(2 dp / rho)``
    (Eqs. 2.101-2.103); the flow is the smaller one, signed like ``dp``.
    Returns ``(q [m^3/s], dq/ddp [m^3/(s Pa)])``.
    """
    if area <= 0.0:
        return 0.0, 0.0
    a = abs(dp)
    k_lam = 2.0 * delta * delta * area * d_h / mu
    k_turb = cd_ult * area * math.sqrt(2.0 / rho)
    a_transition = (k_turb / k_lam) ** 2
    if a <= a_transition:
        q, dq = k_lam * a, k_lam
    else:
        r = math.sqrt(a)
        q, dq = k_turb * r, 0.5 * k_turb / r
    return (q if dp >= 0.0 else -q), dq


@njit(**NJIT)
def blow_off_flow(p_o: float, p_bo: float, k_open: float, circumference: float, delta: float,
                  cd_ult: float, rho: float, mu: float) -> tuple[float, float]:
    """Flow through the opened disk gap of a blow-off valve (Eqs. 2.104-2.107).

    The opening grows linearly above the blow-off pressure,
    ``y_b = k_open (p_o - p_bo)`` with ``k_open = (C_ao/C_oo) C_bo A_d``
    (Eqs. 2.121-2.123 with docs/model.md, corrections 3 and 4), so the gap is a slit of area
    ``2 pi a y_b`` and hydraulic diameter ``2 y_b``. Returns ``(q, dq/dp_o)``; zero when closed.
    """
    if p_o <= p_bo:
        return 0.0, 0.0
    y_b = k_open * (p_o - p_bo)
    k_lam = 4.0 * delta * delta * circumference * y_b * y_b / mu
    dk_lam = 8.0 * delta * delta * circumference * y_b * k_open / mu
    k_turb = cd_ult * circumference * y_b * math.sqrt(2.0 / rho)
    dk_turb = cd_ult * circumference * k_open * math.sqrt(2.0 / rho)
    if p_o * k_lam <= k_turb * math.sqrt(p_o):
        return k_lam * p_o, k_lam + p_o * dk_lam
    r = math.sqrt(p_o)
    return k_turb * r, 0.5 * k_turb / r + r * dk_turb


@njit(**NJIT)
def port_loss(q: float, area: float, c_lam: float, k_inlet: float, k_blend: float,
              rho: float) -> tuple[float, float]:
    """Static pressure loss of a short port tube, Bender's interpolation (Eqs. 2.78-2.80).

    ``dP = rho/2 K(Re) V^2`` with ``K = k_inlet + 13.74 sqrt(z) + (k_blend + 64 z - 13.74 sqrt(z))
    / (1 + 0.00018 z^-2)`` and ``z = (L/D)/Re``. Written in the mean velocity ``V`` with
    ``c_lam = (L/D) mu / (rho D)`` (so ``z V = c_lam``), which keeps it finite and smooth at
    ``V = 0`` where it tends to Hagen-Poiseuille. Sharp inlet (2.79): ``k_inlet = 1.5,
    k_blend = 0.75``; rounded (2.78): ``1.0, 1.25``. Returns ``(dP [Pa], ddP/dq)`` for ``q >= 0``.
    """
    if q <= 0.0:
        return 0.0, 0.5 * rho * _BL_LAM * c_lam / area
    v = q / area
    s = math.sqrt(v)
    sc = math.sqrt(c_lam)
    den = c_lam * c_lam + _BL_BLEND * v * v
    w = c_lam * c_lam / den
    dw = -c_lam * c_lam * 2.0 * _BL_BLEND * v / (den * den)
    inner = k_blend * v * v + _BL_LAM * c_lam * v - _BL_SQRT * sc * v * s
    kv2 = k_inlet * v * v + _BL_SQRT * sc * v * s + w * inner
    dkv2 = (2.0 * k_inlet * v + 1.5 * _BL_SQRT * sc * s + dw * inner
            + w * (2.0 * k_blend * v + _BL_LAM * c_lam - 1.5 * _BL_SQRT * sc * s))
    return 0.5 * rho * kv2, 0.5 * rho * dkv2 / area


@njit(**NJIT)
def chamber_compliance(p: float, volume: float, air_volume_atm: float, beta_liquid: float,
                       beta_tube: float, air_index: float, p_atm: float,
                       p_air_floor: float) -> tuple[float, float]:
    """Effective compliance of a chamber, ``C = (V - V_a)/beta_l + V_a/beta_a + V/beta_c``.

    Liquid (2.20), entrained air as isentropic bubbles ``V_a = V_a0 (P_atm/P)^(1/n)`` with
    ``beta_a = n P`` (2.24-2.27) and the tube wall reflected into the fluid domain (2.23),
    combined as in Eq. 2.33. Air is evaluated no lower than ``p_air_floor`` so the
    compliance stays finite. Returns ``(C [m^3/Pa], dC/dp)``.
    """
    c = volume / beta_liquid + volume / beta_tube
    if air_volume_atm <= 0.0:
        return c, 0.0
    pe = max(p, p_air_floor)
    v_air = air_volume_atm * (p_atm / pe) ** (1.0 / air_index)
    c += v_air / (air_index * pe) - v_air / beta_liquid
    if p <= p_air_floor:
        return c, 0.0
    dc = v_air / (air_index * pe * beta_liquid) - v_air * (1.0 + air_index) / (air_index * air_index * pe * pe)
    return c, dc


@njit(**NJIT)
def seal_friction(v: float, direction: float, f_static: float, f_dynamic: float, decay: float,
                  viscous: float) -> tuple[float, float]:
    """Friction of the floating-piston seal sliding in ``direction`` (+1/-1), Eqs. 2.149-2.150.

    ``F = direction [(F_s - F_d) exp(-c direction v) + F_d] + b v``: the thesis's decay from
    static to dynamic friction plus a viscous drag ``b v`` of the seal's oil film. With
    ``direction = sign(v)`` this is the sliding law; a fixed ``direction`` continues it smoothly
    through ``v = 0`` (for event location). The stick branch of Eq. 2.152 is the caller's.
    Returns ``(F [N], dF/dv [N s/m])``; positive ``F`` opposes positive ``v``.
    """
    e = (f_static - f_dynamic) * math.exp(-decay * direction * v)
    return direction * (e + f_dynamic) + viscous * v, viscous - decay * e


@njit(**NJIT)
def sliding_friction(v: float, f_static: float, f_dynamic: float, decay: float,
                     viscous: float) -> tuple[float, float]:
    """``seal_friction`` sliding in the direction of ``v`` (``v != 0``), Eqs. 2.149-2.150.

    ``F = sign(v) [(F_s - F_d) exp(-c |v|) + F_d] + b v``. Returns ``(F [N], dF/dv)``.
    """
    return seal_friction(v, 1.0 if v > 0.0 else -1.0, f_static, f_dynamic, decay, viscous)


@njit(**NJIT)
def gas_pressure(volume: float, p0: float, v0: float, gamma: float) -> tuple[float, float]:
    """Adiabatic nitrogen, ``P = P0 (V0/V)^gamma`` (Eq. 2.164). Returns ``(P, dP/dV)``."""
    p = p0 * (v0 / volume) ** gamma
    return p, -gamma * p / volume


def walther_viscosity_cst(temperature_c: float, nu_40c_cst: float, nu_100c_cst: float) -> float:
    """Kinematic viscosity [mm^2/s = cSt] at ``temperature_c`` by the Walther equation (ASTM D341),
    ``log10 log10(nu + 0.7) = A - B log10(T)`` with ``T`` in K, through the oil's data-sheet
    viscosities at 40 and 100 degC. (Plain Python: evaluated once when the parameters are packed.)"""
    t1, t2 = math.log10(313.15), math.log10(373.15)
    w1, w2 = math.log10(math.log10(nu_40c_cst + 0.7)), math.log10(math.log10(nu_100c_cst + 0.7))
    b = (w1 - w2) / (t2 - t1)
    a = w1 + b * t1
    return 10.0 ** (10.0 ** (a - b * math.log10(temperature_c + 273.15))) - 0.7
