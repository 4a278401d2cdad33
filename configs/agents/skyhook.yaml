# skyhook: gains tuned by scripts/tune_baselines.py on the tuning split only
# (ISO 8608 A-D at 10, 20, 30 m/s, road seed 1; default vehicle and damper).
# Objective: comfort relative to passive nominal (tyre load within +5%); grid: {'c_sky_nspm': [1500.0, 2500.0, 4000.0], 'min_firmness': [0.0, 0.2, 0.35]}.
# Tuning result: Wk r.m.s. -21.3%, tyre-load r.m.s. +4.4%.
name: skyhook
c_sky_nspm: 2500.0
min_firmness: 0.35
