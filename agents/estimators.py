"""Estimators of the velocities semi-active laws need, from what a car measures.

Production cars carry body and wheel accelerometers and ride-height sensors (docs/references.md).
Body and wheel velocity come from integrating the body and wheel accelerations through a
first-order high-pass (a leaky integrator: no drift from sensor offset), the damper's relative
velocity from differentiating the ride height through a first-order low-pass. With a road
preview (a camera or lidar scanning the road ahead), ``PreviewRoadVelocity`` gives the road
velocity the tyre is about to meet. The env's ``observation.sensor_estimates`` rows run the
same filter (``shockenv.envs.observation.velocity_filter_step``) on the agent's own rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shockenv.envs.observation import (DIFFERENTIATOR_CUTOFF_HZ, INTEGRATOR_CUTOFF_HZ, velocity_filter_gains,
                                       velocity_filter_step)


@dataclass
class VelocityEstimator:
    """Body, wheel and relative velocity from body acceleration and ride height.

    ``integrator_cutoff_hz`` sets the leak of the body-velocity integrator (phase error
    ``atan(f_c/f)``: 5.7 deg at the 1 Hz body mode for 0.1 Hz); ``differentiator_cutoff_hz`` the
    low-pass on the ride-height derivative.
    """

    dt_s: float
    integrator_cutoff_hz: float = INTEGRATOR_CUTOFF_HZ
    differentiator_cutoff_hz: float = DIFFERENTIATOR_CUTOFF_HZ

    def __post_init__(self) -> None:
        for name in ("dt_s", "integrator_cutoff_hz", "differentiator_cutoff_hz"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r}: must be finite and > 0")
        self._leak, self._alpha = velocity_filter_gains(self.dt_s, self.integrator_cutoff_hz,
                                                        self.differentiator_cutoff_hz)
        self.reset()

    def reset(self) -> None:
        self.body_velocity = 0.0
        self.wheel_velocity = 0.0
        self.relative_velocity = 0.0
        self._height: float | None = None

    def update(self, acc_sprung_mps2: float, acc_unsprung_mps2: float, ride_height_m: float) -> None:
        last = ride_height_m if self._height is None else self._height
        self.body_velocity, self.wheel_velocity, relative = velocity_filter_step(
            self.body_velocity, self.wheel_velocity, self.relative_velocity, last, acc_sprung_mps2,
            acc_unsprung_mps2, ride_height_m, self._leak, self._alpha, self.dt_s)
        if self._height is not None:  # the first sample gives no derivative
            self.relative_velocity = relative
        self._height = ride_height_m


@dataclass
class PreviewRoadVelocity:
    """The road velocity the tyre will meet ``lead_s`` from now, from a road preview.

    A preview row at distance ``d`` holds ``h(x + d) - h(x)``, the road ahead relative to the
    road under the tyre (shockenv.envs.observation); at speed ``V`` the tyre reaches ``x + d``
    after ``d / V``, so the road velocity it meets then is ``V dh/dx`` at ``d = V lead_s``. The
    slope is a finite difference of the previewed profile (the rows, plus ``h = 0`` at ``d = 0``,
    interpolated linearly) across ``V window_s`` centred there: the window averages the road
    velocity over ``window_s`` (a zero-phase smoothing, possible because the road is known
    ahead) and sets how much the preview's noise is amplified (``~ noise / (V window_s)``).
    The window is kept inside ``[0, max distance]`` and at least one row spacing wide.
    """

    distances_m: tuple[float, ...]
    lead_s: float = 0.05
    window_s: float = 0.05

    def __post_init__(self) -> None:
        d = tuple(float(x) for x in self.distances_m)
        if not d or any(not (math.isfinite(x) and x > 0) for x in d) or list(d) != sorted(set(d)):
            raise ValueError(f"distances_m = {self.distances_m!r}: must be increasing distances > 0 m")
        for name in ("lead_s", "window_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} = {v!r}: must be finite and >= 0")
        self._d = np.array((0.0, *d))
        self._min_width_m = float(np.min(np.diff(self._d)))

    def estimate(self, heights_m: np.ndarray, speed_mps: float) -> float:
        """Road velocity [m/s] ``lead_s`` ahead from the preview rows ``heights_m`` [m] at ``speed_mps``."""
        v = float(speed_mps)
        if not v > 0.0:
            return 0.0
        d_max = self._d[-1]
        # (a window narrower than the nearest segment gives that segment's slope either way)
        hi = min(max(v * (self.lead_s + 0.5 * self.window_s), self._min_width_m), d_max)
        lo = max(min(v * (self.lead_s - 0.5 * self.window_s), hi - self._min_width_m), 0.0)
        h = np.concatenate(((0.0,), np.asarray(heights_m, dtype=float)))
        z_lo, z_hi = np.interp((lo, hi), self._d, h)
        return v * float(z_hi - z_lo) / (hi - lo)
