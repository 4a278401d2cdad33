# oracle_ideal_valve: written by scripts/tune_baselines.py (suite full; default vehicle, damper, env).
# Splits: gains fitted on 'tuning' only; structure chosen on 'validation' only; 'test' never read.
# Tuning: coarse grid {'q_tyre_m2ps4': [10.0, 30.0, 100.0], 'r_force_pkg2': [1e-07, 1e-06, 1e-05]} on half the tuning roads (2 of 4 per ISO cell, all events),
#   then on all tuning roads the fine points [{'q_tyre_m2ps4': 30.0, 'r_force_pkg2': 1e-06}, {'q_tyre_m2ps4': 17.3, 'r_force_pkg2': 1e-06}, {'q_tyre_m2ps4': 54.8, 'r_force_pkg2': 1e-06}, {'q_tyre_m2ps4': 30.0, 'r_force_pkg2': 3.16e-07}, {'q_tyre_m2ps4': 30.0, 'r_force_pkg2': 3.16e-06}, 'then bisection of q_tyre_m2ps4 towards the tyre cap']:
#   weights minimise a_w with tyre load <= the tuned hybrid law's (+8.0% vs passive nominal on tuning).
# Validation: structure (wk_order, lag_compensation_s) among [{'wk_order': 4, 'lag_compensation_s': 0.0}]
#   (the oracle's validation choice; an instant valve needs no lag compensation),
#   by the front-relative a_w gain (-11.15% on validation; hybrid's tyre load there +8.2%).
# Env: agents/oracle.py IDEAL_VALVE_OVERRIDES (instant valve, no rate limit).
# Result vs passive nominal: tuning a_w -32.4%, tyre load +6.7%; validation a_w -31.8%, tyre load +7.1%.
name: oracle_ideal_valve
q_tyre_m2ps4: 26.2
r_force_pkg2: 1e-06
wk_order: 4
lag_compensation_s: 0.0
