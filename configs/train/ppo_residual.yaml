# PPO on MonoShock-v0 as a residual on mixed_sh_add, with measurable signals only and domain
# randomisation, in RL Baselines3 Zoo's hyperparameter format: an experiment of issue 13, not a
# shipped policy's recipe. Read by
#   shockenv train --algo ppo --config configs/train/ppo_residual.yaml
# (RL Zoo reads the MonoShock-v0 block only: it trains on the plain env, without the law).
#
# The env, reward and PPO settings are configs/train/ppo_sensors.yaml's. Instead of its warm
# start (behaviour cloning of mixed_sh_add, which leaves 0.010 mean squared error), the agent's
# action corrects mixed_sh_add's command (training.residual_controller; the car gets
# clip(law + residual_scale x action, -1, 1), agents/residual.py): zero actions drive the law
# itself, and PPO's exploration noise (log_std_init -1.0) is a perturbation of it.
# residual_scale 1.0: from the law's firm or soft command the agent reaches the middle of the range.
# Result on `validation`, seeds 0 and 1 (shockenv evaluate RUN --suite full --split validation
# --fidelity full --controllers passive_nominal,mixed_sh_add): +2.6 [+2.3, +2.9] and +2.7 [+2.3,
# +2.9]; against mixed_sh_add -0.1 [-0.2, -0.1] and -0.1 [-0.2, +0.0] (ppo_sensors.yaml's seeds:
# -0.4, -0.2, -0.3). The learning curves are flat (the evaluation roads' return stays at 880
# +- 3 for the 800k steps): PPO stays at the law. The residual removes the clone's loss but finds
# nothing beyond the law. 6 minutes per seed here (no warm start); `test` not read.
# Tried since (seed 0, same command): trained on the full damper model, -0.1 [-0.2, -0.1]; with
# larger batches and gentler steps (n_steps 2048, batch_size 2048, n_epochs 5, learning rate 1e-4,
# gamma 0.98, gae_lambda 0.95, log_std_init -1.5, 4M steps, 11 minutes), +2.7 [+2.4, +3.0], -0.0
# [-0.1, +0.1] against mixed_sh_add: the residual still finds nothing beyond the law.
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
  residual_controller: mixed_sh_add
  residual_scale: 1.0
