# PPO on the road-preview task (issue 13, item 3): MonoShock-v0 with the sensors observation plus
# the noisy road preview of MonoShockPreview-v0 (shockenv.PREVIEW_OBSERVATION: road heights 0.5 to
# 5 m ahead every 0.5 m, 2 mm noise), domain randomisation as configs/train/ppo_sensors.yaml.
#   shockenv train --algo ppo --config configs/train/ppo_preview.yaml
# Seed 0 of this file is shipped: agents/policies/ppo_preview/ (the seed chosen on `validation`;
# its README has the results on `test` and on held-out cars).
#
# Warm start from a privileged teacher: the preview bound oracle_preview (agents/oracle.py: the
# clipped LQR on the true car state with the true road 5 m ahead). The demonstration episodes are
# driven by the teacher, and the actor is fitted to the teacher's commands *from this file's
# observation*: the teacher reads what no car measures, the policy never does (its inputs are
# the sensors, the noisy preview, the speed, the velocity estimates and the memory rows below;
# signal classes accelerometers, ride height, preview). The clone is poor (action mean squared
# error 0.32 without the memory rows, against 0.044 for a clone of skyhook_preview): the sensors
# cannot tell what the true state tells the teacher. PPO starts from there and improves on it
# (the evaluation roads' return rises from 805 at 100k steps to 1138 at 3M).
# The memory rows of configs/train/ppo_sensors.yaml (observation.sensor_wk: the Wk filter's
# states on the seen body accelerometer; observation.sensor_previous: every row one step
# earlier, the preview rows too) bring the clone's error down to 0.25: the teacher runs the
# same filter on the true acceleration, and the previous preview rows carry the road's slope.
# Everything else is the former recipe's, below: the teacher, then the memory rows, were the
# changes.
# Chosen on `validation` (suite full, 72 ISO roads; shockenv evaluate RUN_s0 RUN_s1 RUN_s2 --suite
# full --split validation --fidelity full --controllers passive_nominal,skyhook,mixed_sh_add,hybrid,skyhook_preview):
# - the memory rows, seeds 0/1/2: +21.8 / +21.4 / +20.1 pts; as a family (the mean of the
#   seeds' gains, agents.benchmark.front.family_gain) +21.1 [+19.6, +21.9], minus skyhook_preview
#   +9.0 [+6.3, +11.6] (each seed +9.7 / +9.3 / +8.0, intervals above +5.3), minus mixed_sh_add
#   +18.4 [+16.9, +19.3]. Seed 0, the highest, is shipped;
# - without them (the teacher alone), seed 0: +20.4 [+17.2, +21.4] pts, +8.2 [+5.1, +10.6] over
#   skyhook_preview; seeds 0/1/2: +20.4 / +20.2 / +20.5; as a family +20.4, minus
#   skyhook_preview +8.2, minus mixed_sh_add +17.6 (intervals of the earlier per-road family
#   statistic: [+19.5, +21.2], [+7.6, +8.8], [+16.8, +18.3]). Seed 2 was shipped; on `test` it
#   gave +20.8 [+18.1, +24.8], its family +7.6 [+3.4, +11.7] over skyhook_preview;
# - the former recipe, the same but warm-started from skyhook_preview (the law it has to beat,
#   cloned to 0.044): seeds +14.8 / +16.0 / +15.6, family +15.5 [+14.7, +16.3], minus
#   skyhook_preview +3.4 [+2.8, +3.9]. On `test` it gave +2.5 [+1.8, +3.3] over skyhook_preview.
# Wall-clock per seed here: about 10.5 minutes (demonstrations and warm start 1 to 2 minutes,
# 562 s of PPO at 6,100 steps/s, two trainings at once on the 2 cores).
# Tried since, not adopted: twice the steps (--total-timesteps 6000000, so the learning rate's
# linear decay is half as steep), seed 0: the evaluation-road return levels off near 1020-1030
# from 2M steps on and ends at 1028 (this file's seed 0: 1138 at 3M); on `validation` +18.0
# [+13.5, +23.3] pts, +5.9 [+2.1, +10.1] over skyhook_preview (this file's seed 0: +21.8,
# +9.7). 25 minutes; seed 1 levelled off alike and was stopped at 4.8M, seed 2 not run.
# Tried before the teacher (warm start from skyhook_preview), on `validation`, not adopted:
# - road_holding 2.5, the front-aligned weight at skyhook_preview's point (scripts/front_weight.py),
#   with gamma 0.95, gae_lambda 0.9, a constant learning rate 3e-4 and log_std_init -1.0 (with
#   this file's settings PPO hardly moves off the law: the evaluation return stays flat). Seeds
#   0/1/2: +16.0 / +14.0 / +8.1 pts (seed 2 slid to softer settings, tyre load +2 %); as a family
#   +12.7 [+12.0, +13.4], minus skyhook_preview +0.6 [-0.0, +1.2], where the former recipe's three
#   seeds give +3.4 [+2.8, +3.9];
# - road_holding 4.5 with the same settings: beyond the front's firm end, +1.0 [-1.8, +3.8] over
#   skyhook_preview at 800k steps; road_holding 0.5 and 1.0 with the former settings: no
#   movement off the law in 1.1M steps.
MonoShock-v0:
  n_timesteps: 3000000
  policy: 'MlpPolicy'
  n_envs: 16
  normalize: true
  env_kwargs:
    fidelity: reduced
    obs_mode: sensors
    reward_weights: {road_holding: 2.0}
    randomisation:
      sprung_mass: [0.8, 1.2]
      tyre_stiffness: [0.9, 1.1]
      gas_charge: [0.75, 1.0]
      valve_wear: [0.85, 1.1]
      entrained_air_fraction: [0.0, 0.02]
    overrides: [observation.sensor_estimates=true, observation.sensor_wk=true, observation.sensor_previous=true,
                observation.sensor_speed=true,
                "observation.preview_distances_m=[0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0]",
                observation.preview_noise_std_m=0.002, reward.normalise_by=passive, reward.relative_to_passive=true,
                road.events_per_km=5.0, "road.class_weights=[0.25, 0.25, 0.25, 0.25]"]
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  learning_rate: lin_0.0001
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.5)"

# Not read by RL Zoo: how shockenv train runs and checks the training (agents.training.RunSettings).
# Evaluation roads from the benchmark's tuning split (road seed 1), not its held-out ones.
training:
  eval_freq: 100000
  checkpoint_freq: 400000
  eval_scenarios:
    - {name: iso_B_30mps_s1, road_class: B, speed_mps: 30.0, road_seed: 1}
    - {name: iso_C_20mps_s1, road_class: C, speed_mps: 20.0, road_seed: 1}
    - {name: iso_D_10mps_s1, road_class: D, speed_mps: 10.0, road_seed: 1}
  baselines: [passive_nominal, skyhook]
  warm_start_controller: oracle_preview
  warm_start_episodes: 64
  warm_start_epochs: 50
