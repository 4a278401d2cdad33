# The production_suv_front damper as it sits in the car or on a dyno fixture: a rubber top-mount
# bushing in series with the rod and the oil temperature as a state heated by the damper's own
# dissipation (issue 14; both elements are off in production_suv_front itself). SI units.
#   mount: 4e5 N/m is the order of series compliance that fits of measured dyno records show
#     (hysteresis that does not fade with the gas charge); 300 N s/m is a rubber loss factor of
#     0.05 at 10 Hz (eta = c w / k). Assumed, no measured bushing behind them.
#   thermal: ~0.35 l of oil (~530 J/K) plus ~1.8 kg of steel tube (~830 J/K); 2 W/K is natural
#     convection from ~0.1 m^2 of tube at ~20 W/(m^2 K), a damper on a dyno in still air. Assumed.
extends: ../production_suv_front.yaml
name: production_suv_front_mounted
source: "production_suv_front with an assumed top-mount bushing and lumped oil temperature (docs/model.md)"
fluid:
  temperature_c: 40.0            # start: Walther gives ~0.013 Pa s here, the base set's viscosity_pas
mount:
  stiffness_npm: 4.0e5
  damping_nspm: 300.0
thermal:
  heat_capacity_jpk: 1360.0
  conductance_wpk: 2.0
  ambient_temperature_c: 20.0
