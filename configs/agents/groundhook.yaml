# groundhook: gains tuned by scripts/tune_baselines.py on the tuning split only
# (ISO 8608 A-D at 10, 20, 30 m/s, road seed 1; default vehicle and damper).
# Objective: tyre relative to passive nominal; grid: {'c_gnd_nspm': [500.0, 800.0, 1200.0, 1800.0], 'min_firmness': [0.35, 0.45, 0.55]}.
# Tuning result: Wk r.m.s. -10.7%, tyre-load r.m.s. -0.0%.
name: groundhook
c_gnd_nspm: 500.0
min_firmness: 0.55
