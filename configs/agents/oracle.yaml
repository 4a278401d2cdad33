# oracle: written by scripts/tune_baselines.py (suite full; default vehicle, damper, env).
# Splits: gains fitted on 'tuning' only; structure chosen on 'validation' only; 'test' never read.
# Tuning: coarse grid {'q_tyre_m2ps4': [10.0, 30.0, 100.0], 'r_force_pkg2': [1e-07, 1e-06, 1e-05]} on half the tuning roads (2 of 4 per ISO cell, all events),
#   then on all tuning roads the fine points [{'q_tyre_m2ps4': 30.0, 'r_force_pkg2': 1e-06}, {'q_tyre_m2ps4': 17.3, 'r_force_pkg2': 1e-06}, {'q_tyre_m2ps4': 54.8, 'r_force_pkg2': 1e-06}, {'q_tyre_m2ps4': 30.0, 'r_force_pkg2': 3.16e-07}, {'q_tyre_m2ps4': 30.0, 'r_force_pkg2': 3.16e-06}, 'then bisection of q_tyre_m2ps4 towards the tyre cap']:
#   weights minimise a_w with tyre load <= the tuned hybrid law's (+8.0% vs passive nominal on tuning).
# Validation: structure (wk_order, lag_compensation_s) among [{'wk_order': 8, 'lag_compensation_s': 0.0}, {'wk_order': 4, 'lag_compensation_s': 0.0}, {'wk_order': 8, 'lag_compensation_s': 0.005}]
#   at those weights,
#   by the front-relative a_w gain (-7.55% on validation; hybrid's tyre load there +8.2%).
# Result vs passive nominal: tuning a_w -30.3%, tyre load +7.8%; validation a_w -29.8%, tyre load +8.1%.
name: oracle
q_tyre_m2ps4: 30.0
r_force_pkg2: 3.16e-07
wk_order: 4
lag_compensation_s: 0.0
