"""Observation model: what the agent sees of each car, scaled, with sensor noise, delay and preview.

The preview rows ``road_ahead_<d>m`` hold the road height ``d`` metres ahead of the tyre minus
the height under it, over 0.05 m, with the white noise ``preview_noise_std_m`` (drawn with the
other sensors' noise at reset, one value per row and control step).

``ObservationModel`` owns the observation layout (``labels``: name, unit, scale), the sensor
state of ``n`` cars (the delay line ``history`` and each episode's noise draw) and turns the
stepping core's report rows into observations. Cars are addressed by an index array or a slice
(all cars), and each row is computed with the same arithmetic either way, so a car in a batch
observes exactly what it would observe alone.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from numba import njit

from .. import road as roads
from .._jit import NJIT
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

# report entry behind each state quantity of the observation
_SOURCE = {"p_rod": kn.R_PR, "p_head": kn.R_PH, "p_gas": kn.R_PG, "zdot_sprung": kn.R_VS, "zdot_unsprung": kn.R_VU,
           "stroke_rate": kn.R_V, "stroke": kn.R_X, "acc_sprung": kn.R_AS, "acc_unsprung": kn.R_AU,
           "ride_height": kn.R_X}

#: the cars a call addresses: all of them (``slice(None)``) or an index array
Cars = slice | np.ndarray


#: the signal class (shockenv.agents.base.SIGNALS) of each entry of the ``sensors`` mode
SENSOR_SIGNALS = {"acc_sprung": "accelerometers", "acc_unsprung": "accelerometers", "ride_height": "ride_height",
                  "p_rod": "pressures", "p_head": "pressures"}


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
        sig = "preview" if name.startswith("road_ahead_") else SENSOR_SIGNALS[name]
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
    rows += [(f"road_ahead_{d:g}m", "m", ROAD_SCALE_M) for d in ob.preview_distances_m]
    return tuple(rows)


class ObservationModel:
    """Observations of ``n`` cars under one configuration (see module docstring)."""

    def __init__(self, config: EnvConfig, n: int) -> None:
        ob = config.observation
        self.labels = obs_labels(config)
        self.size = len(self.labels)
        self.n_act = config.action.size
        self.max_steps = config.max_episode_steps
        self._valves = ob.mode == "full"
        self.preview_m = np.asarray(ob.preview_distances_m, dtype=float)
        self.delay = ob.delay_steps if ob.mode == "sensors" else 0
        self.history = np.zeros((n, self.delay + 1, self.size))  # row 0: what the agent sees now
        self.noise = np.zeros((n, self.max_steps + 1, self.size))
        self._noise_std = self._noise_scale(config)
        self.has_noise = bool(np.any(self._noise_std > 0))
        self._scales = np.array([s for _, _, s in self.labels])
        p0 = config.damper.gas.pressure_pa
        names = [name for name, _, _ in self.labels if name in _SOURCE]
        self._index = np.array([_SOURCE[name] for name in names], dtype=np.int64)
        self._offset = np.array([p0 if name.startswith("p_") else 0.0 for name in names])
        self._gain = np.array([1.0 / s for name, _, s in self.labels if name in _SOURCE])

    def _noise_scale(self, config: EnvConfig) -> np.ndarray:
        """Per observation row, the noise standard deviation in the row's unit (before scaling).

        The preview rows are noisy in either mode (the preview is a sensor even beside the full
        mode's true states); the other sensors' noise belongs to the ``sensors`` mode."""
        ob = config.observation
        std = np.zeros(self.size)
        for i, (name, _, _) in enumerate(self.labels):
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
            self.noise[i] = rng.standard_normal((self.max_steps + 1, self.size)) * self._noise_std

    def measure(self, cars: Cars, reports: np.ndarray, cs: np.ndarray, x_m: np.ndarray,
                profiles: Sequence[roads.RoadProfile | None], steps: np.ndarray) -> np.ndarray:
        """The current observation rows of ``cars``: report entries, valve positions, preview, noise.

        ``x_m`` is each addressed car's road position, ``steps`` its control steps so far."""
        r = reports[cars]
        obs = np.empty((r.shape[0], self.size))
        m = self._index.size
        obs[:, :m] = (r[:, self._index] - self._offset) * self._gain
        k = m
        if self._valves:
            obs[:, k:k + self.n_act] = 2.0 * cs[cars] - 1.0
            k += self.n_act
        ids = np.arange(reports.shape[0])[cars] if (self.preview_m.size or self.has_noise) else None
        if self.preview_m.size:  # road ahead relative to the road under the tyre
            for row, i in enumerate(ids):
                obs[row, k:] = (profiles[i].height(x_m[row] + self.preview_m) - r[row, kn.R_ZR]) / ROAD_SCALE_M
        if self.has_noise:
            obs += self.noise[ids, np.minimum(steps, self.max_steps)] / self._scales
        return obs

    @property
    def compiled(self) -> bool:
        """Whether ``measure_push`` covers this layout: everything but the preview rows (their
        road profiles are Python objects)."""
        return self.preview_m.size == 0

    def measure_push(self, ids: np.ndarray, reports: np.ndarray, cs: np.ndarray, steps: np.ndarray) -> None:
        """``push(cars, measure(cars, ...))`` in one compiled pass for the cars ``ids`` (row k: car
        ``ids[k]`` at its step ``steps[k]``), the same operations in the same order; layouts
        without preview only (``compiled``)."""
        _measure_push_rows(ids, reports, cs, steps, self._index, self._offset, self._gain, self._valves, self.has_noise,
                           self.noise, self._scales, self.max_steps, self.history)

    def start(self, i: int, obs: np.ndarray) -> None:
        """Fill car ``i``'s delay line with its first observation."""
        self.history[i] = obs

    def push(self, cars: Cars, obs: np.ndarray) -> None:
        """Shift the delay line of ``cars`` by one step and append ``obs``."""
        if self.delay:
            self.history[cars, :-1] = self.history[cars, 1:]
        self.history[cars, -1] = obs

    def observations(self) -> np.ndarray:
        """What every car's agent sees now (the delay line's oldest entry), as float32."""
        return self.history[:, 0].astype(np.float32)


@njit(**NJIT)
def _measure_push_rows(ids: np.ndarray, reports: np.ndarray, cs: np.ndarray, steps: np.ndarray, index: np.ndarray,
                       offset: np.ndarray, gain: np.ndarray, valves: bool, has_noise: bool, noise: np.ndarray,
                       scales: np.ndarray, max_steps: int, history: np.ndarray) -> None:
    """``ObservationModel.measure`` (without preview) and ``push`` for the cars ``ids``."""
    m = index.shape[0]
    last = history.shape[1] - 1
    for k in range(ids.shape[0]):
        i = ids[k]
        for d in range(last):  # the delay line moves on by one step
            for j in range(history.shape[2]):
                history[i, d, j] = history[i, d + 1, j]
        row = history[i, last]
        for j in range(m):
            row[j] = (reports[i, index[j]] - offset[j]) * gain[j]
        if valves:
            for j in range(cs.shape[1]):
                row[m + j] = 2.0 * cs[i, j] - 1.0
        if has_noise:
            s = min(steps[k], max_steps)
            for j in range(row.shape[0]):
                row[j] = row[j] + noise[i, s, j] / scales[j]
