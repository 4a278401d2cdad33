# PPO on MonoShock-v0 with measurable signals only and domain randomisation, in RL Baselines3
# Zoo's hyperparameter format (issue 13, items 1 and 4). Read by
#   shockenv train --algo ppo --config configs/train/ppo_sensors.yaml
# and by RL Zoo (the MonoShock-v0 block only: it trains from scratch, without the warm start).
#
# NOT YET TUNED OR VALIDATED. No run of this file has been judged on the benchmark; nothing
# here is a shipped policy. The hyperparameters, reward and warm start are those of the shipped
# PPO (configs/train/ppo.yaml, chosen with obs_mode full on the configured car); only the
# observation and the cars are new. Still to be chosen on the benchmark's `validation` split
# (never on `test`), each choice then recorded here:
# - sensor noise and delay (below: assumed, not measured): body/wheel accelerometer noise
#   0.05 m/s^2 r.m.s. per control step (a MEMS sensor's ~1-3 mg over 100 Hz plus mounting
#   vibration), ride-height noise 0.5 mm (a Hall-effect height sensor through its linkage),
#   one control step (5 ms) of delay (filtering and CAN);
# - whether to add the chamber-pressure sensors (observation.sensor_pressures);
# - the road_holding weight (2.0 was chosen for the oracle observation) and gamma;
# - the warm start (hybrid on its own estimators; the demonstrations are of this env: noisy
#   sensors, randomised cars), its episodes and epochs, and the checkpoint (final or best/);
# - n_timesteps: 1M took ~13 minutes on the oracle observation; the randomised car repacks at
#   every reset and relative_to_passive simulates the passive car once per reset, so measure.
# The randomisation ranges are those of configs/env/monoshock_randomised.yaml (the held-out car
# suite's training ranges: its test cars lie at or beyond their edges); a test checks they agree.
# With randomisation on, each evaluation road below also draws its car from the road's seed
# (reproducible); the held-out cars are the heldout_cars suite's (shockenv evaluate --suite heldout_cars).
MonoShock-v0:
  n_timesteps: 1000000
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
    overrides: [observation.sensor_estimates=true, observation.sensor_speed=true, observation.sensor_valves=true, observation.accel_noise_std_mps2=0.05,
                observation.height_noise_std_m=0.0005,
                observation.delay_steps=1, reward.normalise_by=passive, reward.relative_to_passive=true,
                road.events_per_km=5.0, "road.class_weights=[0.25, 0.25, 0.25, 0.25]"]
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0001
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
