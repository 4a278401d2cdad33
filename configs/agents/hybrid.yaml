# hybrid: gains tuned by scripts/tune_baselines.py on the tuning split only
# (ISO 8608 A-D at 10, 20, 30 m/s, road seed 1; default vehicle and damper).
# Objective: both relative to passive nominal; grid: {'c_nspm': [1500.0, 2500.0], 'alpha': [0.5, 0.7, 0.9], 'min_firmness': [0.0, 0.3]}.
# Tuning result: Wk r.m.s. -29.1%, tyre-load r.m.s. +10.4%.
name: hybrid
c_nspm: 2500.0
alpha: 0.7
min_firmness: 0.0
