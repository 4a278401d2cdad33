"""Observation model: what the agent sees of each car, scaled, with sensor noise, delay and preview.

The preview rows ``road_ahead_<d>m`` hold the road height ``d`` metres ahead of the tyre minus
the height under it, over 0.05 m, with the white noise ``preview_noise_std_m`` (drawn with the
other sensors' noise at reset, one value per row and control step).

With ``sensor_speed`` (sensors mode) a row reads the car's speed (its speedometer: what turns a
preview distance into a time ahead). With ``sensor_estimates`` (sensors mode) rows after those
are velocity estimates made from what the agent sees (the delayed, noisy accelerometer and
ride-height rows): body and wheel velocity by a leaky integrator of the accelerations, the
stroke rate by a low-passed derivative of the ride height, the estimator the classic laws run
on the same sensors (``shockenv.agents.estimators.VelocityEstimator``, whose filter gains are
:func:`velocity_filter_gains`). A policy without memory cannot integrate an acceleration
itself; with these rows it reads what a production controller's observer would give it.

With ``sensor_wk`` (sensors mode) rows ``wk_state_<k>`` hold the states of the ISO 2631-1 Wk
weighting (its transition and upward-step factors, the realisation the oracle bound's comfort
cost uses) run on the body accelerometer row the agent sees, in balanced coordinates (each
state equally excited and observed, :func:`wk_filter`): the memory of the body's motion that the
comfort metric weighs. With ``sensor_previous`` (sensors mode) rows ``prev_<name>`` repeat every
row before them as it was one control step earlier (at the first step: as it is now), so a
policy without memory sees each signal's trend. Both are made from what every controller may
read, and their signal classes are those of the rows they are made from.

``ObservationModel`` owns the observation layout (``labels``: name, unit, scale), the sensor
state of ``n`` cars (the delay line ``history`` and each episode's noise draw) and turns the
stepping core's report rows into observations. Cars are addressed by an index array or a slice
(all cars), and each row is computed with the same arithmetic either way, so a car in a batch
observes exactly what it would observe alone.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import scipy.linalg as sla
from numba import njit

from .. import road as roads
from .._jit import NJIT
from ..metrics import iso2631
from . import kernel as kn
from .config import EnvConfig

# Observation scales: each quantity is divided by its scale (pressures after subtracting the
# gas charge pressure), so typical values are of order one.
PRESSURE_SCALE_PA = 1e6
VELOCITY_SCALE_MPS = 1.0
TRAVEL_SCALE_M = 0.1
BODY_ACC_SCALE_MPS2 = 10.0
WHEEL_ACC_SCALE_MPS2 = 100.0
ROAD_SCALE_M = 0.05
SPEED_SCALE_MPS = 30.0

#: the velocity estimator's corner frequencies [Hz]: integrator leak (phase error atan(f_c / f),
#: 5.7 deg at a 1 Hz body mode) and the low-pass on the ride-height derivative
INTEGRATOR_CUTOFF_HZ = 0.1
DIFFERENTIATOR_CUTOFF_HZ = 40.0
#: the estimate rows of ``sensor_estimates``, in this order
ESTIMATE_ROWS = ("est_zdot_sprung", "est_zdot_unsprung", "est_stroke_rate")
#: the Wk realisation of ``sensor_wk`` (shockenv.metrics.iso2631.wk_state_space: transition and
#: upward step; the band limits lie outside what a 200 Hz controller acts on)
WK_OBS_ORDER = 4
#: prefix of the ``sensor_previous`` rows
PREVIOUS_PREFIX = "prev_"


def wk_filter(dt_s: float, order: int = WK_OBS_ORDER) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(A, B, C, D) of the Wk weighting sampled every ``dt_s`` (zero-order hold: the accelerometer
    row is the step's mean, held over the step), in balanced coordinates: its controllability and
    observability Gramians are equal and diagonal (the Hankel singular values, largest first), so
    a unit white input excites each state as much as the output sees it. ``x <- A x + B a``
    with ``a`` the body acceleration [m/s^2]; the states are in m/s^2, the weighted acceleration
    ``a_w = C x + D a``."""
    a, b, c, d = iso2631.wk_state_space_zoh(order, dt_s)
    wc = sla.solve_discrete_lyapunov(a, b @ b.T)
    wo = sla.solve_discrete_lyapunov(a.T, c.T @ c)
    lc = sla.cholesky(wc, lower=True)
    u, s2, _ = np.linalg.svd(lc.T @ wo @ lc)
    t = lc @ u / np.sqrt(np.sqrt(s2))  # x = T z
    t_inv = np.linalg.inv(t)
    return t_inv @ a @ t, (t_inv @ b)[:, 0], (c @ t)[0], float(d[0, 0])


