# SAC on the road-preview task (issue 13, items 2 and 3): the env of configs/train/ppo_preview.yaml
# (sensors, velocity estimates, speed, the road 0.5-5 m ahead with 2 mm noise, randomised cars),
# the SAC warm start that configs/train/sac_sensors.yaml used before its privileged teacher
# (noisy demonstrations, critic-only TD phase, regulariser), from the classic preview law. Read by
#   shockenv train --algo sac --config configs/train/sac_preview.yaml
# NOT YET TUNED OR VALIDATED: no run of this file is shipped. What was tried, on `validation`
# (suite full, full damper model, seed 0, 400k steps, 11-13 minutes each, a_w gain at equal tyre
# load vs the passive front; skyhook_preview there: +12.1 [+9.3, +15.0]):
# - road_holding 1.0, noisy demonstrations and the critic-only TD phase, no regulariser: SAC left
#   the law on both axes within 40k steps (a_w x1.05-1.15 and tyre load x1.05-1.10 of the law's
#   on the training's evaluation roads); stopped;
# - road_holding 2.5 (the front-aligned weight at skyhook_preview's point, scripts/front_weight.py)
#   with warm_start_bc_weight 1.0: +8.1 [+6.8, +9.9], minus skyhook_preview -4.0 [-5.4, -2.2],
#   minus mixed_sh_add (the best law without preview) +5.4 [+4.0, +7.1];
# - the same with warm_start_bc_weight 3.0 (this file): +8.9 [+7.4, +11.4], minus skyhook_preview
#   -3.2 [-4.2, -1.5].
# So SAC, held at the law, stays below it; PPO from the same warm start ends above it (+3 to +4).
# - this file with the privileged teacher of configs/train/ppo_preview.yaml (oracle_preview)
#   in place of skyhook_preview, seeds 0 and 1: +8.3 [+7.4, +9.3] and +8.0 [+6.8, +8.9], minus
#   skyhook_preview -3.8 [-6.3, -1.3] and -4.1 [-6.7, -1.7]: the teacher that lifts PPO by five
#   points leaves SAC where it was.
MonoShock-v0:
  n_timesteps: 400000
  policy: 'MlpPolicy'
  n_envs: 8
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_kwargs:
    fidelity: reduced
    obs_mode: sensors
    reward_weights: {road_holding: 2.5}
    randomisation:
      sprung_mass: [0.8, 1.2]
      tyre_stiffness: [0.9, 1.1]
      gas_charge: [0.75, 1.0]
      valve_wear: [0.85, 1.1]
      entrained_air_fraction: [0.0, 0.02]
    overrides: [observation.sensor_estimates=true, observation.sensor_speed=true,
                "observation.preview_distances_m=[0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0]",
                observation.preview_noise_std_m=0.002, reward.normalise_by=passive, reward.relative_to_passive=true,
                road.events_per_km=5.0, "road.class_weights=[0.25, 0.25, 0.25, 0.25]"]
  learning_rate: 0.0001
  buffer_size: 1000000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.95
  train_freq: 1
  gradient_steps: 1
  ent_coef: 0.001
  policy_kwargs: "dict(net_arch=[64, 64])"

# Not read by RL Zoo: how shockenv train runs and checks the training (agents.training.RunSettings).
# Evaluation roads from the benchmark's tuning split (road seed 1), not its held-out ones.
training:
  eval_freq: 40000
  checkpoint_freq: 200000
  eval_scenarios:
    - {name: iso_B_30mps_s1, road_class: B, speed_mps: 30.0, road_seed: 1}
    - {name: iso_C_20mps_s1, road_class: C, speed_mps: 20.0, road_seed: 1}
    - {name: iso_D_10mps_s1, road_class: D, speed_mps: 10.0, road_seed: 1}
  baselines: [passive_nominal, skyhook]
  warm_start_controller: skyhook_preview
  warm_start_episodes: 64
  warm_start_epochs: 50
  warm_start_action_noise: 0.2
  warm_start_td_steps: 20000
  warm_start_bc_weight: 3.0
