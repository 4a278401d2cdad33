"""Test-rig (dyno) simulator: stroke the damper and record everything.

The rig holds the rod and strokes the tube (thesis Sect. 2.10.3), so the tube's
acceleration is ``-dv/dt`` and the output is the rig force of Eq. 2.173 (positive =
tension). Strokes start from rest at mid-stroke (x = 0), as in thesis Sect. 3.2.

>>> from shockenv.damper import Damper
>>> result = run_rig(Damper(), SineStroke(frequency_hz=5.0, peak_velocity_mps=0.1))
>>> round(result.column("force_rig")[0])
-197
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from .damper import Damper, model
from .solvers import SolverError, SolverName, solve

#: output spacing per fidelity [s] (the fast solver's error-controlled steps land on it; with
#: ``mode="fixed"`` it is the step); see scripts/bench_accuracy.py for the accuracy
DEFAULT_STEP_S = {"full": 2e-4, "reduced": 2e-4}


@dataclass(frozen=True)
class SineStroke:
    """A sinusoidal stroke from rest: ``v(t) = s V sin(2 pi f t)``, ``x(t) = s (V/w)(1 - cos w t)``.

    Give exactly one of ``peak_velocity_mps`` or ``amplitude_m`` (``V = amplitude * w``; the
    stroke then spans ``2 * amplitude`` from rest). ``start`` picks the first half-cycle
    (``s = -1`` for compression, the thesis's choice in Sect. 3.2.1).
    """

    frequency_hz: float
    peak_velocity_mps: float | None = None
    amplitude_m: float | None = None
    cycles: float = 1.0
    start: Literal["compression", "extension"] = "compression"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.frequency_hz) and self.frequency_hz > 0):
            raise ValueError(f"frequency_hz = {self.frequency_hz!r}: must be finite and > 0")
        if (self.peak_velocity_mps is None) == (self.amplitude_m is None):
            raise ValueError("give exactly one of peak_velocity_mps and amplitude_m, got "
                             f"peak_velocity_mps = {self.peak_velocity_mps!r}, amplitude_m = {self.amplitude_m!r}")
        for name in ("peak_velocity_mps", "amplitude_m"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: must be finite and > 0")
        if not (math.isfinite(self.cycles) and self.cycles > 0):
            raise ValueError(f"cycles = {self.cycles!r}: must be finite and > 0")
        if self.start not in ("compression", "extension"):
            raise ValueError(f"start = {self.start!r}: must be 'compression' or 'extension'")

    @property
    def omega(self) -> float:
        return 2.0 * math.pi * self.frequency_hz

    @property
    def v_max(self) -> float:
        """Peak stroke velocity [m/s]."""
        return self.peak_velocity_mps if self.peak_velocity_mps is not None else self.amplitude_m * self.omega

    @property
    def duration_s(self) -> float:
        return self.cycles / self.frequency_hz

    @property
    def label(self) -> str:
        return f"{self.v_max * 1e3:.0f} mm/s, {self.frequency_hz:g} Hz"

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """Kinematic input ``(x, v, a_tube)`` at times ``t``, shape ``t.shape + (3,)``."""
        t = np.asarray(t, dtype=float)
        s = -1.0 if self.start == "compression" else 1.0
        w, vm = self.omega, self.v_max
        x = s * vm / w * (1.0 - np.cos(w * t))
        v = s * vm * np.sin(w * t)
        a_tube = -s * vm * w * np.cos(w * t)  # rod held, tube stroked: x_t = -x
        return np.stack([x, v, a_tube], axis=-1)


@dataclass(frozen=True)
class VelocitySeries:
    """Any stroke given as a velocity time series (piecewise linear between the samples).

    The stroke integrates exactly from ``x = 0`` at ``t_s[0]``; beyond the last sample the
    velocity holds its last value.
    """

    t_s: np.ndarray
    v_mps: np.ndarray
    label: str = "velocity series"

    def __post_init__(self) -> None:
        t = np.asarray(self.t_s, dtype=float)
        v = np.asarray(self.v_mps, dtype=float)
        if t.ndim != 1 or t.size < 2 or t.shape != v.shape:
            raise ValueError(f"t_s and v_mps must be 1-D of equal length >= 2, got shapes {t.shape} and {v.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise ValueError("t_s and v_mps must be finite")
        if np.any(np.diff(t) <= 0):
            raise ValueError("t_s must be strictly increasing")
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "v_mps", v)
        dt = np.diff(t)
        object.__setattr__(self, "_x", np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)]))
        object.__setattr__(self, "_slope", np.append(np.diff(v) / dt, 0.0))

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1] - self.t_s[0])

    def __call__(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        k = np.clip(np.searchsorted(self.t_s, t, side="right") - 1, 0, self.t_s.size - 1)
        tau = t - self.t_s[k]
        slope = self._slope[k]
        v = self.v_mps[k] + slope * tau
        x = self._x[k] + self.v_mps[k] * tau + 0.5 * slope * tau * tau
        return np.stack([x, v, -slope], axis=-1)


@dataclass(frozen=True)
class MeasuredStroke:
    """A measured stroke: displacement samples of a dyno record, interpolated.

    ``x_m`` (damper frame: stroke from mid-stroke, extension positive, see docs/model.md) is
    taken as already low-pass filtered (``shockenv.fit.preprocess``); a C2 cubic spline through
    it gives ``x``, ``v = dx/dt`` and the tube acceleration ``-d2x/dt2`` (the rig holds the rod).
    Rig time 0 is ``t_s[0]``; beyond the last sample the motion holds still. ``run_rig`` starts
    the damper at rest at the record's first position (``rest_state``), not at mid-stroke.
    """

    t_s: np.ndarray
    x_m: np.ndarray
    label: str = "measured stroke"

    def __post_init__(self) -> None:
        from scipy.interpolate import CubicSpline

        t = np.asarray(self.t_s, dtype=float)
        x = np.asarray(self.x_m, dtype=float)
        if t.ndim != 1 or t.size < 4 or t.shape != x.shape:
            raise ValueError(f"t_s and x_m must be 1-D of equal length >= 4, got shapes {t.shape} and {x.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
            raise ValueError("t_s and x_m must be finite")
        if np.any(np.diff(t) <= 0):
            raise ValueError("t_s must be strictly increasing")
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "x_m", x)
        object.__setattr__(self, "_spline", CubicSpline(t - t[0], x, bc_type="not-a-knot"))

    @classmethod
    def from_velocity(cls, t_s: np.ndarray, v_mps: np.ndarray, x0_m: float = 0.0,
                      label: str = "measured stroke") -> MeasuredStroke:
        """From a measured stroke rate, integrated (trapezoidal) from ``x0_m``."""
        t = np.asarray(t_s, dtype=float)
        v = np.asarray(v_mps, dtype=float)
        if t.shape != v.shape or t.ndim != 1:
            raise ValueError(f"t_s and v_mps must be 1-D of equal length, got shapes {t.shape} and {v.shape}")
        x = x0_m + np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
        return cls(t, x, label)

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1] - self.t_s[0])

    @property
    def frequency_hz(self) -> float:
        """Dominant stroke frequency (periodogram peak of the detrended stroke) [Hz]."""
        from scipy import signal

        fs = 1.0 / float(np.median(np.diff(self.t_s)))
        f, pxx = signal.periodogram(signal.detrend(self.x_m), fs=fs, nfft=max(8 * self.x_m.size, 4096))
        return float(f[int(np.argmax(pxx[1:])) + 1])

    @property
    def v_max(self) -> float:
        """Peak stroke rate of the interpolated motion [m/s]."""
        tt = np.linspace(0.0, self.duration_s, 8 * self.t_s.size)
        return float(np.max(np.abs(self._spline(tt, 1))))

    def rest_state(self, damper: Damper) -> np.ndarray:
        """The damper at rest at the record's first stroke ``x0``: the gas holds ``V_g0 + A_rod x0``
        (the rod volume, Eq. 2.154 at rest) at the adiabatic pressure of Eq. 2.164, both chambers at
        that pressure, no flow."""
        d = damper.params
        x0 = float(self.x_m[0])
        lo, hi = d.stroke_limits_m
        if not lo < x0 < hi:
            raise ValueError(f"the record starts at stroke x = {x0:.4g} m, outside the damper's stroke "
                             f"({lo:.4g}, {hi:.4g}) m: check the displacement offset and sign")
        y = damper.initial_state()
        x_d, delta = x0, 0.0
        for _ in range(1 if d.mount.rigid else 4):  # behind a mount: its deflection under the rest force
            v_g = d.gas.volume_m3 + d.rod_area_m2 * x_d
            p = d.gas.pressure_pa * (d.gas.volume_m3 / v_g) ** d.gas.ratio_of_specific_heats
            if not d.mount.rigid:  # F_0 - k delta = F_d(rest at x_d), MountParams; converges in a few passes
                f_rest = model.rod_force(p, p, 0.0, damper.packed)[0]
                delta = (damper.packed[model.I_MOUNT_F0] - f_rest) / d.mount.stiffness_npm
                x_d = x0 - delta
        y[0] = y[1] = p
        y[damper.gas_index] = v_g
        if not d.mount.rigid:
            y[-1] = delta
        return y

    def __call__(self, t: np.ndarray) -> np.ndarray:
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration_s)
        held = np.asarray(t) >= self.duration_s
        x = self._spline(t)
        v = np.where(held, 0.0, self._spline(t, 1))
        a = np.where(held, 0.0, self._spline(t, 2))
        return np.stack([x, v, -a], axis=-1)


Stroke = SineStroke | VelocitySeries | MeasuredStroke


@dataclass(frozen=True)
class EnergyBalance:
    """Energy terms of a rig run over ``[t_start, t_end]`` [J]."""

    work_in_j: float  # rig and atmosphere on the rod, plus the tube's inertia on the floating piston
    dissipated_j: dict[str, float]
    stored_change_j: dict[str, float]

    @property
    def dissipated_total_j(self) -> float:
        return sum(self.dissipated_j.values())

    @property
    def stored_change_total_j(self) -> float:
        return sum(self.stored_change_j.values())

    @property
    def residual_j(self) -> float:
        return self.work_in_j - self.dissipated_total_j - self.stored_change_total_j

    @property
    def relative_residual(self) -> float:
        return self.residual_j / max(abs(self.dissipated_total_j), 1e-300)


def _trapezoid(y: np.ndarray, t: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


@dataclass(frozen=True)
class RigResult:
    """A recorded rig run: time, kinematics, states, and every model output."""

    damper: Damper
    stroke: Stroke
    solver: str
    t_s: np.ndarray
    inputs: np.ndarray  # (x, v, a_tube) per sample
    states: np.ndarray
    outputs: dict[str, np.ndarray] = field(repr=False)
    command: np.ndarray = field(repr=False)
    #: oil temperature per sample [degC] when ``DamperParams.thermal`` is on (the viscosity follows it
    #: per ``THERMAL_SEGMENT_S`` segment, held at the segment's start value)
    oil_temperature_c: np.ndarray | None = field(default=None, repr=False)

    @property
    def damper_inputs(self) -> np.ndarray:
        """The damper's own ``(x, v, a_tube)`` per sample: ``inputs`` net of a mount's deflection."""
        return self.damper.damper_inputs(self.states, self.inputs)

    def column(self, name: str) -> np.ndarray:
        """One recorded quantity by name (see ``units``)."""
        cols = self.columns()
        if name not in cols:
            raise KeyError(f"no column {name!r}; available: {', '.join(cols)}")
        return cols[name][0]

    def columns(self) -> dict[str, tuple[np.ndarray, str]]:
        """Every recorded quantity as ``name -> (values, SI unit)``."""
        cols: dict[str, tuple[np.ndarray, str]] = {
            "time": (self.t_s, "s"),
            "x": (self.inputs[:, 0], "m"),
            "v": (self.inputs[:, 1], "m/s"),
            "a_tube": (self.inputs[:, 2], "m/s2"),
        }
        for i, (name, unit) in enumerate(zip(self.damper.state_names, self.damper.state_units)):
            cols[f"state_{name}"] = (self.states[:, i], unit)
        for name, unit in model.OUTPUTS:
            cols[name] = (self.outputs[name], unit)
        if self.damper.mounted:  # force_rig is the force through the mount
            di = self.damper_inputs
            cols["x_damper"] = (di[:, 0], "m")
            cols["v_damper"] = (di[:, 1], "m/s")
        if self.oil_temperature_c is not None:
            cols["oil_temperature"] = (self.oil_temperature_c, "degC")
        return cols

    @property
    def units(self) -> dict[str, str]:
        return {name: unit for name, (_, unit) in self.columns().items()}

    def to_csv(self, path: str | Path) -> Path:
        """Write a CSV with one column per quantity; headers are ``name [unit]``.

        The file is written beside ``path`` and renamed onto it at the end: an interrupted write
        (Ctrl-C, SIGTERM, an error) leaves no half-written file and any earlier one intact.
        """
        from . import _output

        path = Path(path)
        cols = self.columns()
        data = np.column_stack([values for values, _ in cols.values()])
        with _output.replace_files([path], "csv") as (tmp,), tmp.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow([f"{name} [{unit}]" for name, (_, unit) in cols.items()])
            writer.writerows(np.char.mod("%.10g", data).tolist())
        return path

    def window(self, t_start: float | None = None, t_end: float | None = None) -> np.ndarray:
        """Boolean mask of the samples in ``[t_start, t_end]``."""
        lo = self.t_s[0] if t_start is None else t_start
        hi = self.t_s[-1] if t_end is None else t_end
        return (self.t_s >= lo - 1e-12) & (self.t_s <= hi + 1e-12)

    def energy_balance(self, t_start: float | None = None, t_end: float | None = None) -> EnergyBalance:
        """Work in, dissipation and stored-energy change over a time window.

        Over any interval: work by the rig and atmosphere on the rod (``(F_rig - P_atm A_rod) v``)
        plus the tube's inertial load on the floating piston equals the dissipation (ports
        with their check-valve preloads, bleed and blow-off orifices, gap leakage, film shear,
        seal friction) plus the change of stored energy (oil, air and tube compliance, gas,
        disk valves, kinetic energy of port oil and floating piston, piston weight). Behind a
        mount the rig's force works on the whole strut's stroke and the atmosphere on the rod's
        (the damper's) stroke; the mount adds its damping's dissipation and its spring's energy.
        """
        m = self.window(t_start, t_end)
        t, o = self.t_s[m], {k: v[m] for k, v in self.outputs.items()}
        p = self.damper.packed
        v = self.inputs[m, 1]
        if self.damper.mounted:
            v_d = self.damper_inputs[m, 1]
            work = _trapezoid(o["force_rig"] * v - p[model.I_PATM] * p[model.I_AROD] * v_d + o["power_inertial"], t)
        else:
            work = _trapezoid((o["force_rig"] - p[model.I_PATM] * p[model.I_AROD]) * v + o["power_inertial"], t)
        dissipated = {
            "ports": _trapezoid(o["power_port"], t),
            "valves": _trapezoid(o["power_valve"], t),
            "leakage": _trapezoid(o["power_leak"], t),
            "shear": _trapezoid(o["power_shear"], t),
            "friction": _trapezoid(o["power_friction"], t),
        }
        chambers = 0.0
        for i_state, pres, comp in ((0, o["p_r"], o["c_r"]), (1, o["p_h"], o["c_h"])):
            s = self.states[m, i_state]  # the stored volume changes by C ds (cavity included)
            pc = pres * comp
            chambers += float(np.sum(0.5 * (pc[1:] + pc[:-1]) * np.diff(s)))
        # with mass-conserving continuity the stored volume also grows by kappa p dV as a chamber's
        # walls move (FluidParams.continuity, docs/model.md, "Mass-conserving continuity")
        k = p[model.I_KAPPA]
        if k > 0.0:
            v_own = self.damper_inputs[m, 1] if self.damper.mounted else v
            dv_r, dv_h = -p[model.I_AR] * v_own, p[model.I_AH] * (v_own - o["v_fp"])
            chambers += _trapezoid(k * (o["p_r"] ** 2 * dv_r + o["p_h"] ** 2 * dv_h), t)
        stored = {"chambers": chambers}
        for key, name in (("gas", "energy_gas"), ("valves", "energy_valve"), ("kinetic", "energy_kinetic"),
                          ("potential", "energy_potential")):
            stored[key] = float(o[name][-1] - o[name][0])
        if self.damper.mounted:
            k, c, f0 = p[model.I_MOUNT_K], p[model.I_MOUNT_C], p[model.I_MOUNT_F0]
            rate = v - v_d  # d(delta)/dt
            dissipated["mount"] = _trapezoid(c * rate * rate, t)
            delta = self.states[m, -1]
            # tension through the mount is -F_0 + k delta + c d(delta)/dt: its spring's energy
            energy = -f0 * delta + 0.5 * k * delta * delta
            stored["mount"] = float(energy[-1] - energy[0])
        return EnergyBalance(work, dissipated, stored)

    def volume_balance(self, t_start: float | None = None, t_end: float | None = None) -> dict[str, float]:
        """Fluid volume bookkeeping over a window [m^3].

        ``stored_*`` is the volume a chamber took up by compression (``C dp``, a vapour cavity
        counted as negative storage); ``net_inflow_*`` the volume its boundaries and the
        reported port, leakage and floating-piston flows brought in (with mass-conserving
        continuity each wall's swept volume counted at the chamber's ``1 + kappa p``, docs/model.md,
        "Mass-conserving continuity"). Both sides agree for each chamber, and their sum equals the gas volume
        change less the rod volume pushed in, plus ``swept_at_pressure``: minus the integral of
        ``kappa p dV`` over both chambers' walls (zero with the thesis's volume continuity).
        """
        m = self.window(t_start, t_end)
        t, o = self.t_s[m], {k: v[m] for k, v in self.outputs.items()}
        p = self.damper.packed
        kin = self.damper_inputs if self.damper.mounted else self.inputs  # the damper's own stroke
        v = kin[m, 1]
        x = kin[m, 0]
        stored = {}
        for key, i_state, comp in (("r", 0, o["c_r"]), ("h", 1, o["c_h"])):
            s = self.states[m, i_state]
            stored[key] = float(np.sum(0.5 * (comp[1:] + comp[:-1]) * np.diff(s)))
        across = o["q_port_r"] - o["q_port_c"] + o["q_leak"]  # rod side -> head side
        k = p[model.I_KAPPA]
        inflow_r = _trapezoid(p[model.I_AR] * v * (1.0 + k * o["p_r"]) - across, t)
        inflow_h = _trapezoid((p[model.I_AH] * o["v_fp"] - p[model.I_AH] * v) * (1.0 + k * o["p_h"]) + across, t)
        swept = _trapezoid(k * (o["p_r"] * p[model.I_AR] * v + o["p_h"] * p[model.I_AH] * (o["v_fp"] - v)), t)
        return {
            "stored_r": stored["r"], "net_inflow_r": inflow_r,
            "stored_h": stored["h"], "net_inflow_h": inflow_h,
            "stored_total": stored["r"] + stored["h"],
            "gas_minus_rod": float((o["v_g"][-1] - o["v_g"][0]) - p[model.I_AROD] * (x[-1] - x[0])),
            "swept_at_pressure": swept,
        }


#: grid intervals per fast-solver segment of a long run. Each segment has its own time axis
#: from 0, so its spacing stays uniform to rounding: one absolute axis of more than ~5e6 points
#: (e.g. 2500 s at 2e-4 s) drifts by more than 1e-9 relative and the fast solver refuses it.
SEGMENT_STEPS = 500_000


def run_rig(damper: Damper, stroke: Stroke, *, solver: SolverName = "fast", dt_s: float | None = None,
            command: np.ndarray | None = None, record_every: int = 1, **solver_options) -> RigResult:
    """Stroke ``damper`` from rest and record the run (any duration: a long fast run is solved
    in segments of ``SEGMENT_STEPS`` grid intervals, each continuing from the last state).

    Parameters
    ----------
    damper
        The model (parameters and fidelity).
    stroke
        ``SineStroke``, ``VelocitySeries`` or ``MeasuredStroke`` (started at rest at its first
        position unless ``y0`` is given).
    solver
        ``"fast"`` (ROS2, error-controlled by default; options ``mode="fixed"``, ``rtol``,
        ``atol_scale``, ``counts``, ``jacobian_reuse``: ``shockenv.solvers.solve_fast``) or
        ``"reference"`` (``solve_ivp``, output every ``dt_s``; options such as ``rtol`` pass through).
    dt_s
        Output spacing [s] (the fixed step with ``mode="fixed"``); default ``DEFAULT_STEP_S[fidelity]``.
    command
        Valve command ``(P_bo reb, P_bo comp [Pa], bleed area reb, comp [m^2])``; default the
        parameter set's own setting.
    record_every
        Keep every ``record_every``-th grid point in the result (a long run at a fine step
        with a coarse record; the reference solver simply outputs that often).
    """
    dt = DEFAULT_STEP_S[damper.fidelity] if dt_s is None else float(dt_s)
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt_s = {dt_s!r}: must be finite and > 0")
    if not (isinstance(record_every, (int, np.integer)) and record_every >= 1):
        raise ValueError(f"record_every = {record_every!r}: must be an integer >= 1")
    n = max(int(round(stroke.duration_s / dt)), 1)
    k = int(record_every)
    t = np.arange(0, n + 1, k) * dt
    u = damper.nominal_command() if command is None else np.asarray(command, dtype=float)
    if u.shape != (4,) or not np.all(np.isfinite(u)) or np.any(u < 0):
        raise ValueError(f"command = {command!r}: must be 4 finite values >= 0")
    if isinstance(stroke, MeasuredStroke) and solver_options.get("y0") is None:
        solver_options["y0"] = stroke.rest_state(damper)  # the record's first position, at rest
    if damper.params.thermal.enabled:
        return _run_thermal(damper, stroke, n, dt, k, u, solver, t, **solver_options)
    if solver == "fast" and (k > 1 or n > SEGMENT_STEPS):
        states = _solve_segments(damper, stroke, n, dt, k, u, **solver_options)
    else:
        states = solve(damper, t, stroke, u, solver=solver, **solver_options)
    inputs = stroke(t)
    return RigResult(damper, stroke, solver, t, inputs, states, damper.outputs(states, inputs, u), u)


#: interval [s] at which a rig run with the oil temperature as a state (``DamperParams.thermal``)
#: steps the temperature: the run is solved in segments this long, each at the temperature its start
#: had, which then moves by the heat its dissipation put in (``shockenv.damper.thermal`` says why
#: outside the solver). 0.1 s is under 1e-3 of a typical time constant C/G (~10 min).
THERMAL_SEGMENT_S = 0.1
#: the dissipation terms that heat the oil and tube (the mount's rubber heats itself, not the oil)
HEAT_TERMS = ("power_port", "power_valve", "power_leak", "power_shear", "power_friction")


def _run_thermal(damper: Damper, stroke: Stroke, n: int, dt: float, k: int, u: np.ndarray, solver: SolverName,
                 t: np.ndarray, y0: np.ndarray | None = None, **options) -> RigResult:
    """``run_rig`` with the oil temperature as a slow state: segments of ``THERMAL_SEGMENT_S`` (a
    multiple of ``k`` grid intervals), each solved with the viscosity of the temperature at its
    start, its dissipated heat (``HEAT_TERMS``) then stepping the temperature
    (``thermal.oil_temperature_step``). Outputs are each segment's own (its viscosity)."""
    from dataclasses import replace

    from .damper import thermal

    params = damper.params
    seg = max(k, int(round(THERMAL_SEGMENT_S / dt)) // k * k)
    y = np.array(damper.initial_state() if y0 is None else y0, dtype=float)
    temp = float(params.fluid.temperature_c)
    seg_damper = damper
    first = damper.outputs(y[None, :], stroke(np.array([0.0])), u)
    states_parts, temp_parts = [y[None, :]], [np.array([temp])]
    out_parts = {name: [first[name]] for name in first}
    start = 0
    while start < n:
        m = min(seg, n - start)
        t0 = start * dt
        tt = np.arange(m + 1) * dt

        def shifted(tq, t0=t0):
            return stroke(tq + t0)

        try:
            states = solve(seg_damper, tt, shifted, u, solver=solver, y0=y, **options)
        except SolverError as e:
            reason = str(e).split(" at t = ")[0]
            raise SolverError(reason, e.t + t0, e.state, damper.state_names) from None
        out = seg_damper.outputs(states, shifted(tt), u)
        heat = _trapezoid(sum(out[name] for name in HEAT_TERMS), tt)
        states_parts.append(states[k::k])
        for name in out_parts:
            out_parts[name].append(out[name][k::k])
        # the temperature along the segment under its mean dissipated power (the viscosity held)
        curve = thermal.oil_temperature_curve(temp, heat / (m * dt), tt[k::k], params.thermal)
        temp_parts.append(curve)
        y = states[-1]
        start += m
        temp = thermal.oil_temperature_step(temp, heat, m * dt, params.thermal)
        if start < n:
            if not -60.0 <= temp <= 200.0:
                raise ValueError(f"oil temperature {temp:.4g} degC at t = {start * dt:.6g} s: outside the Walther "
                                 f"law's range [-60, 200] degC (check DamperParams.thermal)")
            seg_damper = Damper(replace(params, fluid=replace(params.fluid, temperature_c=temp)), damper.fidelity)
    states = np.concatenate(states_parts)
    outputs = {name: np.concatenate(parts) for name, parts in out_parts.items()}
    return RigResult(damper, stroke, solver, t, stroke(t), states, outputs, u, np.concatenate(temp_parts))


def _solve_segments(damper: Damper, stroke: Stroke, n: int, dt: float, k: int, u: np.ndarray,
                    y0: np.ndarray | None = None, **options) -> np.ndarray:
    """The fast solver over ``n`` grid intervals of ``dt`` in segments of at most
    ``SEGMENT_STEPS`` (a multiple of ``k``), each on its own time axis from 0 with the stroke
    shifted to it; the states at every ``k``-th grid point. A failure names the run's time."""
    seg = max(k, SEGMENT_STEPS // k * k)
    y = np.array(damper.initial_state() if y0 is None else y0, dtype=float)
    parts = [y[None, :]]
    start = 0
    while start < n:
        m = min(seg, n - start)
        t0 = start * dt
        try:
            states = solve(damper, np.arange(m + 1) * dt, lambda t, t0=t0: stroke(t + t0), u, solver="fast",
                           y0=y, **options)
        except SolverError as e:
            reason = str(e).split(" at t = ")[0]
            raise SolverError(reason, e.t + t0, e.state, damper.state_names) from None
        parts.append(states[k::k])
        y = states[-1]
        start += m
    return np.concatenate(parts)


def loop_width(result: RigResult, speed_mps: float, direction: Literal["rebound", "compression"] = "rebound",
               cycle: int = -1, component: str = "force_rig") -> float:
    """Force-velocity hysteresis: the force gap between the accelerating and decelerating
    branches of one half-cycle at the stroke speed ``speed_mps`` [N].

    Only for ``SineStroke`` runs; ``cycle`` picks the cycle (default: the last, settled one).
    """
    stroke = result.stroke
    if not isinstance(stroke, SineStroke):
        raise TypeError("loop_width needs a SineStroke run")
    if not (0.0 < speed_mps < stroke.v_max):
        raise ValueError(f"speed_mps = {speed_mps!r}: must be in (0, v_max = {stroke.v_max:g})")
    n_cycles = int(math.floor(stroke.cycles + 1e-9))
    k = (n_cycles + cycle) if cycle < 0 else cycle
    if not (0 <= k < n_cycles):
        raise ValueError(f"cycle = {cycle!r}: the run has {n_cycles} full cycle(s)")
    period = 1.0 / stroke.frequency_hz
    first_is_rebound = stroke.start == "extension"
    half = 0 if (direction == "rebound") == first_is_rebound else 1
    t0 = (k + 0.5 * half) * period
    m = result.window(t0, t0 + 0.5 * period)
    v = np.abs(result.inputs[m, 1])
    f = result.column(component)[m]
    i_peak = int(np.argmax(v))
    up_v, up_f = v[: i_peak + 1], f[: i_peak + 1]
    down_v, down_f = v[i_peak:][::-1], f[i_peak:][::-1]
    return float(abs(np.interp(speed_mps, up_v, up_f) - np.interp(speed_mps, down_v, down_f)))


def zero_speed_gap(result: RigResult, cycle: int = -1, component: str = "force_rig") -> float:
    """Force-velocity hysteresis at zero speed: the force gap between the two turning points
    (full extension and full compression) of one cycle [N]. Only for ``SineStroke`` runs."""
    stroke = result.stroke
    if not isinstance(stroke, SineStroke):
        raise TypeError("zero_speed_gap needs a SineStroke run")
    n_cycles = int(math.floor(stroke.cycles + 1e-9))
    k = (n_cycles + cycle) if cycle < 0 else cycle
    if not (0 <= k < n_cycles):
        raise ValueError(f"cycle = {cycle!r}: the run has {n_cycles} full cycle(s)")
    period = 1.0 / stroke.frequency_hz
    f = result.column(component)
    i_mid = int(np.argmin(np.abs(result.t_s - (k + 0.5) * period)))
    i_end = int(np.argmin(np.abs(result.t_s - (k + 1.0) * period)))
    return float(abs(f[i_end] - f[i_mid]))


def mean_loop_width(result: RigResult, lo_fraction: float, hi_fraction: float,
                    direction: Literal["rebound", "compression"] = "rebound", cycle: int = -1,
                    component: str = "force_rig", points: int = 41) -> float:
    """Mean ``loop_width`` over stroke speeds from ``lo_fraction`` to ``hi_fraction`` of the peak [N]."""
    if not (0.0 < lo_fraction < hi_fraction < 1.0):
        raise ValueError(f"need 0 < lo_fraction < hi_fraction < 1, got {lo_fraction!r}, {hi_fraction!r}")
    v_max = result.stroke.v_max
    speeds = np.linspace(lo_fraction, hi_fraction, points) * v_max
    return float(np.mean([loop_width(result, s, direction, cycle, component) for s in speeds]))
