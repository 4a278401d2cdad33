# add: gains tuned by scripts/tune_baselines.py on the tuning split only
# (ISO 8608 A-D at 10, 20, 30 m/s, road seed 1; default vehicle and damper).
# Objective: comfort relative to passive nominal (tyre load within +5%); grid: {'max_firmness': [0.6, 1.0], 'min_firmness': [0.0, 0.2, 0.35]}.
# Tuning result: Wk r.m.s. -21.0%, tyre-load r.m.s. +4.8%.
name: add
max_firmness: 1.0
min_firmness: 0.35
