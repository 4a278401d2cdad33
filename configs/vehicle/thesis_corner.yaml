# Default quarter car: a light passenger-car corner matched to the thesis damper, whose
# ~±300 N at 0.1 m/s and ~80 mm/s blow-off suit a ~300 kg corner (docs/references.md).
# Assumed values (no vehicle in the thesis): body ~1.3 Hz, wheel hop ~11 Hz.
name: thesis_corner
source: "assumed: a light passenger-car corner matched to the thesis damper (docs/references.md)"
sprung_mass_kg: 300.0          # assumed
unsprung_mass_kg: 45.0         # assumed: wheel, hub, brake and half the links
spring_rate_npm: 22000.0       # assumed: 1.3 Hz body frequency with the tyre in series
tyre_stiffness_npm: 200000.0   # assumed: passenger tyre
tyre_damping_nspm: 100.0       # assumed: small tyre damping
bump_stops:
  compression_clearance_m: 0.07  # assumed: free travel into bump from ride height
  rebound_clearance_m: 0.08      # assumed: free travel into droop
  linear_rate_npm: 3.0e4         # assumed: progressive elastomer stop
  cubic_rate_npm3: 3.0e8
gravity_mps2: 9.81
