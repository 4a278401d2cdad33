# groundhook: written by scripts/tune_baselines.py (suite full; default vehicle, damper, env).
# Splits: gains fitted on 'tuning' only; structure chosen on 'validation' only; 'test' never read.
# Tuning: coarse grid {'c_gnd_nspm': [250.0, 500.0, 1000.0, 2000.0], 'min_firmness': [0.3, 0.55, 0.8]} on half the tuning roads (2 of 4 per ISO cell, all events),
#   then on all tuning roads the fine points [{'c_gnd_nspm': 250.0, 'min_firmness': 0.55}, {'c_gnd_nspm': 354.0, 'min_firmness': 0.55}, {'c_gnd_nspm': 250.0, 'min_firmness': 0.425}, {'c_gnd_nspm': 250.0, 'min_firmness': 0.675}]:
#   objective form 'nominal': tyre relative to passive nominal.
# Validation: objective form chosen among ('nominal', 'front') by the front-relative a_w gain (-2.55% on validation).
# Result vs passive nominal: tuning a_w -10.9%, tyre load -0.2%; validation a_w -10.9%, tyre load -0.2%.
name: groundhook
c_gnd_nspm: 250.0
min_firmness: 0.55
