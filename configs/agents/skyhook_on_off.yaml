# skyhook_on_off: written by scripts/tune_baselines.py (suite full; default vehicle, damper, env).
# Splits: gains fitted on 'tuning' only; structure chosen on 'validation' only; 'test' never read.
# Tuning: coarse grid {'max_firmness': [0.6, 1.0], 'min_firmness': [0.0, 0.2, 0.35]} on half the tuning roads (2 of 4 per ISO cell, all events),
#   then on all tuning roads the fine points [{'max_firmness': 0.6, 'min_firmness': 0.35}, {'max_firmness': 0.8, 'min_firmness': 0.35}, {'max_firmness': 0.6, 'min_firmness': 0.275}]:
#   objective form 'front': the a_w gain at equal tyre load vs the passive front (firmness sweep 0..1, 6 points).
# Validation: objective form chosen among ('nominal', 'front') by the front-relative a_w gain (-5.94% on validation).
# Result vs passive nominal: tuning a_w -16.9%, tyre load +0.4%; validation a_w -16.7%, tyre load +0.7%.
name: skyhook_on_off
max_firmness: 0.6
min_firmness: 0.275
