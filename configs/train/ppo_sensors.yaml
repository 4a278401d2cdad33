# PPO on MonoShock-v0 with measurable signals only and domain randomisation, in RL Baselines3
# Zoo's hyperparameter format (issue 13, items 1, 2 and 4): the recipe of the shipped policy
# agents/policies/ppo/ (seed 0 of 0, 1, 2). Read by
#   shockenv train --algo ppo --config configs/train/ppo_sensors.yaml
# and by RL Zoo (the MonoShock-v0 block only: it trains from scratch, without the warm start).
#
# Every choice below was made on the benchmark's `validation` split (suite full, 72 ISO roads,
# full damper model; a_w gain at equal tyre load against the passive front, points) or for the
# reason given; `test` was read once, after them, for the shipped benchmark.
# - The observation: the sensors (accelerometers, ride height) plus the valves' positions, the
#   speed, the velocity estimates, the Wk filter's states on the body accelerometer and every
#   row again as it was one step earlier (observation.sensor_valves / sensor_speed /
#   sensor_estimates / sensor_wk / sensor_previous). Without the estimates a memoryless policy
#   cannot form the body velocity the classic laws integrate (the fit to the hybrid law's
#   actions fell from 0.23 to 0.076 mean squared error with them). The memory rows carry what
#   the no-preview bound `oracle` reads beyond them: its comfort cost runs the same Wk filter on
#   the measured body acceleration, and the step before gives the trend of the tyre deflection
#   the accelerometers imply. A linear fit of the oracle's force request from the observation
#   on its own episodes explains 78 % of its variance without them and 90 % with them; the
#   warm start's fit to the oracle's commands fell from 0.21 to 0.127 mean squared error.
# - No sensor noise and no delay: the classic laws of the benchmark read the same sensors exact
#   and undelayed (agents.base.sensors), so the policy reads what they read. A first run with
#   assumed noise (0.05 m/s^2, 0.5 mm) and one 5 ms step of delay on the policy alone was no
#   fair match (on `validation` the preview law lost 4.4 pts in that env).
# - The warm start from the privileged teacher `oracle` (agents/warm_start.py): the bound drives
#   the demonstration episodes and the actor is fitted to its commands from the policy's own
#   observation, so the policy never reads a true state (clone error 0.127).
# - road_holding 0.2: the weight whose lines of equal reward run along the passive front at
#   mixed_sh_add's point (python scripts/front_weight.py on a validation benchmark: 0.21).
# - learning rate 1e-4 decaying linearly, gamma 0.99, gae_lambda 0.95, log_std_init -1.5,
#   3M steps: the preview recipe's settings (configs/train/ppo_preview.yaml); with the oracle
#   teacher they beat the settings of the former recipe (below).
# Result, 3 seeds (shockenv evaluate RUN_s0 RUN_s1 RUN_s2 --suite full --split validation
# --fidelity full --controllers passive_nominal,mixed_sh_add): +3.3 [+2.8, +3.8], +3.2 [+2.7,
# +3.7], +3.3; against mixed_sh_add each +0.5 (seed 0 [+0.1, +0.9], 1 [+0.1, +0.8], 2 [+0.3,
# +0.8]): a measured win for every seed. As one family (the runs' mean per road, each road
# against its own front point): +3.2 [+2.5, +4.0], +0.5 [-0.1, +1.2] against mixed_sh_add. The
# policy settles at a lower tyre load than the law (+9 % against +18 % vs passive nominal),
# so the two are measured against different points of the front and the per-road family
# interval is wide. Seed 0, the highest (+3.26), is shipped. Wall-clock: 17 minutes per seed
# here with two trainings at once (warm start 2.5 minutes).
# The former recipe (warm start from mixed_sh_add, no memory rows, constant learning rate 3e-4,
# gamma 0.95, gae_lambda 0.9, log_std_init -1.0, 800k steps): seeds 0/1/2 +2.3 / +2.5 / +2.4,
# -0.4 / -0.2 / -0.3 against mixed_sh_add. Tried with it, on `validation` (same command), not
# adopted: the oracle teacher without the memory rows (clone error 0.21): at 800k steps +2.5,
# -0.2 [-0.5, +0.0]; at 3M steps +1.4 (slid to firmer settings); with this file's PPO settings
# seeds 0/1/2 +3.0 / +2.8 / +2.5, as a family +2.8 [+2.0, +3.6], +0.0 [-0.6, +0.7]; at 6M steps
# +2.7; chamber-pressure sensors added (observation.sensor_pressures) +2.6. Trained on the full
# damper model instead of the reduced one: +2.3, -0.5 [-0.6, -0.4] (so the training model's
# mismatch is not what held PPO back). The room is small: the oracle LQR bound (full true
# state) gains +3.5 [+2.8, +4.4] pts on `test`, against mixed_sh_add's +2.4.
# The randomisation ranges are those of configs/env/monoshock_randomised.yaml (the held-out car
# suite's training ranges: its test cars lie at or beyond their edges); a test checks they agree.
# With randomisation on, each evaluation road below also draws its car from the road's seed
# (reproducible); the held-out cars are the heldout_cars suite's (shockenv evaluate --suite heldout_cars).
MonoShock-v0:
  n_timesteps: 3000000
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
    overrides: [observation.sensor_estimates=true, observation.sensor_wk=true, observation.sensor_previous=true,
                observation.sensor_speed=true, observation.sensor_valves=true,
                 reward.normalise_by=passive, reward.relative_to_passive=true,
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
  warm_start_controller: oracle
  warm_start_episodes: 64
  warm_start_epochs: 50
