"""Quarter-car parameters: typed, frozen, SI units (the unit ends every field name)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .._checks import fields_in_range, fields_non_negative, fields_positive, plain_fields, require


@dataclass(frozen=True)
class BumpStopParams:
    """Progressive elastomer stops at both stroke ends: ``F = k1 d + k3 d^3`` past the clearance."""

    compression_clearance_m: float = 0.07  # free travel from ride height into bump
    rebound_clearance_m: float = 0.08  # free travel from ride height into droop
    linear_rate_npm: float = 3.0e4
    cubic_rate_npm3: float = 3.0e8

    def __post_init__(self) -> None:
        plain_fields(self)
        fields_in_range(self, 0.0, 1.0, "compression_clearance_m", "rebound_clearance_m", unit="m", low_open=True)
        fields_positive(self, "linear_rate_npm")
        fields_non_negative(self, "cubic_rate_npm3")

    @property
    def contact_strokes_m(self) -> tuple[float, float]:
        """Damper strokes ``(x_bump, x_droop)`` at which the stops are touched [m] (x + = extension)."""
        return (-self.compression_clearance_m, self.rebound_clearance_m)


@dataclass(frozen=True)
class VehicleParams:
    """One corner of a car: sprung and unsprung mass, coil spring, tyre, bump stops.

    The damper acts between the masses with a motion ratio of one, tube on the wheel and rod
    on the body, and sits at mid-stroke (x = 0) at ride height. The coil spring's preload is
    set so that the car rests at ride height with the damper's gas force included.

    Masses are those of one corner of a road vehicle (sprung 1 kg to 100 t, unsprung 0.1 kg to
    10 t); the bump-stop clearances are checked against the damper's stroke, and the wheel-hop
    mode against the physics step, by ``EnvConfig``.
    """

    name: str = "thesis_corner"
    source: str = "assumed: a light passenger-car corner matched to the thesis damper (docs/references.md)"
    sprung_mass_kg: float = 300.0
    unsprung_mass_kg: float = 45.0
    spring_rate_npm: float = 22_000.0
    tyre_stiffness_npm: float = 200_000.0
    tyre_damping_nspm: float = 100.0
    bump_stops: BumpStopParams = field(default_factory=BumpStopParams)
    gravity_mps2: float = 9.81

    def __post_init__(self) -> None:
        plain_fields(self)
        require(self, "bump_stops", isinstance(self.bump_stops, BumpStopParams), "a BumpStopParams")
        # one corner of a road vehicle, from a light car to a heavy truck
        fields_in_range(self, 1.0, 1e5, "sprung_mass_kg", unit="kg")
        fields_in_range(self, 0.1, 1e4, "unsprung_mass_kg", unit="kg")
        fields_positive(self, "spring_rate_npm", "tyre_stiffness_npm")
        fields_non_negative(self, "tyre_damping_nspm")
        fields_in_range(self, 0.0, 100.0, "gravity_mps2", unit="m/s^2")

    @property
    def body_frequency_hz(self) -> float:
        """Undamped body bounce frequency with the tyre in series [Hz]."""
        k = 1.0 / (1.0 / self.spring_rate_npm + 1.0 / self.tyre_stiffness_npm)
        return math.sqrt(k / self.sprung_mass_kg) / (2 * math.pi)

    @property
    def wheel_hop_frequency_hz(self) -> float:
        """Wheel-hop frequency, sqrt((k_s + k_t)/m_u) [Hz]."""
        return math.sqrt((self.spring_rate_npm + self.tyre_stiffness_npm) / self.unsprung_mass_kg) / (2 * math.pi)

    @property
    def static_tyre_force_n(self) -> float:
        return (self.sprung_mass_kg + self.unsprung_mass_kg) * self.gravity_mps2
