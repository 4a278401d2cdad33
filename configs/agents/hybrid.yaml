# hybrid: written by scripts/tune_baselines.py (suite full; default vehicle, damper, env).
# Splits: gains fitted on 'tuning' only; structure chosen on 'validation' only; 'test' never read.
# Tuning: coarse grid {'c_nspm': [1500.0, 2500.0, 4000.0], 'alpha': [0.5, 0.7, 0.9], 'min_firmness': [0.0, 0.3]} on half the tuning roads (2 of 4 per ISO cell, all events),
#   then on all tuning roads the fine points [{'c_nspm': 2500.0, 'alpha': 0.7, 'min_firmness': 0.0}, {'c_nspm': 1940.0, 'alpha': 0.7, 'min_firmness': 0.0}, {'c_nspm': 3160.0, 'alpha': 0.7, 'min_firmness': 0.0}, {'c_nspm': 2500.0, 'alpha': 0.6, 'min_firmness': 0.0}, {'c_nspm': 2500.0, 'alpha': 0.8, 'min_firmness': 0.0}, {'c_nspm': 2500.0, 'alpha': 0.7, 'min_firmness': 0.15}]:
#   objective form 'nominal': both relative to passive nominal.
# Validation: objective form chosen among ('nominal', 'front') by the front-relative a_w gain (-5.81% on validation).
# Result vs passive nominal: tuning a_w -29.0%, tyre load +8.0%; validation a_w -28.5%, tyre load +8.2%.
name: hybrid
c_nspm: 2500.0
alpha: 0.7
min_firmness: 0.0
