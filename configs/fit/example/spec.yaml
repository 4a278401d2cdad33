# Example fit spec for `shockenv fit` (run it with `shockenv fit --example --out fit_example`).
#
# The two records were simulated by shockenv.fit.synthetic.write_example (regenerate with
# `python -m shockenv.fit.synthetic configs/fit/example`): the thesis damper with its own
# rebound and compression valving (shockenv.fit.synthetic.EXAMPLE_TRUTH: P_bo 3.0e5 / 1.5e5 Pa,
# bleed slots 5.0e-7 / 9.0e-7 m^2, open disc compliance 1.5e-7 / 7.0e-8 m/N), stroked by a
# slider-crank rig (connecting rod 6 x crank: a 4 % second harmonic) at 1 Hz x 25 mm and
# 2 Hz x 30 mm, sampled at 1 kHz with 0.5 N load-cell noise, 2 um displacement noise and a
# tare of +3 N and -2 N; the motor holds still for 0.1 s before and after.
# The fit starts from the thesis values (P_bo 2e5 Pa, slots 7.22e-7 m^2, compliance 9.83e-8 m/N
# in both directions) and should find the truth within its 95 % intervals.
name: example_fitted
base: thesis_monotube
fixed: []                       # known facts, e.g. "gas.pressure_pa=20e5" (here: the base's)
fidelity: reduced               # 4 states (thesis Sect. 5.4); "full" for port inertia
dt_s: 2.0e-4
warmup_cycles: 0.5              # the model starts at rest; the first half cycle is not compared
tare: true                      # per-record force offset (nuisance)

format:                         # how this rig writes its files
  columns: {time: time_s, displacement: position_mm, force: load_N}
  displacement_unit: mm
  displacement_positive: extension
  force_positive: tension

records:
  - {file: slow_1hz.csv, name: slow_1hz}
  - {file: fast_2hz.csv, name: fast_2hz, force_positive: compression}   # this file: compression positive

parameters:                     # dotted keys as in --set; log transforms for scale parameters
  - {key: rebound_valve.blow_off_pressure_pa, bounds: [5.0e4, 1.0e6], transform: log}
  - {key: rebound_valve.bleed_slot_area_m2, bounds: [1.0e-7, 5.0e-6], transform: log}
  - {key: rebound_valve.compliance_open_mpn, bounds: [1.0e-8, 1.0e-6], transform: log}
  - {key: compression_valve.blow_off_pressure_pa, bounds: [5.0e4, 1.0e6], transform: log}
  - {key: compression_valve.bleed_slot_area_m2, bounds: [1.0e-7, 5.0e-6], transform: log}
  - {key: compression_valve.compliance_open_mpn, bounds: [1.0e-8, 1.0e-6], transform: log}

solver:
  starts: 2                     # the initial values, then one drawn inside the bounds
  loss: soft_l1
  f_scale: 3.0                  # in units of each record's noise
  diff_step: 1.0e-3
  max_nfev: 40
  workers: 2
  seed: 0