def velocity_filter_gains(dt_s: float, integrator_cutoff_hz: float = INTEGRATOR_CUTOFF_HZ,
                          differentiator_cutoff_hz: float = DIFFERENTIATOR_CUTOFF_HZ) -> tuple[float, float]:
    """(leak, alpha) of the velocity estimator sampled every ``dt_s``: ``v <- leak v + a dt`` is
    a first-order high-pass integrator (no drift from a sensor offset), ``r <- r + alpha (dh/dt
    - r)`` a first-order low-pass (time constant ``1 / (2 pi f_c)``) of the differentiated height."""
    leak = math.exp(-2 * math.pi * integrator_cutoff_hz * dt_s)
    tau = 1.0 / (2 * math.pi * differentiator_cutoff_hz)
    return leak, dt_s / (tau + dt_s)


def velocity_filter_step(v_body, v_wheel, v_rel, last_height, acc_sprung, acc_unsprung, height,
                         leak: float, alpha: float, dt_s: float):
    """One sample of the velocity estimator, on floats or arrays alike (SI): the new body, wheel
    and relative velocity from the last ones, the last ride height and this sample's
    accelerations and ride height (gains from :func:`velocity_filter_gains`)."""
    return (leak * v_body + acc_sprung * dt_s, leak * v_wheel + acc_unsprung * dt_s,
            v_rel + alpha * ((height - last_height) / dt_s - v_rel))


# report entry behind each state quantity of the observation
_SOURCE = {"p_rod": kn.R_PR, "p_head": kn.R_PH, "p_gas": kn.R_PG, "zdot_sprung": kn.R_VS, "zdot_unsprung": kn.R_VU,
           "stroke_rate": kn.R_V, "stroke": kn.R_X, "acc_sprung": kn.R_AS, "acc_unsprung": kn.R_AU,
           "ride_height": kn.R_X}

#: the cars a call addresses: all of them (``slice(None)``) or an index array
Cars = slice | np.ndarray


#: the signal class (shockenv.agents.base.SIGNALS) of each entry of the ``sensors`` mode
SENSOR_SIGNALS = {"acc_sprung": "accelerometers", "acc_unsprung": "accelerometers", "ride_height": "ride_height",
                  "p_rod": "pressures", "p_head": "pressures", "est_zdot_sprung": "accelerometers",
                  "est_zdot_unsprung": "accelerometers", "est_stroke_rate": "ride_height",
                  **{f"wk_state_{k}": "accelerometers" for k in range(WK_OBS_ORDER)}}


def obs_signals(config: EnvConfig) -> tuple[str, ...]:
    """The signal classes the observation carries (the signals contract of ``shockenv.agents.base``).

    ``full`` mode holds true states no car measures (absolute velocities, the gas pressure, the
    valve states): ``("oracle",)``. ``sensors`` mode holds exactly the measurable set:
    ``accelerometers`` and ``ride_height``, ``pressures`` with ``sensor_pressures``, ``preview``
    with ``preview_distances_m``."""
    if config.observation.mode == "full":
        return ("oracle",)
    out = []
    for name, _, _ in obs_labels(config):
        name = name.removeprefix(PREVIOUS_PREFIX)  # a previous row reads what its row reads
        if name == "speed":  # the speedometer: readable by every controller (agents.base.ALWAYS_READABLE)
            continue
        sig = ("preview" if name.startswith("road_ahead_") else "valve_position" if name.startswith("valve_")
               else SENSOR_SIGNALS[name])
        if sig not in out:
            out.append(sig)
    return tuple(out)


