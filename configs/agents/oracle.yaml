# oracle: PROVISIONAL weights, hand-picked from a coarse sweep on the v1 tuning roads (ISO A-D at
# 10/20/30 m/s, road seed 1); scripts/tune_baselines.py replaces this file with weights tuned on
# the 'tuning' split of suite full and structure chosen on 'validation'.
# oracle_ideal_valve reads this file too (the same law; agents/controllers.py GAINS_FROM).
name: oracle
q_tyre_m2ps4: 30.0
r_force_pkg2: 1.0e-06
wk_order: 8
lag_compensation_s: 0.0
