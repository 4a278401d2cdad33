# The common quarter-car benchmark of the semi-active literature (docs/references.md):
# sprung 300 kg, unsprung 60 kg, spring 16 kN/m, tyre 190 kN/m (body ~1.1 Hz, wheel hop ~9 Hz).
name: literature_300kg
source: "quarter-car benchmark used in the literature (docs/references.md)"
sprung_mass_kg: 300.0
unsprung_mass_kg: 60.0
spring_rate_npm: 16000.0
tyre_stiffness_npm: 190000.0
tyre_damping_nspm: 0.0         # the benchmark has no tyre damping
bump_stops:
  compression_clearance_m: 0.07  # assumed, as the default corner
  rebound_clearance_m: 0.08
  linear_rate_npm: 3.0e4
  cubic_rate_npm3: 3.0e8
gravity_mps2: 9.81
