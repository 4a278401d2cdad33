"""The fit: the model driven by each record's measured motion, joint over records, robust and
multi-start, with uncertainty from the Jacobian.

Unknowns are the physical parameters of the spec (shared by all records, fitted in their log
or linear transform) and, per record, a force tare (nuisance). The residual of record ``k`` at
sample ``i`` is ``w_k (F_model,k(t_i) + tare_k - F_meas,k(t_i)) / sigma_k`` with ``sigma_k``
the record's estimated force noise, so the residuals are in units of the noise and records of
different noise weigh fairly. ``F_model`` is ``run_rig`` on a ``MeasuredStroke`` of the
filtered record (the damper starts at rest at the record's first position).

The objective is only piecewise smooth (fixed solver steps, valve and check-valve events), so
the least squares (``scipy.optimize.least_squares``, trust-region reflective with bounds and
a robust loss) uses forward differences with a step of ``diff_step`` in the transformed
parameters, large enough to step over event jitter; the tare columns are exact. The
simulations of one Jacobian (records x parameters) run in parallel processes. Several starts
guard against local minima; the best is kept.

Uncertainty: the covariance of the transformed parameters is ``s^2 (J^T J)^-1`` at the
solution, ``J`` the Jacobian of the plain residuals and ``s^2 = sum r^2 / (m - n)``, times
``(1 + rho) / (1 - rho)`` for residuals correlated from sample to sample (lag-1 correlation
``rho`` of the worst record: model error and noise in the measured motion are not white); the 95 %
interval is ``z +- 1.96 sd`` mapped back (asymmetric for log parameters). A parameter is
flagged unidentifiable when its interval spans more than a factor 2 (log) or more than its
value (linear), when it barely moves the force, or when it is correlated above 0.98 with
another; it is flagged when it ends on a bound; and the fitted model is flagged when it
cavitates where the data follow it less well than elsewhere.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import sys
import warnings
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from ..config import ConfigError, apply_overrides
from ..damper import Damper, DamperParams
from ..rig import MeasuredStroke, run_rig
from ..solvers import SolverError
from .preprocess import Prepared
from .spec import FitSpec

__all__ = ["FitResult", "ParameterEstimate", "RecordFit", "fit", "nrmse", "simulate"]

#: residual (in noise units) given to every sample when the model cannot be run at a point
_FAILED_RESIDUAL = 1e3
#: identifiability limits (see the module docstring)
_MAX_LOG_SD = math.log(2.0) / 1.96
_MAX_CORRELATION = 0.98


def nrmse(model: np.ndarray, data: np.ndarray) -> float:
    """Root-mean-square error normalised by the data's force range."""
    return float(np.sqrt(np.mean((model - data) ** 2)) / max(np.ptp(data), 1e-12))


def simulate(params: DamperParams, rec: Prepared, fidelity: str, dt_s: float,
             mode: str = "fixed") -> tuple[np.ndarray, np.ndarray]:
    """Model rig force [N] at the record's sample times under its measured motion, and a mask of
    the samples at which a chamber of the model holds a vapour cavity.

    ``mode="fixed"`` (fixed steps of ``dt_s``) makes the force a deterministic function of the
    parameters: the error-controlled mode's step choice would jitter it by up to its tolerance
    (1 %), far above a load cell's noise, and spoil the finite differences. A record with an oil
    temperature runs at it (``fluid.temperature_c``, the Walther law of ``FluidParams``)."""
    if rec.temperature_c is not None:
        params = apply_overrides(params, {"fluid.temperature_c": rec.temperature_c})
    result = run_rig(Damper(params, fidelity), MeasuredStroke(rec.t_s, rec.x_m, rec.name), dt_s=dt_s, mode=mode)
    force = np.interp(rec.t_s, result.t_s, result.column("force_rig"))
    cav = (result.column("cavity_r") > 0) | (result.column("cavity_h") > 0)
    return force, np.interp(rec.t_s, result.t_s, cav.astype(float)) > 0.5


