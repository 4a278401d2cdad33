"""Oracle bound: clipped-optimal LQR on the true state of the car (signal class ``oracle``).

No production car measures what this law reads (absolute body and wheel positions and
velocities, tyre deflection, the road height under the tyre; docs/references.md): it is a
*bound*, to show how far the measurable laws are from what state feedback could do through
the same damper, never a baseline to beat.

Design (Hrovat 1997, "Survey of advanced suspension developments and related optimal control
applications", Automatica 33(10), sections 3-4):

* **Plant**: the linear quarter car of the env's vehicle (``shockenv.vehicle``: sprung and
  unsprung mass, coil spring, tyre stiffness and damping; bump stops and lift-off left out),
  state ``[z_s, zdot_s, z_u, zdot_u, z_r]`` (positions from static equilibrium), input ``u``
  the damper force on the body (+ up) beyond its static value.
* **Road**: ISO 8608 roads have waviness w = 2, so the road *velocity* is white at any speed
  (docs/references.md); the road height is integrated white noise, ``zdot_r = -w0 z_r + xi``,
  with the tiny pole ``w0 = 2 pi V n_min`` at the ISO band's lower edge (the integrator alone
  would leave an unstabilisable mode, and the band has no power below n_min anyway).
* **Comfort weight**: the body acceleration drives a state-space realisation of the ISO 2631-1
  Wk weighting (the analog factors of ``shockenv.metrics.iso2631``: ISO 2631-1 Annex A, ISO
  8041), so the cost penalises the Wk-weighted acceleration a_w itself (frequency-shaped LQR,
  Gupta 1980, "Frequency-shaped cost functionals", J. Guidance Control 3(6)). ``wk_order``
  chooses 8 (all four factors), 6 (without the 100 Hz band limit, above the control rate's
  Nyquist frequency) or 4 (only the transition and upward step: no band limits).
* **Cost**: ``J = E[a_w^2 + q_tyre (dF_t / F_static)^2 + q_travel x^2 + r u^2]``, solved with
  ``scipy.linalg.solve_continuous_are`` (the cross term from the Wk feed-through is kept).
* **Clipping** (Tseng and Hedrick 1994, "Semi-active control laws - optimal and sub-optimal",
  Vehicle System Dynamics 23): the force ``u = -K x`` goes through the damper's own inverse
  map (``agents.inverse.ForceMap``): the softest valve when ``u`` would have to push along
  the stroke rate, the firmness whose steady force is nearest ``|u|`` otherwise; the valve
  actuator is the env's (10 ms lag and rate limit by default).

``OracleIdealValve`` is the same law with an instant valve; it needs an env built with
:data:`IDEAL_VALVE_OVERRIDES` (the env's smallest time constant and largest rate limit, so
the valve reaches its command within the first physics substep) and refuses any other env,
so a row labelled "ideal valve" can never silently run the 10 ms actuator. Its weights are
tuned by the same procedure under the same tyre-load cap (scripts/tune_baselines.py), so the
two rows sit at the same tyre load and their comfort differs by what the actuator costs.

``OraclePreview`` adds the true road ahead (the bound of the road-preview task): the same cost,
designed in discrete time at the control period, with the optimal feed-forward of the road
velocity over the preview sensor's reach (``preview_design``); it is tuned under the preview
law's tyre load.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import scipy.linalg as sla

from shockenv.envs import kernel as kn
from shockenv.metrics import iso2631
from shockenv.metrics.iso2631 import WK_FACTORS, WkOrder, wk_state_space  # noqa: F401 (re-exported)
from shockenv.vehicle.params import VehicleParams

from .inverse import firmness_action, force_map

#: ISO 8608 lower band edge used for the road pole (RoadConfig's default, cycles/m)
ROAD_N_MIN_CYCLES_PER_M = 0.011
#: env overrides of an ideal valve: the smallest time constant and largest rate limit
#: ActionConfig accepts (exp(-h/tau) = 0 and rate * h >> 1 at any physics step >= 1e-5 s)
IDEAL_VALVE_OVERRIDES: tuple[str, ...] = ("action.time_constant_firming_s=1e-9",
                                          "action.time_constant_softening_s=1e-9",
                                          "action.rate_limit_per_s=1e6")
IDEAL_TIME_CONSTANT_S = 1e-6  # what the ideal row accepts as instant (< 1 % of a 1e-4 s substep)
IDEAL_RATE_LIMIT_PER_S = 1e5  # 10 full strokes of the valve per 1e-4 s substep


# --------------------------------------------------------------------------- linear model
def wk_state_space_response(order: int, f_hz: np.ndarray) -> np.ndarray:
    """Complex response of :func:`wk_state_space` (for checks against ``iso2631.wk_analog``)."""
    a, b, c, d = wk_state_space(order)
    out = np.empty(np.size(f_hz), dtype=complex)
    for i, f in enumerate(np.atleast_1d(f_hz)):
        s = 2j * math.pi * f
        out[i] = (c @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b) + d)[0, 0]
    return out


@dataclass(frozen=True)
class LinearCar:
    """The augmented linear model: ``x' = A x + B u + G xi``, cost outputs ``z = Cz x + Dz u``.

    States ``[z_s, zdot_s, z_u, zdot_u, z_r, x_wk...]``; ``xi`` the road-velocity white noise
    [m/s per sqrt(Hz)]; ``z = [a_w, sqrt(q_tyre) dF_t/F_static, sqrt(q_travel) x]``."""

    a: np.ndarray
    b: np.ndarray
    g: np.ndarray
    cz: np.ndarray
    dz: np.ndarray
    c_acc: np.ndarray  # body acceleration a_s = c_acc x + d_acc u
    d_acc: float
    n_car: int = 5


def linear_car(vehicle: VehicleParams, speed_mps: float, *, wk_order: int = 8, q_tyre: float = 0.0,
               q_travel: float = 0.0, road_n_min_cycles_per_m: float = ROAD_N_MIN_CYCLES_PER_M) -> LinearCar:
    """The linear quarter car of ``vehicle`` at ``speed_mps``, with the Wk filter and cost outputs."""
    ms, mu = vehicle.sprung_mass_kg, vehicle.unsprung_mass_kg
    ks, kt, ct = vehicle.spring_rate_npm, vehicle.tyre_stiffness_npm, vehicle.tyre_damping_nspm
    f0 = vehicle.static_tyre_force_n
    w0 = 2.0 * math.pi * speed_mps * road_n_min_cycles_per_m
    a = np.array([[0.0, 1.0, 0.0, 0.0, 0.0],
                  [-ks / ms, 0.0, ks / ms, 0.0, 0.0],
                  [0.0, 0.0, 0.0, 1.0, 0.0],
                  [ks / mu, 0.0, -(ks + kt) / mu, -ct / mu, (kt - ct * w0) / mu],
                  [0.0, 0.0, 0.0, 0.0, -w0]])
    b = np.array([[0.0], [1.0 / ms], [0.0], [-1.0 / mu], [0.0]])
    g = np.array([[0.0], [0.0], [0.0], [ct / mu], [1.0]])
    c_acc = np.array([[-ks / ms, 0.0, ks / ms, 0.0, 0.0]])
    d_acc = 1.0 / ms
    aw, bw, cw, dw = wk_state_space(wk_order)
    nw = aw.shape[0]
    a_full = np.block([[a, np.zeros((5, nw))], [bw @ c_acc, aw]])
    b_full = np.vstack([b, bw * d_acc])
    g_full = np.vstack([g, np.zeros((nw, 1))])
    # tyre load change without the white-noise part c_t xi (it is not a function of the state)
    tyre = np.array([0.0, 0.0, -kt, -ct, kt - ct * w0]) / f0
    travel = np.array([1.0, 0.0, -1.0, 0.0, 0.0])
    cz = np.vstack([np.hstack([dw @ c_acc, cw]),
                    np.hstack([math.sqrt(q_tyre) * tyre, np.zeros(nw)]),
                    np.hstack([math.sqrt(q_travel) * travel, np.zeros(nw)])])
    dz = np.array([[float(dw[0, 0]) * d_acc], [0.0], [0.0]])
    return LinearCar(a_full, b_full, g_full, cz, dz, c_acc, d_acc)


def lqr_gain(car: LinearCar, r: float) -> tuple[np.ndarray, np.ndarray]:
    """(K, P): the optimal ``u = -K x`` and the Riccati solution of ``J = E[z'z + r u^2]``."""
    if not (math.isfinite(r) and r > 0):
        raise ValueError(f"r = {r!r}: must be finite and > 0 (the force weight keeps the problem regular)")
    q = car.cz.T @ car.cz
    n = car.cz.T @ car.dz
    rr = car.dz.T @ car.dz + r
    p = sla.solve_continuous_are(car.a, car.b, q, rr, s=n)
    k = np.linalg.solve(rr, car.b.T @ p + n.T)
    return k, p


def stationary_cost(car: LinearCar, k: np.ndarray, r: float, noise_intensity: float = 1.0) -> float:
    """``E[z'z + r u^2]`` of the linear loop ``u = -K x`` under road-velocity white noise of
    intensity ``noise_intensity`` [(m/s)^2 s]: ``trace(Cz_cl X Cz_cl')`` with the Lyapunov
    covariance ``X`` (inf if the loop is unstable)."""
    acl = car.a - car.b @ k
    if np.max(np.linalg.eigvals(acl).real) >= 0.0:
        return math.inf
    x = sla.solve_continuous_lyapunov(acl, -noise_intensity * car.g @ car.g.T)
    czcl = car.cz - car.dz @ k
    return float(np.trace(czcl @ x @ czcl.T) + r * (k @ x @ k.T).item())


# --------------------------------------------------------------------------- controller
@dataclass
class Oracle:
    """Clipped-optimal LQR on the true state (see module docstring).

    Weights (cost in (m/s^2)^2): ``q_tyre_m2ps4`` on (dF_t/F_static)^2, ``q_travel_ps4`` on the
    stroke^2 [m^2], ``r_force_pkg2`` on the force^2 [N^2]; ``wk_order`` the Wk realisation."""

    name: str = "oracle"
    q_tyre_m2ps4: float = 10.0
    q_travel_ps4: float = 0.0
    r_force_pkg2: float = 1e-7
    wk_order: int = 8
    #: predict the state this far ahead with the linear closed loop before computing the force,
    #: to make up for the valve's lag (0: none; the ideal-valve row never predicts)
    lag_compensation_s: float = 0.0
    min_firmness: float = 0.0
    max_firmness: float = 1.0
    #: the signal class (issue 12's signals contract): true states no car measures
    signals: ClassVar[tuple[str, ...]] = ("oracle",)
    #: a bound, shown beside the controllers, never a baseline to beat
    is_bound: ClassVar[bool] = True
    ideal_valve: ClassVar[bool] = False

    def __post_init__(self) -> None:
        for name in ("q_tyre_m2ps4", "q_travel_ps4"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{type(self).__name__}.{name} = {v!r}: must be finite and >= 0")
        if not (math.isfinite(self.r_force_pkg2) and self.r_force_pkg2 > 0):
            raise ValueError(f"{type(self).__name__}.r_force_pkg2 = {self.r_force_pkg2!r}: must be finite and > 0")
        if not (math.isfinite(self.lag_compensation_s) and 0.0 <= self.lag_compensation_s <= 0.1):
            raise ValueError(f"{type(self).__name__}.lag_compensation_s = {self.lag_compensation_s!r}: must be in "
                             f"[0, 0.1] s")
        if self.wk_order not in WK_FACTORS:
            raise ValueError(f"{type(self).__name__}.wk_order = {self.wk_order!r}: must be one of {sorted(WK_FACTORS)}")
        if not 0.0 <= self.min_firmness <= self.max_firmness <= 1.0:
            raise ValueError(f"{type(self).__name__}: need 0 <= min_firmness <= max_firmness <= 1, got "
                             f"{self.min_firmness!r}, {self.max_firmness!r}")

    def check_env(self, env: Any) -> None:
        """The oracle reads the env's true state: it needs the MonoShockEnv itself (its ``core``)."""
        if not hasattr(env, "core"):
            raise TypeError(f"{self.name}: needs the unwrapped MonoShockEnv (reads its true state), "
                            f"got {type(env).__name__}")

    def design(self, vehicle: VehicleParams, speed_mps: float) -> tuple[LinearCar, np.ndarray]:
        car = linear_car(vehicle, speed_mps, wk_order=self.wk_order, q_tyre=self.q_tyre_m2ps4,
                         q_travel=self.q_travel_ps4)
        k, _ = lqr_gain(car, self.r_force_pkg2)
        return car, k

    def reset(self, env: Any, dt_s: float) -> None:
        self.check_env(env)
        self._core = env.core
        self._size = env.action_space.shape[0]
        self._map = force_map(env.config.damper, env.config)
        # the road pole depends on the speed (set by the scenario at reset, before this call)
        car = self._plan(env.config.vehicle, max(float(self._core.speeds[0]), 0.1), dt_s)
        nw = car.a.shape[0] - car.n_car
        # the Wk filter runs on the measured (step-mean) body acceleration: exact zero-order hold
        ad, bd, *_ = iso2631.wk_state_space_zoh(self.wk_order, dt_s)  # in the coordinates of the LQR design
        self._wk_ad, self._wk_bd = ad, bd[:, 0]
        self._xw = np.zeros(nw)
        self._x = np.zeros(car.n_car + nw)
        self.last_force_n = 0.0

    def _plan(self, vehicle: VehicleParams, speed_mps: float, dt_s: float) -> LinearCar:
        """The episode's gains (``self.gain``) at the car's speed; returns the linear car."""
        car, k = self.design(vehicle, speed_mps)
        self.gain = k[0]
        lead = 0.0 if self.ideal_valve else self.lag_compensation_s
        if lead > 0.0:  # u(t + lead) = -K e^{(A - BK) lead} x(t) on the linear loop
            self.gain = self.gain @ sla.expm((car.a - car.b @ k) * lead)
        return car

    def _force(self, x: np.ndarray) -> float:
        """The force on the body [N] the law asks for in the augmented state ``x``."""
        return -float(self.gain @ x)

    def true_state(self) -> np.ndarray:
        """``[z_s, zdot_s, z_u, zdot_u, z_r]`` of the car now (the env's report row)."""
        r = self._core.reports[0]
        return np.array([r[kn.R_ZS], r[kn.R_VS], r[kn.R_ZU], r[kn.R_VU], r[kn.R_ZR]])

    def act(self, obs, info) -> np.ndarray:
        car = self.true_state()
        # the Wk states after the last step, driven by its mean body acceleration
        self._xw = self._wk_ad @ self._xw + self._wk_bd * float(info["acc_sprung_mps2"])
        self._x[:5], self._x[5:] = car, self._xw
        u = self._force(self._x)
        self.last_force_n = u
        return self.force_action(u, car[1] - car[3])

    def force_action(self, force_on_body_n: float, v_rel_mps: float) -> np.ndarray:
        """Clipping through the damper: the softest valve if ``u`` cannot be dissipative, else the
        firmness giving the steady force nearest ``|u|`` (ForceMap), within the firmness limits."""
        if force_on_body_n * v_rel_mps >= 0.0:
            return firmness_action(self.min_firmness, self._size)
        s = self._map.firmness_for(v_rel_mps, abs(force_on_body_n))
        return firmness_action(min(max(s, self.min_firmness), self.max_firmness), self._size)


@dataclass
class OracleIdealValve(Oracle):
    """:class:`Oracle` with an instant valve: the env must be built with IDEAL_VALVE_OVERRIDES."""

    name: str = "oracle_ideal_valve"
    ideal_valve: ClassVar[bool] = True
    #: env overrides this row needs (``MonoShockEnv(overrides=...)``); a runner builds its env with them
    env_overrides: ClassVar[tuple[str, ...]] = IDEAL_VALVE_OVERRIDES

    def check_env(self, env: Any) -> None:
        super().check_env(env)
        a = env.config.action
        if (max(a.time_constant_firming_s, a.time_constant_softening_s) > IDEAL_TIME_CONSTANT_S
                or a.rate_limit_per_s < IDEAL_RATE_LIMIT_PER_S):
            raise ValueError(
                f"{self.name}: the env's valve is not ideal (time constants {a.time_constant_firming_s:g} / "
                f"{a.time_constant_softening_s:g} s, rate limit {a.rate_limit_per_s:g} /s); build the env with "
                f"MonoShockEnv(overrides={list(IDEAL_VALVE_OVERRIDES)!r}) for this row")


# --------------------------------------------------------------------------- preview bound
@dataclass(frozen=True)
class PreviewDesign:
    """The discrete-time design of :class:`OraclePreview` at the control period ``dt_s``.

    ``x_{k+1} = ad x_k + bd u_k + gd w_k`` (zero-order hold of the force ``u`` and of the road
    velocity ``w_k``, the mean over step ``k``); the optimal law ``u_k = -k x_k - sum_j
    k_ff[j] w_{k+j}`` over ``j = 0 .. len(k_ff) - 1``."""

    car: LinearCar
    ad: np.ndarray
    bd: np.ndarray
    gd: np.ndarray
    k: np.ndarray       # (n,) state feedback
    k_ff: np.ndarray    # (n_preview,) feed-forward of the road velocity j steps ahead


def discrete_cost(car: LinearCar, r: float, dt_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(Q, N, R)`` of the cost ``integral z'z + r u^2 dt`` over one hold period, exactly
    (Van Loan 1978, "Computing integrals involving the matrix exponential", IEEE TAC 23(3)):
    the state between samples follows the continuous model under the held force."""
    n, m = car.a.shape[0], car.b.shape[1]
    f = np.zeros((n + m, n + m))
    f[:n, :n], f[:n, n:] = car.a, car.b
    czu = np.hstack([car.cz, car.dz])
    mw = czu.T @ czu
    mw[n:, n:] += r
    blk = np.block([[-f.T, mw], [np.zeros_like(f), f]]) * dt_s
    e = sla.expm(blk)
    phi = e[n + m:, n + m:]
    qd = phi.T @ e[:n + m, n + m:]
    qd = 0.5 * (qd + qd.T)
    return qd[:n, :n], qd[:n, n:], qd[n:, n:]


def preview_design(car: LinearCar, r: float, dt_s: float, n_preview: int) -> PreviewDesign:
    """Discrete LQR with the road velocity known ``n_preview`` steps ahead (Tomizuka 1975,
    "Optimal continuous finite preview problem", IEEE TAC 20(3), in its discrete form): with
    ``P`` the Riccati solution, ``S = R + B'PB`` and ``A_c = A - BK``, the value function's
    linear term gives ``u_k = -K x_k - S^-1 B' sum_j (A_c')^j P G w_{k+j}``."""
    if not (math.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f"dt_s = {dt_s!r}: must be finite and > 0")
    if n_preview < 0:
        raise ValueError(f"n_preview = {n_preview!r}: must be >= 0")
    n = car.a.shape[0]
    f = np.zeros((n + 2, n + 2))
    f[:n, :n], f[:n, n:n + 1], f[:n, n + 1:] = car.a, car.b, car.g
    e = sla.expm(f * dt_s)
    ad, bd, gd = e[:n, :n], e[:n, n:n + 1], e[:n, n + 1:]
    q, nn, rr = discrete_cost(car, r, dt_s)
    p = sla.solve_discrete_are(ad, bd, q, rr, s=nn)
    s = rr + bd.T @ p @ bd
    k = np.linalg.solve(s, bd.T @ p @ ad + nn.T)
    acl_t = (ad - bd @ k).T
    k_ff = np.empty(n_preview)
    v = p @ gd  # (A_c')^j P G
    for j in range(n_preview):
        k_ff[j] = np.linalg.solve(s, bd.T @ v).item()
        v = acl_t @ v
    return PreviewDesign(car, ad, bd, gd, k[0], k_ff)


@dataclass
class OraclePreview(Oracle):
    """:class:`Oracle` that also knows the road ahead: a bound for the road-preview task.

    It reads the true road profile (no sensor noise) up to ``preview_distance_m`` ahead of the
    tyre, the reach of the env's preview sensor (``shockenv.PREVIEW_OBSERVATION``, 5 m), and adds
    the optimal feed-forward of the road velocity over that horizon (:func:`preview_design`).
    The design is discrete at the control period: the state feedback is the discrete LQR of the
    same cost (close to :class:`Oracle`'s continuous one at 200 Hz). The lag compensation
    predicts the linear closed loop, road ahead included, that far. Past the end of the
    episode's road the preview reads a level road."""

    name: str = "oracle_preview"
    preview_distance_m: float = 5.0

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (math.isfinite(self.preview_distance_m) and 0.0 <= self.preview_distance_m <= 100.0):
            raise ValueError(f"{type(self).__name__}.preview_distance_m = {self.preview_distance_m!r}: must be in "
                             f"[0, 100] m")

    def _plan(self, vehicle: VehicleParams, speed_mps: float, dt_s: float) -> LinearCar:
        car = linear_car(vehicle, speed_mps, wk_order=self.wk_order, q_tyre=self.q_tyre_m2ps4,
                         q_travel=self.q_travel_ps4)
        self._lead = int(round(self.lag_compensation_s / dt_s))
        n_preview = int(self.preview_distance_m / (speed_mps * dt_s))
        self.plan = preview_design(car, self.r_force_pkg2, dt_s, n_preview + self._lead)
        self._n_sub = self._core.n_sub
        self._dt = dt_s
        return car

    def road_velocities(self) -> np.ndarray:
        """The true road's mean velocity over each of the next control steps [m/s]."""
        road, k0 = self._core.roads[0], int(self._core.ks[0])
        idx = np.minimum(k0 + self._n_sub * np.arange(self.plan.k_ff.size + 1), road.shape[0] - 1)
        return np.diff(road[idx, 0]) / self._dt

    def _force(self, x: np.ndarray) -> float:
        w = self.road_velocities()
        pl = self.plan
        n_ff = pl.k_ff.size - self._lead
        for i in range(self._lead):  # the linear loop ahead, over the valve's lag
            u_i = -float(pl.k @ x) - float(pl.k_ff[:n_ff] @ w[i:i + n_ff])
            x = pl.ad @ x + pl.bd[:, 0] * u_i + pl.gd[:, 0] * w[i]
        return -float(pl.k @ x) - float(pl.k_ff[:n_ff] @ w[self._lead:self._lead + n_ff])


def ideal_valve_overrides() -> list[str]:
    """The env overrides of the ideal-valve row (see :data:`IDEAL_VALVE_OVERRIDES`)."""
    return list(IDEAL_VALVE_OVERRIDES)


__all__ = ["IDEAL_VALVE_OVERRIDES", "LinearCar", "Oracle", "OracleIdealValve", "OraclePreview", "PreviewDesign",
           "discrete_cost", "ideal_valve_overrides", "linear_car", "lqr_gain", "preview_design", "stationary_cost",
           "wk_state_space"]
