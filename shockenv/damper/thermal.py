"""Oil temperature as a slow state heated by the damper's dissipation (``ThermalParams``).

One lumped heat capacity ``C`` [J/K] (oil and tube) at temperature ``T`` loses heat to the
ambient air through one conductance ``G`` [W/K] and takes in the dissipated power ``P`` [W]:

    C dT/dt = P - G (T - T_amb)

(Newton's law of cooling on a single thermal mass, a lumped-capacitance model: the Biot number
of a thin steel tube with stirred oil is small). The temperature sets the oil's viscosity by the
Walther law of ``FluidParams`` (ASTM D341), i.e. the packed entries ``model.VISCOUS_ENTRIES``.

Why it is advanced outside the stiff solver: the thermal time constant ``C / G`` is minutes
(tens of seconds at the very least), the hydraulics' are micro- to milliseconds. Holding the
temperature over a rig segment or an env control step (milliseconds to a tenth of a second) and
then stepping it with the energy dissipated in that interval is exact for the linear law at
constant power (the exponential step below) and changes the viscosity by far less per update
than the solver's tolerance would notice; putting ``T`` into the ROS2 state would add a state
whose error norm and Jacobian column mean nothing at the hydraulic time scale.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from . import model
from .params import DamperParams, ThermalParams

__all__ = ["advance_env_temperatures", "oil_temperature_curve", "oil_temperature_step", "reset_env_temperature"]


def oil_temperature_step(temperature_c: float, heat_j: float, dt_s: float, thermal: ThermalParams) -> float:
    """The oil temperature [degC] after ``dt_s`` [s] from ``temperature_c`` with the heat ``heat_j``
    [J] dissipated at constant power over the interval (``oil_temperature_curve`` at its end)."""
    if not (math.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f"dt_s = {dt_s!r}: must be finite and > 0")
    if not math.isfinite(heat_j):
        raise ValueError(f"heat_j = {heat_j!r}: must be finite")
    return float(oil_temperature_curve(temperature_c, heat_j / dt_s, np.array([dt_s]), thermal)[0])


def oil_temperature_curve(temperature_c: float, power_w: float, times_s: np.ndarray,
                          thermal: ThermalParams) -> np.ndarray:
    """The oil temperature [degC] at ``times_s`` [s] after starting at ``temperature_c`` under the
    constant dissipated power ``power_w`` [W]: the exact solution of ``C dT/dt = P - G (T - T_amb)``,
    ``T(t) = T_inf + (T0 - T_inf) exp(-G t / C)`` with ``T_inf = T_amb + P / G`` (at ``G = 0``:
    ``T0 + P t / C``)."""
    if not thermal.enabled:
        raise ValueError("ThermalParams.heat_capacity_jpk = None: the thermal state is off")
    t = np.asarray(times_s, dtype=float)
    c, g = thermal.heat_capacity_jpk, thermal.conductance_wpk
    # the same solution written as T0 + (P - G (T0 - T_amb)) t/C (1 - exp(-x))/x with x = G t / C:
    # finite for any G >= 0 (P/G overflows for a tiny G), the ramp T0 + P t / C at G = 0
    x = g * t / c
    with np.errstate(invalid="ignore", divide="ignore"):
        phi = np.where(x > 0.0, -np.expm1(-x) / np.where(x > 0.0, x, 1.0), 1.0)
    return temperature_c + (power_w - g * (temperature_c - thermal.ambient_temperature_c)) * t / c * phi


def advance_env_temperatures(temperatures_c: np.ndarray, heat_j: np.ndarray, dt_s: float,
                             params: DamperParams | Sequence[DamperParams], ps_damper: np.ndarray,
                             cars: np.ndarray | None = None) -> None:
    """One control step of the oil temperature of each car in ``cars`` (default: all), in place.

    ``temperatures_c`` (n,) the cars' oil temperatures, ``heat_j`` (n,) the energy each car put
    into its damper over the step (the kernel's report ``R_EDISS``: dissipation plus the change
    of stored gas/oil/mount energy; over the thermal time constant the stored part nets out, and
    its largest swing, ~200 N x 0.1 m = 20 J, is a few hundredths of a kelvin at C ~ 1 kJ/K),
    ``params`` the cars' damper parameters (one for all or one per car), ``ps_damper`` (n,
    N_PARAMS) the damper part of the packed rows the kernel reads (``SimCore.ps[:, N_VEHICLE:]``,
    a view): each stepped car's viscosity entries are rewritten there (``model.set_viscosity``).
    """
    idx = range(len(temperatures_c)) if cars is None else np.flatnonzero(cars) if np.asarray(cars).dtype == bool \
        else np.asarray(cars)
    for i in idx:
        pi = params if isinstance(params, DamperParams) else params[i]
        t_new = oil_temperature_step(float(temperatures_c[i]), float(heat_j[i]), dt_s, pi.thermal)
        _check_range(t_new, f"car {i}")
        temperatures_c[i] = t_new
        model.set_viscosity(ps_damper[i], pi, t_new)


def reset_env_temperature(temperatures_c: np.ndarray, i: int, params: DamperParams, ps_damper_row: np.ndarray) -> None:
    """Start car ``i``'s episode with its oil at ``params.fluid.temperature_c``: the temperature and
    the viscosity entries of its packed row (a row the env kept from the last episode still holds
    the heated oil's viscosity; rewritten, it is bit for bit ``model.pack``'s)."""
    temperatures_c[i] = params.fluid.temperature_c
    model.set_viscosity(ps_damper_row, params, params.fluid.temperature_c)


def _check_range(temperature_c: float, where: str) -> None:
    if not -60.0 <= temperature_c <= 200.0:
        raise ValueError(f"oil temperature {temperature_c:.4g} degC ({where}): outside the Walther law's range "
                         f"[-60, 200] degC (check ThermalParams.heat_capacity_jpk and conductance_wpk)")
