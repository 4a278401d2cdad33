# oracle_preview: written by scripts/tune_baselines.py (suite full; default vehicle, damper, env).
# Splits: gains fitted on 'tuning' only; structure chosen on 'validation' only; 'test' never read.
# Tuning: coarse grid {'q_tyre_m2ps4': [1.0, 3.0, 10.0, 30.0], 'r_force_pkg2': [1e-07, 1e-06, 1e-05]} on half the tuning roads (2 of 4 per ISO cell, all events),
#   then on all tuning roads the fine points [{'q_tyre_m2ps4': 30.0, 'r_force_pkg2': 1e-06}, {'q_tyre_m2ps4': 17.3, 'r_force_pkg2': 1e-06}, {'q_tyre_m2ps4': 30.0, 'r_force_pkg2': 3.16e-07}, {'q_tyre_m2ps4': 30.0, 'r_force_pkg2': 3.16e-06}, 'then bisection of q_tyre_m2ps4 towards the tyre cap']:
#   weights minimise a_w with tyre load <= the tuned skyhook_preview law's (-0.7% vs passive nominal on tuning).
# Validation: structure (wk_order, lag_compensation_s) among [{'wk_order': 8, 'lag_compensation_s': 0.0}, {'wk_order': 4, 'lag_compensation_s': 0.0}, {'wk_order': 8, 'lag_compensation_s': 0.005}]
#   at those weights,
#   by the front-relative a_w gain (-27.83% on validation; skyhook_preview's tyre load there -0.1%).
# Result vs passive nominal: tuning a_w -33.6%, tyre load -1.4%; validation a_w -33.2%, tyre load -1.5%.
name: oracle_preview
q_tyre_m2ps4: 19.9
r_force_pkg2: 1e-06
wk_order: 8
lag_compensation_s: 0.0
