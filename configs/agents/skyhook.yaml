# skyhook: written by scripts/tune_baselines.py (suite full; default vehicle, damper, env).
# Splits: gains fitted on 'tuning' only; structure chosen on 'validation' only; 'test' never read.
# Tuning: coarse grid {'c_sky_nspm': [800.0, 1500.0, 2500.0, 4000.0], 'min_firmness': [0.0, 0.35]} on half the tuning roads (2 of 4 per ISO cell, all events),
#   then on all tuning roads the fine points [{'c_sky_nspm': 1500.0, 'min_firmness': 0.0}, {'c_sky_nspm': 1100.0, 'min_firmness': 0.0}, {'c_sky_nspm': 1940.0, 'min_firmness': 0.0}, {'c_sky_nspm': 1500.0, 'min_firmness': 0.175}]:
#   objective form 'front': the a_w gain at equal tyre load vs the passive front (firmness sweep 0..1, 6 points).
# Validation: objective form chosen among ('nominal', 'front') by the front-relative a_w gain (-6.42% on validation).
# Result vs passive nominal: tuning a_w -36.5%, tyre load +22.4%; validation a_w -35.8%, tyre load +22.0%.
name: skyhook
c_sky_nspm: 1500.0
min_firmness: 0.0