def obs_labels(config: EnvConfig) -> tuple[tuple[str, str, float], ...]:
    """(name, unit, scale) of every observation entry."""
    ob = config.observation
    if ob.mode == "full":
        rows = [("p_rod", "Pa", PRESSURE_SCALE_PA), ("p_head", "Pa", PRESSURE_SCALE_PA),
                ("p_gas", "Pa", PRESSURE_SCALE_PA), ("zdot_sprung", "m/s", VELOCITY_SCALE_MPS),
                ("zdot_unsprung", "m/s", VELOCITY_SCALE_MPS), ("stroke_rate", "m/s", VELOCITY_SCALE_MPS),
                ("stroke", "m", TRAVEL_SCALE_M), ("acc_sprung", "m/s2", BODY_ACC_SCALE_MPS2)]
        rows += [(f"valve_{lab}", "1", 1.0) for lab in config.action.labels]
    else:
        rows = [("acc_sprung", "m/s2", BODY_ACC_SCALE_MPS2), ("acc_unsprung", "m/s2", WHEEL_ACC_SCALE_MPS2),
                ("ride_height", "m", TRAVEL_SCALE_M)]
        if ob.sensor_pressures:
            rows += [("p_rod", "Pa", PRESSURE_SCALE_PA), ("p_head", "Pa", PRESSURE_SCALE_PA)]
        if ob.sensor_valves:
            rows += [(f"valve_{lab}", "1", 1.0) for lab in config.action.labels]
    rows += [(f"road_ahead_{d:g}m", "m", ROAD_SCALE_M) for d in ob.preview_distances_m]
    # rows made after the delay line: the speedometer, and the estimates from the rows above
    if ob.mode == "sensors" and ob.sensor_speed:
        rows += [("speed", "m/s", SPEED_SCALE_MPS)]
    if ob.mode == "sensors" and ob.sensor_estimates:
        rows += [(name, "m/s", VELOCITY_SCALE_MPS) for name in ESTIMATE_ROWS]
    if ob.mode == "sensors" and ob.sensor_wk:
        rows += [(f"wk_state_{k}", "m/s2", BODY_ACC_SCALE_MPS2) for k in range(WK_OBS_ORDER)]
    if ob.mode == "sensors" and ob.sensor_previous:
        rows += [(PREVIOUS_PREFIX + name, unit, scale) for name, unit, scale in rows]
    return tuple(rows)


