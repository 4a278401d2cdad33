# A production passenger-car damper: the front damper of a large SUV, as a monotube of this
# model, with rebound and compression valving of its own (asymmetric, rebound ~1.6-4.2x
# compression). SI units throughout.
#
# Target: the tabulated steady curve of a large-SUV front damper from a vehicle database, as
# quoted in the project's field notes (docs/references.md, "Semi-active dampers in production";
# STANDARDS.md): rebound +902 / +2178 / +4054 N and compression -557 / -744 / -971 N at
# 0.132 / 0.528 / 1.056 m/s. Taken as the damping force (gas force subtracted, as data sheets
# tabulate it): steady_force(..., include_gas=False).
#
# Fitted (6 values, marked "fitted"): blow-off pressure, bleed slot area and open disc
# compliance per direction, by shockenv.fit.steady.fit_steady_table (scipy least_squares in
# log-parameters, 4 starts, bounds P_bo 2e4-2e6 Pa, slot area 1.3e-7-2e-6 m^2, compliance
# 1e-8-1e-5 m/N), then rounded to 4 digits. Steady characteristic of this file (damping force):
#   speed m/s   table N   model N   error
#   +0.132       +902      +893     -1.0 %
#   +0.528      +2178     +2284     +4.9 %
#   +1.056      +4054     +3869     -4.6 %
#   -0.132       -557      -557      0.0 %
#   -0.528       -744      -744      0.0 %
#   -1.056       -971      -971      0.0 %
# (tests/integration/test_production_damper.py checks every point within 10 %.)
# Assumed (no source gives them; sized for a large-SUV front monotube): geometry, ports, gas,
# floating piston; oil and element coefficients as the thesis set (docs/model.md).
name: production_suv_front
source: "fitted to a large-SUV front damper's tabulated steady curve (vehicle database, docs/references.md); geometry assumed"

tube:
  inner_diameter_m: 0.046        # assumed: 46 mm monotube bore, common for SUV monotubes
  outer_diameter_m: 0.050        # assumed: 2 mm steel wall
  youngs_modulus_pa: 206.0e9     # steel
  poisson_ratio: 0.3             # steel
  rod_diameter_m: 0.014          # assumed: 14 mm rod (gas force ~290 N at 20 bar)

fluid:
  density_kgpm3: 870.0           # as the thesis set (Sect. 2.9)
  bulk_modulus_pa: 1.52e9        # as the thesis set (App. B)
  viscosity_pas: 0.013           # as the thesis set (~15 cSt shock oil)
  vapour_pressure_pa: 0.0
  entrained_air_fraction: 0.0
  air_polytropic_index: 1.4

chambers:
  rod_side_volume_m3: 1.9e-4     # assumed: ~126 mm of rebound stroke on the 46 mm annulus
  head_side_volume_m3: 2.2e-4    # assumed: ~146 mm of compression stroke

piston:
  length_m: 0.014                # assumed
  radial_gap_m: 20.0e-6          # assumed, as the thesis set

rebound_port:
  count: 4                       # assumed
  diameter_m: 0.005              # assumed
  length_to_diameter: 1.45       # as the thesis set (Table 3.2)
  check_valve_preload_pa: 0.05e6 # as the thesis set (Table 3.2)
  inlet: sharp                   # Eq. 2.79

compression_port:
  count: 6                       # assumed: passenger-car pistons open more area to compression
  diameter_m: 0.006              # assumed (port loss stays small against the flat compression curve)
  length_to_diameter: 1.45       # as the thesis set
  check_valve_preload_pa: 0.05e6 # as the thesis set
  inlet: sharp                   # Eq. 2.79

rebound_valve:
  bleed_slot_count: 8                    # assumed, as the thesis set
  bleed_slot_area_m2: 6.877e-7           # fitted
  bleed_hydraulic_diameter_m: 0.4e-3     # assumed: 0.2 mm deep slots in the seat
  bleed_shape: slit                      # Eq. 2.98
  blow_off_pressure_pa: 3.045e5          # fitted
  effective_area_m2: 5.3e-4              # assumed: ~35 % of the annulus, as the thesis set's ratio
  disk_radius_m: 0.013                   # assumed: sqrt(A_d / pi)
  compliance_open_mpn: 1.254e-7          # fitted
  compliance_closed_mpn: 1.94e-8         # as the thesis set (App. B)
  edge_to_load_compliance_ratio: 3.0     # as the thesis set
  discharge_coefficient: 0.611           # Eq. 2.91
  laminar_coefficient_round: 0.2         # Eq. 2.93
  laminar_coefficient_slit: 0.157        # Eq. 2.93

compression_valve:
  bleed_slot_count: 8                    # assumed, as the thesis set
  bleed_slot_area_m2: 1.506e-6           # fitted
  bleed_hydraulic_diameter_m: 0.4e-3     # assumed: 0.2 mm deep slots in the seat
  bleed_shape: slit                      # Eq. 2.98
  blow_off_pressure_pa: 3.356e5          # fitted
  effective_area_m2: 5.3e-4              # assumed, as rebound
  disk_radius_m: 0.013                   # assumed: sqrt(A_d / pi)
  compliance_open_mpn: 2.543e-6          # fitted: a soft, digressive compression stack
  compliance_closed_mpn: 1.94e-8         # as the thesis set (App. B)
  edge_to_load_compliance_ratio: 3.0     # as the thesis set
  discharge_coefficient: 0.611           # Eq. 2.91
  laminar_coefficient_round: 0.2         # Eq. 2.93
  laminar_coefficient_slit: 0.157        # Eq. 2.93

gas:
  pressure_pa: 20.0e5            # assumed: a usual monotube charge
  volume_m3: 100.0e-6            # assumed
  ratio_of_specific_heats: 1.4   # nitrogen

floating_piston:
  mass_kg: 0.10                  # assumed
  static_friction_n: 55.0        # as the thesis set (Table 3.2)
  dynamic_friction_n: 50.0       # as the thesis set (Table 3.2)
  friction_decay_speed_mps: 0.05 # as the thesis set
  viscous_friction_nspm: 100.0   # as the thesis set (docs/model.md, modelling choices)

atmospheric_pressure_pa: 101325.0
gravity_mps2: 9.81
