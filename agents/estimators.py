"""Estimators of the velocities semi-active laws need, from what a car measures.

Production cars carry body and wheel accelerometers and ride-height sensors (docs/references.md).
Body and wheel velocity come from integrating the body and wheel accelerations through a
first-order high-pass (a leaky integrator: no drift from sensor offset), the damper's relative
velocity from differentiating the ride height through a first-order low-pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class VelocityEstimator:
    """Body, wheel and relative velocity from body acceleration and ride height.

    ``integrator_cutoff_hz`` sets the leak of the body-velocity integrator (phase error
    ``atan(f_c/f)``: 5.7 deg at the 1 Hz body mode for 0.1 Hz); ``differentiator_cutoff_hz`` the
    low-pass on the ride-height derivative.
    """

    dt_s: float
    integrator_cutoff_hz: float = 0.1
    differentiator_cutoff_hz: float = 40.0

    def __post_init__(self) -> None:
        for name in ("dt_s", "integrator_cutoff_hz", "differentiator_cutoff_hz"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r}: must be finite and > 0")
        self._leak = math.exp(-2 * math.pi * self.integrator_cutoff_hz * self.dt_s)
        tau = 1.0 / (2 * math.pi * self.differentiator_cutoff_hz)
        self._alpha = self.dt_s / (tau + self.dt_s)
        self.reset()

    def reset(self) -> None:
        self.body_velocity = 0.0
        self.wheel_velocity = 0.0
        self.relative_velocity = 0.0
        self._height: float | None = None

    def update(self, acc_sprung_mps2: float, acc_unsprung_mps2: float, ride_height_m: float) -> None:
        self.body_velocity = self._leak * self.body_velocity + acc_sprung_mps2 * self.dt_s
        self.wheel_velocity = self._leak * self.wheel_velocity + acc_unsprung_mps2 * self.dt_s
        if self._height is not None:
            raw = (ride_height_m - self._height) / self.dt_s
            self.relative_velocity += self._alpha * (raw - self.relative_velocity)
        self._height = ride_height_m