def counted_samples(rec: Prepared, warmup_cycles: float) -> np.ndarray:
    """Mask of the samples a fit compares: after ``warmup_cycles`` (the model starts at rest, the
    damper on the rig mid-hysteresis) and before the last ``2 / cutoff`` seconds, where the
    low-pass of the displacement meets the motor's stop."""
    edge = 2.0 / rec.cutoff_hz
    return (rec.t_s >= warmup_cycles / rec.frequency_hz - 1e-12) & (rec.t_s <= rec.t_s[-1] - edge + 1e-12)


# --------------------------------------------------------------------------- worker processes
_WORK: dict = {}


def _init_worker(base: DamperParams, keys: tuple[str, ...], records: list[Prepared], fidelity: str,
                 dt_s: float, mode: str) -> None:
    _WORK.update(base=base, keys=keys, records=records, fidelity=fidelity, dt_s=dt_s, mode=mode)


def _make_params(base: DamperParams, keys: tuple[str, ...], values: np.ndarray) -> DamperParams:
    return apply_overrides(base, {k: float(v) for k, v in zip(keys, values)})


def _task(values: tuple[float, ...], k: int) -> tuple[np.ndarray, np.ndarray] | None:
    w = _WORK
    try:
        params = _make_params(w["base"], w["keys"], np.asarray(values))
        return simulate(params, w["records"][k], w["fidelity"], w["dt_s"], w["mode"])
    except (ConfigError, ValueError, SolverError):
        return None


# --------------------------------------------------------------------------- results
@dataclass(frozen=True)
class ParameterEstimate:
    key: str
    transform: str
    initial: float
    value: float
    sd_transformed: float  # standard deviation in the transformed parameter (log or linear)
    ci95: tuple[float, float]
    bounds: tuple[float, float]
    on_bound: bool
    identifiable: bool
    note: str = ""


@dataclass(frozen=True)
class RecordFit:
    name: str
    source: str
    samples: int
    cycles: int
    frequency_hz: float
    v_max_mps: float
    noise_n: float
    tare_n: float
    nrmse_before: float
    nrmse_after: float
    rms_before_n: float
    rms_after_n: float
    cavitation_frac: float


@dataclass
class FitResult:
    spec: FitSpec
    params: DamperParams
    initial_params: DamperParams
    estimates: list[ParameterEstimate]
    correlation: np.ndarray
    records: list[RecordFit]
    prepared: list[Prepared]
    model_before: list[np.ndarray]
    model_after: list[np.ndarray]
    starts: list[dict] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    wall_clock_s: float = 0.0


