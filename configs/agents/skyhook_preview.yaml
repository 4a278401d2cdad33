# skyhook_preview: written by scripts/tune_baselines.py (suite full; default vehicle, damper, env).
# Splits: gains fitted on 'tuning' only; structure chosen on 'validation' only; 'test' never read.
# Tuning: coarse grid {'c_sky_nspm': [800.0, 1500.0, 2500.0, 4000.0, 8000.0], 'c_ff_nspm': [-12000.0, -6000.0, -3000.0, -1500.0, -500.0, 0.0, 500.0, 1500.0], 'preview_lead_s': [0.01, 0.03, 0.08], 'preview_window_s': [0.03, 0.1], 'min_firmness': [0.0]} on half the tuning roads (2 of 4 per ISO cell, all events),
#   then on all tuning roads the fine points [{'c_sky_nspm': 4000.0, 'c_ff_nspm': -6000.0, 'preview_lead_s': 0.01, 'preview_window_s': 0.03, 'min_firmness': 0.0}, {'c_sky_nspm': 3160.0, 'c_ff_nspm': -6000.0, 'preview_lead_s': 0.01, 'preview_window_s': 0.03, 'min_firmness': 0.0}, {'c_sky_nspm': 5660.0, 'c_ff_nspm': -6000.0, 'preview_lead_s': 0.01, 'preview_window_s': 0.03, 'min_firmness': 0.0}, {'c_sky_nspm': 4000.0, 'c_ff_nspm': -9000.0, 'preview_lead_s': 0.01, 'preview_window_s': 0.03, 'min_firmness': 0.0}, {'c_sky_nspm': 4000.0, 'c_ff_nspm': -4500.0, 'preview_lead_s': 0.01, 'preview_window_s': 0.03, 'min_firmness': 0.0}, {'c_sky_nspm': 4000.0, 'c_ff_nspm': -6000.0, 'preview_lead_s': 0.02, 'preview_window_s': 0.03, 'min_firmness': 0.0}, {'c_sky_nspm': 4000.0, 'c_ff_nspm': -6000.0, 'preview_lead_s': 0.01, 'preview_window_s': 0.065, 'min_firmness': 0.0}]:
#   objective form 'front': the a_w gain at equal tyre load vs the passive front (firmness sweep 0..1, 6 points).
# Validation: objective form chosen among ('nominal', 'front') by the front-relative a_w gain (-17.04% on validation).
# Env: the default one with the road preview of shockenv.PREVIEW_OBSERVATION (env_overrides ['observation.mode=sensors', 'observation.preview_distances_m=[0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0]', 'observation.preview_noise_std_m=0.002']).
# Result vs passive nominal: tuning a_w -25.1%, tyre load -0.7%; validation a_w -24.5%, tyre load -0.1%.
name: skyhook_preview
c_sky_nspm: 4000.0
c_ff_nspm: -6000.0
preview_lead_s: 0.01
preview_window_s: 0.065
min_firmness: 0.0
