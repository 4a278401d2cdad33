# PPO on MonoShock-v0 with measurable signals only and domain randomisation, in RL Baselines3
# Zoo's hyperparameter format (issue 13, items 1 and 4). Read by
#   shockenv train --algo ppo --config configs/train/ppo_sensors.yaml
# and by RL Zoo (the MonoShock-v0 block only: it trains from scratch, without the warm start).
#
# NOT YET TUNED OR VALIDATED: no run of this file is shipped yet. Choices so far, and on what:
# - the observation: the sensors (accelerometers, ride height) plus the valves' positions, the
#   speed and the velocity estimates (observation.sensor_valves / sensor_speed /
#   sensor_estimates). Without the estimates a memoryless policy cannot form the body velocity
#   the classic laws integrate: the warm start's fit to the hybrid law's actions (mean squared
#   error on its training episodes) fell from 0.23 to 0.076 with them;
# - no sensor noise and no delay: the classic laws of the benchmark read the same sensors exact
#   and undelayed (agents.base.sensors), so the policy reads what they read. A first run with
#   assumed noise (0.05 m/s^2, 0.5 mm) and one 5 ms step of delay on the policy alone was no
#   fair match (on `validation` the preview law lost 4.4 pts in that env);
# - learning rate lin_0.0001 (linear decay): at a constant 1e-4 the evaluation return on the
#   training's evaluation roads (tuning split) peaked half-way through 3M steps and fell after;
# - 3M steps (about 18 minutes of one core here); still to choose on `validation`: the
#   checkpoint (final or best/), the road_holding weight
#   (2.0, chosen with the oracle observation) and the pressure sensors.
# Result of seed 0 (3M steps, 18 minutes): on `validation` (suite full) +2.0 [+1.6, +2.3] pts of
# a_w at equal tyre load, below mixed_sh_add (-0.8 [-1.1, -0.5] paired) and the hybrid law it
# started from (-0.2 [-0.6, -0.0]); on `test` (suite quick, a report, no choice) +1.5 [+0.9, +2.0].
# Without preview this recipe does not get past the classic laws.
# Tried since (seed 0, not adopted): a warm start from mixed_sh_add (cloned to 0.010 mean squared
# error), road_holding 0.2 (front-aligned at its point, scripts/front_weight.py), gamma 0.95,
# gae_lambda 0.9, learning rate 3e-4 and log_std_init -1.0 (PPO moves off the law with these;
# with the settings below it hardly moves): at 800k steps +2.3 [+2.0, +2.6] on `validation`,
# minus mixed_sh_add -0.4 [-0.5, -0.3]; on its evaluation roads it then slid along the front
# towards softer settings (a_w -0.7 %, tyre load +1.5 % by 1.5M steps) and was stopped.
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
    reward_weights: {road_holding: 2.0}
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
  warm_start_controller: hybrid
  warm_start_episodes: 64
  warm_start_epochs: 50