class ObservationModel:
    """Observations of ``n`` cars under one configuration (see module docstring)."""

    def __init__(self, config: EnvConfig, n: int) -> None:
        ob = config.observation
        self.labels = obs_labels(config)
        self.size = len(self.labels)
        self.n_act = config.action.size
        self.max_steps = config.max_episode_steps
        self._valves = ob.mode == "full" or ob.sensor_valves
        self.preview_m = np.asarray(ob.preview_distances_m, dtype=float)
        self.delay = ob.delay_steps if ob.mode == "sensors" else 0
        # the measured rows go through the delay line; the speed, the estimates, the Wk states
        # and the previous rows (the derived rows, last, in this order) are set at reset and
        # made from the line's output
        sensors = ob.mode == "sensors"
        names = [name for name, _, _ in self.labels]
        self._acc_row = names.index("acc_sprung") if sensors else -1
        self.n_estimates = len(ESTIMATE_ROWS) if sensors and ob.sensor_estimates else 0
        self.n_wk = WK_OBS_ORDER if sensors and ob.sensor_wk else 0
        self._speed_row = sensors and ob.sensor_speed
        n_current = self.size // 2 if sensors and ob.sensor_previous else self.size
        self.n_previous = self.size - n_current
        self.n_measured = n_current - self.n_estimates - self.n_wk - int(self._speed_row)
        #: whether a step needs Python between the physics and the rows (the compiled step does not)
        self.needs_python = bool(self.preview_m.size or self.n_estimates or self.n_wk or self.n_previous)
        self.derived = np.zeros((n, self.size - self.n_measured))  # scaled, as the agent sees them
        self._prev_col = self.derived.shape[1] - self.n_previous  # the previous rows' first column there
        self.history = np.zeros((n, self.delay + 1, self.n_measured))  # row 0: what the agent sees now
        self.noise = np.zeros((n, self.max_steps + 1, self.n_measured))
        self._noise_std = self._noise_scale(config)
        self.has_noise = bool(np.any(self._noise_std > 0))
        self._scales = np.array([s for _, _, s in self.labels[:self.n_measured]])
        # estimator state per car: body, wheel and stroke-rate estimates [m/s], last ride height [m]
        self.estimates = np.zeros((n, 4))
        self._est_col = int(self._speed_row)  # the estimates' first column in ``derived``
        if self.n_estimates:
            self._est_rows = np.array([names.index(k) for k in ("acc_sprung", "acc_unsprung", "ride_height")])
            self._est_dt = 1.0 / config.control_rate_hz
            self._leak, self._alpha = velocity_filter_gains(self._est_dt)
        # Wk filter state per car [m/s^2] (balanced coordinates) and its column in ``derived``
        self.wk_states = np.zeros((n, self.n_wk))
        self._wk_col = self._est_col + self.n_estimates
        if self.n_wk:
            self._wk_a, self._wk_b, _, _ = wk_filter(1.0 / config.control_rate_hz)
        p0 = config.damper.gas.pressure_pa
        sourced = [name for name in names if name in _SOURCE]
        self._index = np.array([_SOURCE[name] for name in sourced], dtype=np.int64)
        self._offset = np.array([p0 if name.startswith("p_") else 0.0 for name in sourced])
        self._gain = np.array([1.0 / s for name, _, s in self.labels if name in _SOURCE])

    def _noise_scale(self, config: EnvConfig) -> np.ndarray:
        """Per observation row, the noise standard deviation in the row's unit (before scaling).

        The preview rows are noisy in either mode (the preview is a sensor even beside the full
        mode's true states); the other sensors' noise belongs to the ``sensors`` mode."""
        ob = config.observation
        std = np.zeros(self.n_measured)
        for i, (name, _, _) in enumerate(self.labels[:self.n_measured]):
            if name.startswith("road_ahead_"):
                std[i] = ob.preview_noise_std_m
            elif ob.mode != "sensors":
                continue
            elif name.startswith("acc"):
                std[i] = ob.accel_noise_std_mps2
            elif name == "ride_height":
                std[i] = ob.height_noise_std_m
            elif name.startswith("p_"):
                std[i] = ob.pressure_noise_std_pa
        return std

    def draw_noise(self, i: int, rng: np.random.Generator) -> None:
        """Car ``i``'s sensor noise for a new episode (nothing is drawn without noise)."""
        if self.has_noise:
            self.noise[i] = rng.standard_normal((self.max_steps + 1, self.n_measured)) * self._noise_std

    def _preview_rows(self, ids: np.ndarray, reports: np.ndarray, x_m: np.ndarray | None,
                      profiles: Sequence[roads.RoadProfile | None]) -> np.ndarray:
        """Per addressed car (rows), the road ahead relative to the road under the tyre, scaled
        (the road profiles are Python objects: evaluated here, before the compiled rows)."""
        out = np.empty((ids.shape[0], self.preview_m.size))
        if self.preview_m.size:
            for row, i in enumerate(ids):
                out[row] = (profiles[i].height(x_m[row] + self.preview_m) - reports[i, kn.R_ZR]) / ROAD_SCALE_M
        return out

    def measure(self, cars: Cars, reports: np.ndarray, cs: np.ndarray, x_m: np.ndarray | None,
                profiles: Sequence[roads.RoadProfile | None], steps: np.ndarray) -> np.ndarray:
        """The current observation rows of ``cars``: report entries, valve positions, preview, noise.

        ``x_m`` is each addressed car's road position (read only for the preview), ``steps`` its
        control steps so far."""
        ids = np.arange(reports.shape[0])[cars]
        obs = np.empty((ids.shape[0], 1, self.n_measured))
        _observation_rows(ids, reports, cs, steps, self._preview_rows(ids, reports, x_m, profiles), self._index,
                          self._offset, self._gain, self._valves, self.has_noise, self.noise, self._scales,
                          self.max_steps, obs, np.arange(ids.shape[0]))
        return obs[:, 0]

    def measure_push(self, ids: np.ndarray, reports: np.ndarray, cs: np.ndarray, x_m: np.ndarray | None,
                     profiles: Sequence[roads.RoadProfile | None], steps: np.ndarray) -> None:
        """``push(ids, measure(ids, ...))`` in one compiled pass for the cars ``ids`` (row k: car
        ``ids[k]`` at its step ``steps[k]``): the delay line moves on and takes the new rows."""
        if self.n_previous:  # what the agents saw before this step
            before = self._current(ids)
        _observation_rows(ids, reports, cs, steps, self._preview_rows(ids, reports, x_m, profiles), self._index,
                          self._offset, self._gain, self._valves, self.has_noise, self.noise, self._scales,
                          self.max_steps, self.history, ids)
        if self.n_estimates:
            self._estimate(ids)
        if self.n_wk:
            self._weigh(ids)
        if self.n_previous:
            self.derived[ids, self._prev_col:] = before

    def _current(self, ids: np.ndarray) -> np.ndarray:
        """The cars' current rows before the previous ones: the delay line's output, then the
        speed, estimates and Wk states."""
        return np.concatenate((self.history[ids, 0], self.derived[ids, :self._prev_col]), axis=1)

    def start(self, i: int, obs: np.ndarray, speed_mps: float) -> None:
        """Fill car ``i``'s delay line with its first measured rows (``measure``); its estimator
        starts at rest on the ride height it sees; its speed row reads the episode's speed."""
        self.history[i] = obs
        self.derived[i] = 0.0
        if self._speed_row:
            self.derived[i, 0] = speed_mps / SPEED_SCALE_MPS
        if self.n_estimates:
            self.estimates[i, :3] = 0.0
            self.estimates[i, 3] = self.history[i, 0, self._est_rows[2]] * TRAVEL_SCALE_M
        self.wk_states[i] = 0.0  # the filter starts at rest
        if self.n_previous:  # nothing was seen before: the previous rows repeat the first ones
            ids = np.array([i])
            self.derived[i, self._prev_col:] = self._current(ids)[0]

    def _estimate(self, ids: np.ndarray) -> None:
        """One step of the cars' velocity estimators on what their agents now see (see the
        module docstring), on the rows in SI."""
        seen = self.history[ids, 0][:, self._est_rows]
        e = self.estimates
        height = seen[:, 2] * TRAVEL_SCALE_M
        e[ids, 0], e[ids, 1], e[ids, 2] = velocity_filter_step(
            e[ids, 0], e[ids, 1], e[ids, 2], e[ids, 3], seen[:, 0] * BODY_ACC_SCALE_MPS2,
            seen[:, 1] * WHEEL_ACC_SCALE_MPS2, height, self._leak, self._alpha, self._est_dt)
        e[ids, 3] = height
        c = self._est_col
        self.derived[ids, c:c + 3] = e[ids, :3] / VELOCITY_SCALE_MPS

    def _weigh(self, ids: np.ndarray) -> None:
        """One step of the cars' Wk filters on the body accelerometer row their agents now see."""
        acc = self.history[ids, 0, self._acc_row] * BODY_ACC_SCALE_MPS2
        x = self.wk_states[ids] @ self._wk_a.T + acc[:, None] * self._wk_b
        self.wk_states[ids] = x
        c = self._wk_col
        self.derived[ids, c:c + self.n_wk] = x / BODY_ACC_SCALE_MPS2

    def observation(self, i: int) -> np.ndarray:
        """What car ``i``'s agent sees now, as float32."""
        row = self.history[i, 0]
        if self.derived.shape[1]:
            row = np.concatenate((row, self.derived[i]))
        return row.astype(np.float32)

    def observations(self) -> np.ndarray:
        """What every car's agent sees now (the delay line's oldest entry, then the derived rows), as float32."""
        if self.derived.shape[1]:
            return np.concatenate((self.history[:, 0], self.derived), axis=1).astype(np.float32)
        return self.history[:, 0].astype(np.float32)