# --------------------------------------------------------------------------- the problem
class _Problem:
    """Residuals and Jacobian of the joint fit, simulations spread over a process pool."""

    def __init__(self, spec: FitSpec, base: DamperParams, records: list[Prepared], pool, progress) -> None:
        self.spec, self.base, self.records, self.pool, self.progress = spec, base, records, pool, progress
        self.keys = tuple(p.key for p in spec.parameters)
        self.log = np.array([p.transform == "log" for p in spec.parameters])
        lo = np.array([p.bounds[0] for p in spec.parameters], float)
        hi = np.array([p.bounds[1] for p in spec.parameters], float)
        self.z_lo, self.z_hi = self.to_z(lo), self.to_z(hi)
        self.n_phys = len(self.keys)
        self.n_rec = len(records)
        self.n_tare = self.n_rec if spec.tare else 0
        self.masks = []
        for rec in records:  # samples that count: after the warm-up, before the filter's end effect
            self.masks.append(counted_samples(rec, spec.warmup_cycles))
        self.scale = [spec.records[k].weight / rec.noise_n for k, rec in enumerate(records)]
        self.rows = np.cumsum([0] + [int(m.sum()) for m in self.masks])
        self._cache: tuple[bytes, list] | None = None
        self.evaluations = 0

    def to_z(self, values: np.ndarray) -> np.ndarray:
        values = np.asarray(values, float)
        return np.where(self.log, np.log(np.where(self.log, values, 1.0)), values)

    def from_z(self, z: np.ndarray) -> np.ndarray:
        return np.where(self.log, np.exp(np.where(self.log, z, 0.0)), z)

    def _run(self, zs: list[np.ndarray]) -> list[list]:
        """Model outputs per parameter point (rows) and record (columns), in parallel."""
        jobs = [(tuple(self.from_z(z)), k) for z in zs for k in range(self.n_rec)]
        if self.pool is None:
            out = [_task(v, k) for v, k in jobs]
        else:
            out = list(self.pool.map(_task, *zip(*jobs)))
        self.evaluations += len(zs)
        if self.progress is not None:
            self.progress.update(len(zs))
        return [out[i * self.n_rec:(i + 1) * self.n_rec] for i in range(len(zs))]

    def outputs(self, z: np.ndarray) -> list:
        key = np.asarray(z, float).tobytes()
        if self._cache is None or self._cache[0] != key:
            self._cache = (key, self._run([np.asarray(z, float)])[0])
        return self._cache[1]

    def _residual_from(self, sims: list, tares: np.ndarray) -> np.ndarray:
        parts = []
        for k, (rec, sim) in enumerate(zip(self.records, sims)):
            m = self.masks[k]
            if sim is None:
                parts.append(np.full(int(m.sum()), _FAILED_RESIDUAL))
            else:
                parts.append(self.scale[k] * (sim[0][m] + tares[k] - rec.force_n[m]))
        return np.concatenate(parts)

    def split(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        z = theta[:self.n_phys]
        tares = theta[self.n_phys:] if self.n_tare else np.zeros(self.n_rec)
        return z, tares

    def residual(self, theta: np.ndarray) -> np.ndarray:
        z, tares = self.split(theta)
        return self._residual_from(self.outputs(z), tares)

    def jacobian(self, theta: np.ndarray) -> np.ndarray:
        z, tares = self.split(theta)
        r0 = self._residual_from(self.outputs(z), tares)
        steps = self.spec.solver.diff_step * np.maximum(1.0, np.abs(z))
        zs = []
        for j in range(self.n_phys):
            zj = z.copy()
            h = steps[j] if z[j] + steps[j] <= self.z_hi[j] else -steps[j]  # stay inside the bounds
            zj[j] += h
            steps[j] = h
            zs.append(zj)
        sims = self._run(zs)
        jac = np.zeros((r0.size, self.n_phys + self.n_tare))
        for j in range(self.n_phys):
            jac[:, j] = (self._residual_from(sims[j], tares) - r0) / steps[j]
        for k in range(self.n_tare):
            jac[self.rows[k]:self.rows[k + 1], self.n_phys + k] = self.scale[k]
        return jac


def _initial_tares(records: list[Prepared], sims: list) -> np.ndarray:
    out = np.zeros(len(records))
    for k, (rec, sim) in enumerate(zip(records, sims)):
        if sim is not None:
            out[k] = float(np.median(rec.force_n - sim[0]))
    return out


def _progress(total: int, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc="fit", unit="eval", file=sys.stderr, dynamic_ncols=True, leave=False)


def _pool(workers: int, initargs: tuple):
    if workers <= 1:
        _init_worker(*initargs)
        return None
    methods = mp.get_all_start_methods()
    ctx = mp.get_context("fork" if "fork" in methods else "spawn")  # fork: the compiled kernels are inherited
    workers = min(workers, os.cpu_count() or 1)
    _init_worker(*initargs)
    return ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker, initargs=initargs)


