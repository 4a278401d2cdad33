# PPO on MonoShock-v0 with measurable signals only and domain randomisation, in RL Baselines3
# Zoo's hyperparameter format (issue 13, items 1, 2 and 4): the recipe of the shipped policy
# agents/policies/ppo/ (seed 1 of 0, 1, 2). Read by
#   shockenv train --algo ppo --config configs/train/ppo_sensors.yaml
# and by RL Zoo (the MonoShock-v0 block only: it trains from scratch, without the warm start).
#
# Every choice below was made on the benchmark's `validation` split (suite full, 72 ISO roads,
# full damper model; a_w gain at equal tyre load against the passive front, points) or for the
# reason given; `test` was read once, after them, for the shipped benchmark.
# - The observation: the sensors (accelerometers, ride height) plus the valves' positions, the
#   speed and the velocity estimates (observation.sensor_valves / sensor_speed /
#   sensor_estimates). Without the estimates a memoryless policy cannot form the body velocity
#   the classic laws integrate: the warm start's fit to the hybrid law's actions (mean squared
#   error on its training episodes) fell from 0.23 to 0.076 with them.
# - No sensor noise and no delay: the classic laws of the benchmark read the same sensors exact
#   and undelayed (agents.base.sensors), so the policy reads what they read. A first run with
#   assumed noise (0.05 m/s^2, 0.5 mm) and one 5 ms step of delay on the policy alone was no
#   fair match (on `validation` the preview law lost 4.4 pts in that env).
# - The warm start from mixed_sh_add, the best law without preview (cloned to 0.010 mean squared
#   error). From the hybrid law (road_holding 2.0, learning rate 1e-4 decaying, log_std_init
#   -1.5, gamma 0.99, 3M steps) PPO ended at +2.0 [+1.6, +2.3], -0.8 [-1.1, -0.5] against
#   mixed_sh_add (seed 0), having hardly moved off the law.
# - road_holding 0.2: the weight whose lines of equal reward run along the passive front at
#   mixed_sh_add's point (python scripts/front_weight.py on a validation benchmark: 0.21).
# - gamma 0.95, gae_lambda 0.9, a constant learning rate 3e-4 and log_std_init -1.0: with them
#   PPO moves off the law (with the slower settings above it does not).
# - 800k steps: a 1.5M-step run of seed 0 gave +2.3 [+2.0, +2.6] (-0.4 [-0.5, -0.3] against
#   mixed_sh_add) at its 800k checkpoint; after it the run slid along the front towards softer
#   settings on its evaluation roads (a_w -0.7 %, tyre load +1.5 % by 1.5M steps), so it stops there.
# Result, 3 seeds (shockenv evaluate RUN_s0 RUN_s1 RUN_s2 --suite full --split validation
# --fidelity full --controllers passive_nominal,mixed_sh_add): +2.3 [+2.0, +2.6], +2.5 [+2.3,
# +2.8], +2.4 [+2.1, +2.7]; against mixed_sh_add -0.4 [-0.5, -0.3], -0.2 [-0.3, -0.1],
# -0.3 [-0.4, -0.2]. Seed 1, the highest, is shipped. Wall-clock: 6.5 minutes per seed here
# (warm start 1 minute; 2,900 steps/s learning, one other training on the machine).
# Tried since, on `validation` (same command), not adopted: the privileged teacher that carries
# the preview task (agents/warm_start.py; configs/train/ppo_preview.yaml) with the no-preview
# bound `oracle` as teacher (clone error 0.21): with this file's PPO settings, seed 0 at 800k
# steps +2.5 [+2.1, +2.9], -0.2 [-0.5, +0.0] against mixed_sh_add, and at 3M steps +1.4 (slid to
# firmer settings, -1.3); with the preview recipe's (learning rate 1e-4 decaying, gamma 0.99,
# gae_lambda 0.95, log_std_init -1.5, 3M steps) seeds 0/1/2 +3.0 / +2.8 / +2.5, as a family +2.8
# [+2.0, +3.6], +0.0 [-0.6, +0.7] against mixed_sh_add: level with the law, not beyond it. With
# those settings and seed 0: 6M steps, +2.7, -0.0 [-0.5, +0.4]; chamber-pressure sensors added
# (observation.sensor_pressures), 3M steps, +2.6, -0.2 [-0.6, +0.1].
# Trained on the full damper model instead of the reduced one (this file, seed 0; the benchmark
# runs the full model): +2.3 [+1.9, +2.6], -0.5 [-0.6, -0.4] against mixed_sh_add (the reduced
# model's seed 0: -0.4), so the training model's mismatch is not what holds PPO back.
# Without preview this recipe does not get past the best classic law: PPO stays within half a
# point below mixed_sh_add. The room is small: the oracle LQR bound (full true state) gains
# +3.5 [+2.8, +4.4] pts on `test`, against mixed_sh_add's +2.4.
# The randomisation ranges are those of configs/env/monoshock_randomised.yaml (the held-out car
# suite's training ranges: its test cars lie at or beyond their edges); a test checks they agree.
# With randomisation on, each evaluation road below also draws its car from the road's seed
# (reproducible); the held-out cars are the heldout_cars suite's (shockenv evaluate --suite heldout_cars).
MonoShock-v0:
  n_timesteps: 800000
  policy: 'MlpPolicy'
  n_envs: 16
  normalize: true
  env_kwargs:
    fidelity: reduced
    obs_mode: sensors
    reward_weights: {road_holding: 0.2}
    randomisation:
      sprung_mass: [0.8, 1.2]
      tyre_stiffness: [0.9, 1.1]
      gas_charge: [0.75, 1.0]
      valve_wear: [0.85, 1.1]
      entrained_air_fraction: [0.0, 0.02]
    overrides: [observation.sensor_estimates=true, observation.sensor_speed=true, observation.sensor_valves=true, 
                 reward.normalise_by=passive, reward.relative_to_passive=true,
                road.events_per_km=5.0, "road.class_weights=[0.25, 0.25, 0.25, 0.25]"]
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.95
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"

# Not read by RL Zoo: how shockenv train runs and checks the training (agents.training.RunSettings).
# Evaluation roads from the benchmark's tuning split (road seed 1), not its held-out ones.
training:
  eval_freq: 100000
  checkpoint_freq: 200000
  eval_scenarios:
    - {name: iso_B_30mps_s1, road_class: B, speed_mps: 30.0, road_seed: 1}
    - {name: iso_C_20mps_s1, road_class: C, speed_mps: 20.0, road_seed: 1}
    - {name: iso_D_10mps_s1, road_class: D, speed_mps: 10.0, road_seed: 1}
  baselines: [passive_nominal, skyhook]
  warm_start_controller: mixed_sh_add
  warm_start_episodes: 64
  warm_start_epochs: 50
