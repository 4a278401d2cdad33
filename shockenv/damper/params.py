"""Parameters of the monotube damper model: typed, frozen, SI units.

Every field name ends with its unit (``_m``, ``_pa``, ``_m2`` ...) or is
dimensionless by nature (counts, ratios). The default values are the
``thesis_monotube`` set (see ``configs/damper/thesis_monotube.yaml`` for the
provenance of each value). Validation happens at construction: a non-physical
value raises ``ValueError`` naming the field and the value, and so does geometry
that cannot be built (checked across the parts by ``DamperParams``: a port wider
than the piston's annulus, ports or a valve disk larger than the piston, a disk
smaller than the rod, a piston gap wider than a tenth of the bore, a bleed slot's
hydraulic diameter above that of a circle of its area). NumPy scalars are
accepted and stored as Python scalars.

Sign conventions used throughout shockenv.damper
------------------------------------------------
* ``x``: piston (rod) displacement relative to the tube, positive = extension.
* ``v = dx/dt``, positive = extension (rebound).
* Pressures are absolute [Pa].
* Rig force (thesis Eq. 2.173): positive = tension.
* Force on the sprung mass: positive upward, ``F_d = -F_rig``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .._checks import fields_non_negative as _non_negative
from .._checks import fields_positive as _positive
from .._checks import plain_fields as _plain
from .._checks import require as _check
from typing import Literal


@dataclass(frozen=True)
class TubeParams:
    """Pressure tube and rod (thesis Table 3.2, App. A)."""

    inner_diameter_m: float = 0.036
    outer_diameter_m: float = 0.040
    youngs_modulus_pa: float = 206e9
    poisson_ratio: float = 0.3
    rod_diameter_m: float = 0.0115

    def __post_init__(self) -> None:
        _plain(self)
        _positive(self, "inner_diameter_m", "outer_diameter_m", "youngs_modulus_pa", "rod_diameter_m")
        _check(self, "outer_diameter_m", self.outer_diameter_m > self.inner_diameter_m,
               "greater than inner_diameter_m")
        _check(self, "rod_diameter_m", self.rod_diameter_m < self.inner_diameter_m,
               "smaller than inner_diameter_m")
        _check(self, "poisson_ratio", 0.0 <= self.poisson_ratio < 0.5, "in [0, 0.5)")


@dataclass(frozen=True)
class FluidParams:
    """Damper oil, its entrained air and vapour pressure (Sects. 2.4, 2.9)."""

    density_kgpm3: float = 870.0
    bulk_modulus_pa: float = 1.52e9
    viscosity_pas: float = 0.013
    vapour_pressure_pa: float = 0.0
    entrained_air_fraction: float = 0.0  # volume fraction of air bubbles at atmospheric pressure
    air_polytropic_index: float = 1.4
    # Continuity of the chambers: "mass" conserves the oil exactly (docs/model.md,
    # "Mass-conserving continuity"); "volume" is the thesis's Eqs. 2.54-2.55 as printed, which
    # lose W / beta of oil per cycle of dissipated work W (the floating piston creeps by ~0.1 %
    # of the gas volume per cycle at 0.5 m/s, 5 Hz)
    continuity: Literal["mass", "volume"] = "mass"
    # Oil temperature: None (the thesis set) uses viscosity_pas as given; a temperature sets the
    # viscosity by the Walther equation (ASTM D341) through the oil's two data-sheet points.
    temperature_c: float | None = None
    kinematic_viscosity_40c_cst: float = 15.0  # data-sheet viscosity at 40 degC [mm^2/s]
    kinematic_viscosity_100c_cst: float = 5.5  # data-sheet viscosity at 100 degC [mm^2/s]

    def __post_init__(self) -> None:
        _plain(self)
        _positive(self, "density_kgpm3", "bulk_modulus_pa", "viscosity_pas")
        _check(self, "continuity", self.continuity in ("mass", "volume"), "'mass' or 'volume'")
        _non_negative(self, "vapour_pressure_pa")
        _check(self, "entrained_air_fraction", 0.0 <= self.entrained_air_fraction < 0.5, "in [0, 0.5)")
        _check(self, "air_polytropic_index", 1.0 <= self.air_polytropic_index <= 1.67, "in [1, 1.67]")
        _positive(self, "kinematic_viscosity_100c_cst")
        _check(self, "kinematic_viscosity_40c_cst",
               self.kinematic_viscosity_40c_cst > self.kinematic_viscosity_100c_cst,
               "greater than kinematic_viscosity_100c_cst (oil thins as it warms)")
        if self.temperature_c is not None:
            _check(self, "temperature_c", -60.0 <= self.temperature_c <= 200.0, "None or in [-60, 200] degC")

    @property
    def dynamic_viscosity_pas(self) -> float:
        """Dynamic viscosity the model uses [Pa s]: ``viscosity_pas``, or with ``temperature_c`` set
        the Walther (ASTM D341) viscosity at that temperature times the density."""
        if self.temperature_c is None:
            return self.viscosity_pas
        from .elements import walther_viscosity_cst

        nu = walther_viscosity_cst(self.temperature_c, self.kinematic_viscosity_40c_cst,
                                   self.kinematic_viscosity_100c_cst)
        return nu * 1e-6 * self.density_kgpm3


@dataclass(frozen=True)
class ChamberParams:
    """Fluid volumes on both sides of the piston at mid-stroke (x = 0), App. B."""

    rod_side_volume_m3: float = 3.24e-4
    head_side_volume_m3: float = 3.88e-4

    def __post_init__(self) -> None:
        _plain(self)
        _positive(self, "rod_side_volume_m3", "head_side_volume_m3")


@dataclass(frozen=True)
class PistonParams:
    """Main piston: its length and radial gap set leakage (2.37) and shear (2.43-2.48)."""

    length_m: float = 0.012
    radial_gap_m: float = 20e-6

    def __post_init__(self) -> None:
        _plain(self)
        _positive(self, "length_m")
        _non_negative(self, "radial_gap_m")


@dataclass(frozen=True)
class PortParams:
    """Port restrictions of one flow direction with their check valve (Sect. 2.5)."""

    count: int = 4
    diameter_m: float = 0.004
    length_to_diameter: float = 1.45
    check_valve_preload_pa: float = 0.05e6
    inlet: Literal["sharp", "rounded"] = "sharp"  # Eq. 2.79 (sharp) or 2.78 (rounded)

    def __post_init__(self) -> None:
        _plain(self)
        _check(self, "count", isinstance(self.count, int) and not isinstance(self.count, bool) and self.count >= 1,
               "an integer >= 1")
        _positive(self, "diameter_m", "length_to_diameter")
        _non_negative(self, "check_valve_preload_pa")
        _check(self, "inlet", self.inlet in ("sharp", "rounded"), "'sharp' or 'rounded'")


@dataclass(frozen=True)
class ValveParams:
    """Bleed slots and disk blow-off valve of one flow direction (Sect. 2.6)."""

    bleed_slot_count: int = 8
    bleed_slot_area_m2: float = 7.22e-7
    bleed_hydraulic_diameter_m: float = 0.535e-3
    bleed_shape: Literal["slit", "round"] = "slit"
    blow_off_pressure_pa: float = 0.2e6  # P_bo of Eq. 2.134 (Table 3.2's "preload")
    effective_area_m2: float = 3.23e-4  # A_d
    disk_radius_m: float = 0.0101  # a, sets the blow-off gap circumference (2.105)
    compliance_open_mpn: float = 9.83e-8  # C_bo = 1/(1/C_oo + 1/C_cs), App. B
    compliance_closed_mpn: float = 1.94e-8  # C_bc, Eq. 2.136 / App. B
    edge_to_load_compliance_ratio: float = 3.0  # C_ao / C_oo, Eq. 2.122 (corrected)
    discharge_coefficient: float = 0.611  # ultimate (turbulent) Cd, Eq. 2.91
    laminar_coefficient_round: float = 0.2  # delta, Eq. 2.93
    laminar_coefficient_slit: float = 0.157  # delta, Eq. 2.93

    def __post_init__(self) -> None:
        _plain(self)
        _check(self, "bleed_slot_count", isinstance(self.bleed_slot_count, int)
               and not isinstance(self.bleed_slot_count, bool) and self.bleed_slot_count >= 0, "an integer >= 0")
        _non_negative(self, "bleed_slot_area_m2", "blow_off_pressure_pa")
        _positive(self, "bleed_hydraulic_diameter_m", "effective_area_m2", "disk_radius_m",
                  "compliance_open_mpn", "compliance_closed_mpn", "edge_to_load_compliance_ratio",
                  "laminar_coefficient_round", "laminar_coefficient_slit")
        _check(self, "discharge_coefficient", 0.0 < self.discharge_coefficient <= 1.0, "in (0, 1]")
        _check(self, "bleed_shape", self.bleed_shape in ("slit", "round"), "'slit' or 'round'")
        if self.bleed_slot_area_m2 > 0:  # of all shapes of one area, the circle has the largest D_h = 4 A / P
            _check(self, "bleed_hydraulic_diameter_m",
                   self.bleed_hydraulic_diameter_m <= math.sqrt(4.0 * self.bleed_slot_area_m2 / math.pi) * (1 + 1e-9),
                   f"at most the diameter of a circle of bleed_slot_area_m2 = {self.bleed_slot_area_m2!r} "
                   f"({math.sqrt(4.0 * self.bleed_slot_area_m2 / math.pi):.4g} m)")

    @property
    def bleed_area_m2(self) -> float:
        """Total bleed flow area of this valve [m^2]."""
        return self.bleed_slot_count * self.bleed_slot_area_m2


@dataclass(frozen=True)
class GasParams:
    """Nitrogen chamber behind the floating piston (Sect. 2.8, Table 3.2)."""

    pressure_pa: float = 20e5  # equilibrium (charge) pressure at x = 0
    volume_m3: float = 50e-6  # equilibrium volume at x = 0
    ratio_of_specific_heats: float = 1.4

    def __post_init__(self) -> None:
        _plain(self)
        _positive(self, "pressure_pa", "volume_m3")
        _check(self, "ratio_of_specific_heats", 1.0 <= self.ratio_of_specific_heats <= 1.67, "in [1, 1.67]")


@dataclass(frozen=True)
class FloatingPistonParams:
    """Floating piston with seal stiction and dynamic friction (Sect. 2.7)."""

    mass_kg: float = 0.08
    static_friction_n: float = 55.0
    dynamic_friction_n: float = 50.0
    friction_decay_speed_mps: float = 0.05  # friction within 1 % of dynamic at this speed (Sect. 2.7.2)
    # Viscous drag of the seal's oil film, added to Eq. 2.150 (not in the thesis). Without it
    # the friction falling from static to dynamic acts as negative damping and the piston
    # chatters at the ~1 kHz mode against the head-side oil. 100 N s/m is the smallest value
    # measured to remove that chatter (docs/model.md, "Viscous seal term"); it reaches ~265 N
    # and ~5 % of the dissipation at 75 Hz +-5 mm.
    viscous_friction_nspm: float = 100.0

    def __post_init__(self) -> None:
        _plain(self)
        _positive(self, "mass_kg", "friction_decay_speed_mps")
        _non_negative(self, "static_friction_n", "dynamic_friction_n", "viscous_friction_nspm")
        _check(self, "static_friction_n", self.static_friction_n >= self.dynamic_friction_n,
               "at least dynamic_friction_n")


@dataclass(frozen=True)
class RodSealParams:
    """Rod-guide seal friction on the piston rod (not in the thesis; zero in the thesis set).

    ``F = coulomb_friction_n * tanh(v / smoothing_speed_mps) + viscous_friction_nspm * v``,
    resisting the stroke rate ``v``: a Coulomb level made smooth over a small speed (the seal's
    pre-sliding), plus the oil film's viscous part.
    """

    coulomb_friction_n: float = 0.0
    viscous_friction_nspm: float = 0.0
    smoothing_speed_mps: float = 0.005

    def __post_init__(self) -> None:
        _plain(self)
        _non_negative(self, "coulomb_friction_n", "viscous_friction_nspm")
        _positive(self, "smoothing_speed_mps")


@dataclass(frozen=True)
class MountParams:
    """Series compliance between the piston rod and the body or rig: the rubber mount bushing
    (not in the thesis; off in the thesis set).

    ``stiffness_npm = None`` is a rigid mount (the thesis's assumption): no extra state. A
    stiffness adds the mount's deflection ``delta`` [m] (+ = stretched, from its static installed
    length, which already carries the damper's gas force at rest) as a state: the damper strokes by
    ``x - delta`` and the force through the mount is ``F_rest + k delta + c d(delta)/dt``, with
    ``damping_nspm`` the rubber's own parallel damping. It must be > 0: it gives the damper-side
    stroke rate by force balance (otherwise only the tiny piston-gap shear would, a near-index-2
    problem). Typical bushings: 1e5..1e6 N/m; the damping as a loss factor ``eta = c w / k``
    (0.016 at 10 Hz for 4e5 N/m with the default 100 N s/m; rubber reaches 0.1..0.2).
    """

    stiffness_npm: float | None = None
    damping_nspm: float = 100.0

    def __post_init__(self) -> None:
        _plain(self)
        if self.stiffness_npm is not None:
            _check(self, "stiffness_npm", math.isfinite(self.stiffness_npm) and self.stiffness_npm > 0,
                   "None (rigid) or finite and > 0")
        _check(self, "damping_nspm", math.isfinite(self.damping_nspm) and self.damping_nspm > 0,
               "finite and > 0 (it sets the damper-side stroke rate by force balance)")

    @property
    def rigid(self) -> bool:
        return self.stiffness_npm is None


@dataclass(frozen=True)
class ThermalParams:
    """Oil temperature as a state heated by the damper's dissipation (not in the thesis; off by
    default): one lumped heat capacity (oil and tube) losing heat to ambient air through one
    conductance, ``C dT/dt = P_diss - G (T - T_amb)``. The temperature sets the viscosity through
    the Walther law of ``FluidParams``, starting from ``FluidParams.temperature_c``.

    ``heat_capacity_jpk = None`` is off. Typical passenger-car damper: ~0.3 l of oil (~500 J/K)
    plus ~1.5 kg of steel tube (~700 J/K); ``conductance_wpk`` 1..3 W/K in still air (a rig),
    5..15 W/K in the airflow under a moving car, so the time constant ``C/G`` is minutes.
    """

    heat_capacity_jpk: float | None = None
    conductance_wpk: float = 2.0
    ambient_temperature_c: float = 20.0

    def __post_init__(self) -> None:
        _plain(self)
        if self.heat_capacity_jpk is not None:
            _check(self, "heat_capacity_jpk", math.isfinite(self.heat_capacity_jpk) and self.heat_capacity_jpk > 0,
                   "None (off) or finite and > 0")
        _check(self, "conductance_wpk", math.isfinite(self.conductance_wpk) and self.conductance_wpk >= 0,
               "finite and >= 0")
        _check(self, "ambient_temperature_c", -60.0 <= self.ambient_temperature_c <= 200.0, "in [-60, 200] degC")

    @property
    def enabled(self) -> bool:
        return self.heat_capacity_jpk is not None


@dataclass(frozen=True)
class DamperParams:
    """The complete parameter set of the monotube damper model."""

    name: str = "thesis_monotube"
    source: str = "thesis Table 3.2, Sect. 2.9 and App. B; remaining values assumed (docs/model.md)"
    tube: TubeParams = field(default_factory=TubeParams)
    fluid: FluidParams = field(default_factory=FluidParams)
    chambers: ChamberParams = field(default_factory=ChamberParams)
    piston: PistonParams = field(default_factory=PistonParams)
    rebound_port: PortParams = field(default_factory=PortParams)
    compression_port: PortParams = field(default_factory=PortParams)
    rebound_valve: ValveParams = field(default_factory=ValveParams)
    compression_valve: ValveParams = field(default_factory=ValveParams)
    gas: GasParams = field(default_factory=GasParams)
    floating_piston: FloatingPistonParams = field(default_factory=FloatingPistonParams)
    rod_seal: RodSealParams = field(default_factory=RodSealParams)
    mount: MountParams = field(default_factory=MountParams)
    thermal: ThermalParams = field(default_factory=ThermalParams)
    atmospheric_pressure_pa: float = 101325.0
    gravity_mps2: float = 9.81

    def __post_init__(self) -> None:
        _plain(self)
        for name, cls in (("tube", TubeParams), ("fluid", FluidParams), ("chambers", ChamberParams),
                          ("piston", PistonParams), ("rebound_port", PortParams), ("compression_port", PortParams),
                          ("rebound_valve", ValveParams), ("compression_valve", ValveParams), ("gas", GasParams),
                          ("floating_piston", FloatingPistonParams), ("rod_seal", RodSealParams),
                          ("mount", MountParams), ("thermal", ThermalParams)):
            _check(self, name, isinstance(getattr(self, name), cls), f"a {cls.__name__}")
        _positive(self, "atmospheric_pressure_pa")
        _non_negative(self, "gravity_mps2")
        _check(self, "gas", self.gas.pressure_pa > self.atmospheric_pressure_pa,
               "charged above atmospheric_pressure_pa")
        if self.thermal.enabled and self.fluid.temperature_c is None:
            self._fail("thermal.heat_capacity_jpk", self.thermal.heat_capacity_jpk,
                       "None while fluid.temperature_c is None (the oil temperature state starts at "
                       "fluid.temperature_c and sets the viscosity by its Walther law)")
        self._check_geometry()

    def _check_geometry(self) -> None:
        """Cross-checks of the parts' sizes: the damper must be buildable."""
        bore_r, rod_r = self.tube.inner_diameter_m / 2.0, self.tube.rod_diameter_m / 2.0
        annulus = self.rod_side_area_m2
        fail = self._fail
        if self.piston.radial_gap_m >= 0.1 * bore_r:
            fail("piston.radial_gap_m", self.piston.radial_gap_m,
                 f"smaller than a tenth of the bore radius ({0.1 * bore_r:.4g} m)")
        port_area = 0.0
        for name in ("rebound_port", "compression_port"):
            port = getattr(self, name)
            if port.diameter_m >= bore_r - rod_r:
                fail(f"{name}.diameter_m", port.diameter_m,
                     f"smaller than the piston's annulus between rod and bore ({bore_r - rod_r:.4g} m wide)")
            port_area += port.count * math.pi / 4.0 * port.diameter_m ** 2
        if port_area >= annulus:
            fail("rebound_port.count, compression_port.count", (self.rebound_port.count, self.compression_port.count),
                 f"few enough that the ports' total area (count x pi diameter_m^2 / 4, both directions: "
                 f"{port_area:.4g} m^2) is below the piston's annulus {annulus:.4g} m^2")
        for name in ("rebound_valve", "compression_valve"):
            valve = getattr(self, name)
            if not rod_r < valve.disk_radius_m < bore_r:
                fail(f"{name}.disk_radius_m", valve.disk_radius_m,
                     f"between the rod radius {rod_r:.4g} m and the bore radius {bore_r:.4g} m")
            if valve.effective_area_m2 >= annulus:
                fail(f"{name}.effective_area_m2", valve.effective_area_m2,
                     f"smaller than the piston's annulus {annulus:.4g} m^2")
            if valve.bleed_area_m2 >= annulus:
                fail(f"{name}.bleed_slot_count, bleed_slot_area_m2", (valve.bleed_slot_count, valve.bleed_slot_area_m2),
                     f"a total bleed area (count x area: {valve.bleed_area_m2:.4g} m^2) below the piston's annulus "
                     f"{annulus:.4g} m^2")

    def _fail(self, key: str, value: object, what: str) -> None:
        raise ValueError(f"DamperParams.{key} = {value!r}: must be {what}")

    @property
    def rod_area_m2(self) -> float:
        return math.pi / 4.0 * self.tube.rod_diameter_m**2

    @property
    def head_area_m2(self) -> float:
        return math.pi / 4.0 * self.tube.inner_diameter_m**2

    @property
    def rod_side_area_m2(self) -> float:
        return self.head_area_m2 - self.rod_area_m2

    @property
    def stroke_limits_m(self) -> tuple[float, float]:
        """Strokes ``(x_min, x_max)`` at which a chamber's volume would vanish [m]."""
        x_max = self.chambers.rod_side_volume_m3 / self.rod_side_area_m2
        # Compression: the head side loses A_h x but regains the rod volume via the gas;
        # the gas volume limits first when x -> -V_g0 / A_rod.
        x_min = -min(self.chambers.head_side_volume_m3 / self.rod_side_area_m2,
                     self.gas.volume_m3 / self.rod_area_m2)
        return (x_min, x_max)

