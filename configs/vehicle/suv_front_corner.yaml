# A large-SUV front corner (~2.3 t class, e.g. a full-size SUV), matched to the
# production_suv_front damper. SI units; motion ratio one (the damper acts at the wheel).
# Assumed values, justified from typical data of the class (no single vehicle's data sheet):
# * kerb mass ~2300 kg with ~52 % on the front axle: ~600 kg per front corner, of which ~60 kg
#   unsprung (wheel 20", tyre, large brake, steel knuckle, half the links and driveshaft),
#   leaving ~540 kg sprung;
# * body bounce ~1.25 Hz at the front (SUVs ride at 1.1-1.4 Hz): spring 38 kN/m at the wheel,
#   i.e. a ride rate of 33.4 kN/m with the tyre in series;
# * tyre vertical stiffness ~280 kN/m (255/55 R19 at ~2.4 bar);
# * wheel hop sqrt((k_s + k_t)/m_u) / 2 pi = 11.6 Hz.
# With the damper's +902 / -557 N at 0.132 m/s the low-speed damping ratio (mean of both
# directions) is about 0.61 of critical 2 sqrt(k m_s), a firm but usual SUV front.
name: suv_front_corner
source: "assumed: a large-SUV front corner (~2.3 t, 52 % front) matched to production_suv_front"
sprung_mass_kg: 540.0          # assumed: see above
unsprung_mass_kg: 60.0         # assumed: see above
spring_rate_npm: 38000.0       # assumed: 1.25 Hz body frequency with the tyre in series
tyre_stiffness_npm: 280000.0   # assumed: large SUV tyre
tyre_damping_nspm: 150.0       # assumed: small tyre damping
bump_stops:
  compression_clearance_m: 0.08  # assumed: free travel into bump from ride height
  rebound_clearance_m: 0.10      # assumed: free travel into droop (inside the damper's 0.126 m)
  linear_rate_npm: 5.0e4         # assumed: progressive elastomer stop, stiffer for the heavier corner
  cubic_rate_npm3: 5.0e8
gravity_mps2: 9.81
