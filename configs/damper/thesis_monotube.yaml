# The thesis monotube damper: the default parameter set of shockenv.
# Source: "Nonlinear Dynamic Model and Simulation of a High Pressure Monotube Shock Absorber
# Using the Bond Graph Method" (thesis), with the corrections and assumptions of docs/model.md.
# Each value carries its provenance; "assumed" values were chosen to reproduce the
# behaviour the thesis reports (chapter 3). SI units throughout.
name: thesis_monotube
source: thesis Table 3.2, Sect. 2.9 and App. B; remaining values assumed (docs/model.md)

tube:
  inner_diameter_m: 0.036        # Table 3.2
  outer_diameter_m: 0.040        # D_o/D_i = 10/9, App. A
  youngs_modulus_pa: 206.0e9     # steel, App. A
  poisson_ratio: 0.3             # steel, App. A
  rod_diameter_m: 0.0115         # assumed: ~200 N static force at 20 bar (Sect. 3.2.1)

fluid:
  density_kgpm3: 870.0           # Sect. 2.9
  bulk_modulus_pa: 1.52e9        # App. B
  viscosity_pas: 0.013           # assumed: ~15 cSt shock oil
  vapour_pressure_pa: 0.0        # Sect. 2.4.5 (~0.1 Pa, taken as zero)
  entrained_air_fraction: 0.0    # volume fraction at 1 atm; cases 0.05 and 0.10 (Sect. 3.2.4)
  air_polytropic_index: 1.4      # isentropic bubbles, Eq. 2.24
  continuity: mass               # conserves the oil (docs/model.md); "volume": Eqs. 2.54-2.55 as printed

chambers:
  rod_side_volume_m3: 3.24e-4    # App. B, at mid-stroke
  head_side_volume_m3: 3.88e-4   # App. B, at mid-stroke

piston:
  length_m: 0.012                # assumed
  radial_gap_m: 20.0e-6          # assumed ("nominally tight clearances", Sect. 3.2.1)

rebound_port: &port
  count: 4                       # Table 3.2
  diameter_m: 0.004              # assumed
  length_to_diameter: 1.45       # Table 3.2
  check_valve_preload_pa: 0.05e6 # Table 3.2
  inlet: sharp                   # Eq. 2.79

compression_port: *port          # "The rebound and compression valving designs are identical" (Sect. 3.2)

rebound_valve: &valve
  bleed_slot_count: 8                    # Table 3.2
  bleed_slot_area_m2: 7.22e-7            # Sect. 2.9
  bleed_hydraulic_diameter_m: 0.535e-3   # assumed
  bleed_shape: slit                      # slots in the valve seat, Eq. 2.98
  blow_off_pressure_pa: 0.2e6            # Table 3.2 "blow-off valve preload" = P_bo of Eq. 2.134
  effective_area_m2: 3.23e-4             # A_d, App. B
  disk_radius_m: 0.0101                  # assumed: sqrt(A_d / pi)
  compliance_open_mpn: 9.83e-8           # C_bo, App. B
  compliance_closed_mpn: 1.94e-8         # C_bc, App. B
  edge_to_load_compliance_ratio: 3.0     # C_ao/C_oo, assumed: reproduces the cavitation findings
  discharge_coefficient: 0.611           # ultimate Cd, Eq. 2.91
  laminar_coefficient_round: 0.2         # Eq. 2.93
  laminar_coefficient_slit: 0.157        # Eq. 2.93

compression_valve: *valve

gas:
  pressure_pa: 20.0e5            # Table 3.2
  volume_m3: 50.0e-6             # Table 3.2
  ratio_of_specific_heats: 1.4   # nitrogen

floating_piston:
  mass_kg: 0.08                  # assumed
  static_friction_n: 55.0        # Table 3.2
  dynamic_friction_n: 50.0       # Table 3.2
  friction_decay_speed_mps: 0.05 # Sect. 2.7.2 method (within 1 % of dynamic); speed assumed
  viscous_friction_nspm: 100.0   # assumed (not in the thesis): seal oil film; smallest value that removes the ~1 kHz chatter (docs/model.md)

atmospheric_pressure_pa: 101325.0
gravity_mps2: 9.81