@njit(**NJIT)
def _observation_rows(ids: np.ndarray, reports: np.ndarray, cs: np.ndarray, steps: np.ndarray, preview: np.ndarray,
                      index: np.ndarray, offset: np.ndarray, gain: np.ndarray, valves: bool, has_noise: bool,
                      noise: np.ndarray, scales: np.ndarray, max_steps: int, lines: np.ndarray,
                      rows: np.ndarray) -> None:
    """The observations of the cars ``ids`` (row k: car ``ids[k]`` at its step ``steps[k]``,
    ``preview[k]`` its scaled preview rows) at the end of the delay lines ``lines[rows[k]]``,
    each line first moved on by one step: the report entries offset and scaled, the valve
    positions (full mode), the preview, then each row's sensor noise over its scale."""
    m = index.shape[0]
    last = lines.shape[1] - 1
    for k in range(ids.shape[0]):
        i, line = ids[k], lines[rows[k]]
        for d in range(last):
            for j in range(line.shape[1]):
                line[d, j] = line[d + 1, j]
        row = line[last]
        for j in range(m):
            row[j] = (reports[i, index[j]] - offset[j]) * gain[j]
        c = m
        if valves:
            for j in range(cs.shape[1]):
                row[c + j] = 2.0 * cs[i, j] - 1.0
            c += cs.shape[1]
        for j in range(preview.shape[1]):
            row[c + j] = preview[k, j]
        if has_noise:
            s = min(steps[k], max_steps)
            for j in range(row.shape[0]):
                row[j] = row[j] + noise[i, s, j] / scales[j]
