"""Steady force-velocity characteristic of the damper for a given valve command.

At a constant stroke rate the chambers settle, the port-valve chains carry the swept flow
``A_r |v|`` (the rod-side annulus; the rod volume goes to the gas) and the head side sits at
the gas pressure. The pressure drop across the piston is the root of the chain's monotone
flow equation (the reduced model's ``chain_flow``); the rig force then follows Eq. 2.173.
This is the quasi-static map a semi-active controller inverts, and the curve dampers are
specified by.
"""

from __future__ import annotations

import numpy as np

from . import model
from .params import DamperParams


def _drop_for_flow(q: float, p: np.ndarray, base: int, p_bo: float, a_k: float) -> float:
    """Pressure difference that drives flow ``q`` through a chain (bisection on a monotone map)."""
    if q <= 0.0:
        return 0.0
    lo, hi = 0.0, 1e6
    while model.chain_flow(hi, p, base, p_bo, a_k)[0] < q:
        hi *= 2.0
        if hi > 1e10:
            raise ValueError(f"no pressure below 1e10 Pa drives {q:g} m^3/s through the valve")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if model.chain_flow(mid, p, base, p_bo, a_k)[0] < q:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-9 * hi:
            break
    return 0.5 * (lo + hi)


def steady_force(params: DamperParams, velocity_mps: np.ndarray | float, command: np.ndarray | None = None,
                 include_gas: bool = True) -> np.ndarray:
    """Rig force [N] (tension positive) at constant stroke rates ``velocity_mps`` [m/s].

    ``command`` is the valve command ``(P_bo reb, P_bo comp [Pa], bleed reb, bleed comp [m^2])``
    (default: the parameter set's own). ``include_gas=False`` returns the damping part
    ``A_r (P_r - P_h)`` (plus the rod-guide seal, when the set has one) only. Leakage,
    compressibility and floating-piston friction are neglected (steady state).
    """
    p = model.pack(params)
    u = model.nominal_command(params) if command is None else np.asarray(command, dtype=float)
    v = np.atleast_1d(np.asarray(velocity_mps, dtype=float))
    if not np.all(np.isfinite(v)):
        raise ValueError("velocity_mps must be finite")
    a_r = params.rod_side_area_m2
    gas = -model.static_rod_force(params) if include_gas else 0.0  # the gas on the rod, Eq. 2.173 at rest
    out = np.empty_like(v)
    for i, vi in enumerate(v):
        if vi >= 0.0:
            dp = _drop_for_flow(a_r * vi, p, model.REB, u[model.U_PBO_R], u[model.U_AK_R])
        else:
            dp = -_drop_for_flow(-a_r * vi, p, model.COM, u[model.U_PBO_C], u[model.U_AK_C])
        out[i] = gas + a_r * dp
    if p[model.I_SEAL_FC] != 0.0 or p[model.I_SEAL_C] != 0.0:  # the rod-guide seal resists the stroke
        for i, vi in enumerate(v):
            out[i] += model.rod_seal_force(vi, p)[0]
    return out if np.ndim(velocity_mps) else out[:1]