def fit(spec: FitSpec, records: list[Prepared], *, progress: bool = True) -> FitResult:
    """Fit ``spec``'s parameters to the prepared ``records`` (see the module docstring)."""
    import time

    started = time.perf_counter()
    base = spec.base_params()
    keys = tuple(p.key for p in spec.parameters)
    initial_values = []
    for p in spec.parameters:
        value: object = base
        for part in p.key.split("."):
            value = getattr(value, part)
        v0 = float(value) if p.initial is None else p.initial
        initial_values.append(min(max(v0, p.bounds[0]), p.bounds[1]))
    initial_values = np.array(initial_values)
    initial_params = _make_params(base, keys, initial_values)
    # compile the kernels once in this process before the workers fork
    simulate(initial_params, records[0], spec.fidelity, spec.dt_s, spec.solver_mode)
    sv = spec.solver
    bar = _progress(sv.starts * (2 if sv.loss != "linear" else 1) * (sv.max_nfev + 1) * (len(keys) + 1), progress)
    pool = _pool(sv.workers, (base, keys, records, spec.fidelity, spec.dt_s, spec.solver_mode))
    messages: list[str] = []
    try:
        prob = _Problem(spec, base, records, pool, bar)
        z_init = prob.to_z(initial_values)
        sims_before = prob.outputs(z_init)
        if any(s is None for s in sims_before):
            bad = [records[k].name for k, s in enumerate(sims_before) if s is None]
            raise ValueError(f"the model cannot run at the initial parameters for record(s) {bad}")
        tares0 = _initial_tares(records, sims_before) if spec.tare else np.zeros(len(records))
        rng = np.random.default_rng(sv.seed)
        span = prob.z_hi - prob.z_lo
        centre = 0.5 * (prob.z_hi + prob.z_lo)
        lo = np.concatenate([prob.z_lo, np.full(prob.n_tare, -np.inf)])
        hi = np.concatenate([prob.z_hi, np.full(prob.n_tare, np.inf)])
        best, starts = None, []
        for s in range(sv.starts):
            z0 = z_init if s == 0 else centre + sv.start_spread * span * (rng.random(prob.n_phys) - 0.5)
            theta0 = np.concatenate([z0, tares0[:prob.n_tare]])
            n_before = prob.evaluations
            # plain least squares into the basin (Gauss-Newton converges fast there), then the
            # robust loss from that point, so outlying samples lose their weight at the end
            res = least_squares(prob.residual, theta0, jac=prob.jacobian, bounds=(lo, hi), method="trf",
                                loss="linear", x_scale="jac", max_nfev=sv.max_nfev, xtol=1e-6, ftol=1e-8,
                                gtol=1e-8)
            if sv.loss != "linear":
                nfev = res.nfev
                res = least_squares(prob.residual, res.x, jac=prob.jacobian, bounds=(lo, hi), method="trf",
                                    loss=sv.loss, f_scale=sv.f_scale, x_scale="jac", max_nfev=sv.max_nfev,
                                    xtol=1e-6, ftol=1e-8, gtol=1e-8)
                res.nfev += nfev
            starts.append({"start": s, "initial": prob.from_z(z0).tolist(),
                           "final": prob.from_z(res.x[:prob.n_phys]).tolist(),
                           "cost": float(res.cost), "nfev": int(res.nfev), "evaluations": prob.evaluations - n_before,
                           "status": int(res.status), "message": str(res.message)})
            if best is None or res.cost < best.cost:
                best = res
        assert best is not None
        theta = best.x
        z, tares = prob.split(theta)
        r = prob.residual(theta)
        jac = prob.jacobian(theta)
        sims_after = prob.outputs(z)
    finally:
        if pool is not None:
            pool.shutdown()
        if bar is not None:
            bar.close()
    # --- uncertainty from the Jacobian of the plain residuals
    m, n = jac.shape
    dof = max(m - n, 1)
    s2 = float(r @ r) / dof
    # residuals that are correlated in time (model error, noise in the measured motion) carry
    # fewer independent samples than they have: inflate by the AR(1) factor (1 + rho) / (1 - rho)
    # of the most correlated record (1 for white noise)
    rho = 0.0
    for k in range(prob.n_rec):
        rk = r[prob.rows[k]:prob.rows[k + 1]]
        if rk.size > 2 and np.std(rk) > 0:
            rho = max(rho, float(np.corrcoef(rk[:-1], rk[1:])[0, 1]))
    rho = min(max(rho, 0.0), 0.99)
    s2 *= (1.0 + rho) / (1.0 - rho)
    jtj = jac.T @ jac
    cov = s2 * np.linalg.pinv(jtj, rcond=1e-12)
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr_full = cov / np.outer(sd, sd)
    corr = np.nan_to_num(corr_full[:prob.n_phys, :prob.n_phys])
    # sensitivity: force change (in noise units, RMS over samples) per unit transformed step
    sens = np.sqrt(np.mean(jac[:, :prob.n_phys] ** 2, axis=0))
    values = prob.from_z(z)
    estimates = []
    for j, p in enumerate(spec.parameters):
        zj, sdj = z[j], sd[j]
        lo_ci, hi_ci = zj - 1.96 * sdj, zj + 1.96 * sdj
        if prob.log[j]:
            lo_ci, hi_ci = math.exp(lo_ci), math.exp(hi_ci)
        tol = 1e-3 * (prob.z_hi[j] - prob.z_lo[j])
        on_bound = bool(zj - prob.z_lo[j] < tol or prob.z_hi[j] - zj < tol)
        notes = []
        identifiable = True
        if sens[j] < 1e-6:
            identifiable = False
            notes.append("does not change the force")
        elif (prob.log[j] and sdj > _MAX_LOG_SD) or (not prob.log[j] and 1.96 * sdj > abs(values[j])):
            identifiable = False
            notes.append("95 % interval wider than a factor 2" if prob.log[j] else "95 % interval wider than its value")
        partners = [spec.parameters[i].key for i in range(prob.n_phys)
                    if i != j and abs(corr[j, i]) > _MAX_CORRELATION]
        if partners:
            identifiable = False
            notes.append(f"correlated > {_MAX_CORRELATION} with {', '.join(partners)}")
        if on_bound:
            notes.append("on a bound")
            messages.append(f"parameter {p.key} = {values[j]:.4g} ends on a bound {p.bounds}: widen the bounds or "
                            f"fix it")
        if not identifiable:
            messages.append(f"parameter {p.key} is not identifiable from these records ({'; '.join(notes)}): fix it "
                            f"or add records at other speeds/pressures")
        estimates.append(ParameterEstimate(p.key, p.transform, float(initial_values[j]), float(values[j]), float(sdj),
                                           (float(lo_ci), float(hi_ci)), p.bounds, on_bound, identifiable,
                                           "; ".join(notes)))
    params = _make_params(base, keys, values)
    rec_fits = []
    model_before, model_after = [], []
    for k, rec in enumerate(records):
        mk = prob.masks[k]
        fb = sims_before[k][0] + tares0[k]
        fa = sims_after[k][0] + tares[k]
        model_before.append(fb)
        model_after.append(fa)
        cav = sims_after[k][1]
        cav_frac = float(np.mean(cav[mk]))
        rec_fits.append(RecordFit(rec.name, rec.source, int(mk.sum()), rec.cycles, rec.frequency_hz, rec.v_max,
                                  rec.noise_n, float(tares[k]), nrmse(fb[mk], rec.force_n[mk]),
                                  nrmse(fa[mk], rec.force_n[mk]), float(np.sqrt(np.mean((fb - rec.force_n)[mk] ** 2))),
                                  float(np.sqrt(np.mean((fa - rec.force_n)[mk] ** 2))), cav_frac))
        if cav_frac > 0:
            err = np.abs(fa - rec.force_n)
            in_cav = float(np.sqrt(np.mean(err[mk & cav] ** 2)))
            rest = float(np.sqrt(np.mean(err[mk & ~cav] ** 2))) if np.any(mk & ~cav) else 0.0
            if in_cav > 2.0 * max(rest, rec.noise_n):
                messages.append(f"record {rec.name}: the fitted model cavitates in {100 * cav_frac:.1f} % of the "
                                f"samples and misses the data there (RMS {in_cav:.1f} N vs {rest:.1f} N elsewhere): "
                                f"the data do not cavitate; check the gas charge and the rod-side valving")
            else:
                messages.append(f"record {rec.name}: the fitted model cavitates in {100 * cav_frac:.1f} % of the "
                                f"samples (the data follow it there)")
    if s2 > 4.0:
        messages.append(f"residuals are {math.sqrt(s2):.1f} x the estimated noise: the model misses something the "
                        f"records show (intervals are scaled by it)")
    for text in messages:
        warnings.warn(text, UserWarning, stacklevel=2)
    return FitResult(spec, params, initial_params, estimates, corr, rec_fits, records, model_before, model_after,
                     starts, messages, time.perf_counter() - started)
