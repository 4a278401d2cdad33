# SAC on MonoShock-v0 with measurable signals only and domain randomisation, in RL Baselines3
# Zoo's hyperparameter format (issue 13, items 1, 2 and 4). Read by
#   shockenv train --algo sac --config configs/train/sac_sensors.yaml
# and by RL Zoo (the MonoShock-v0 block only: it trains from scratch, without the warm start).
#
# NOT YET TUNED OR VALIDATED. No run of this file has been judged on the benchmark; nothing
# here is a shipped policy. The env (observation, noise, delay, cars, reward) is that of
# configs/train/ppo_sensors.yaml: the shipped PPO's reward (road_holding 2.0, ratios to passive
# per road, minus passive step by step, events 5/km, equal road classes); the hyperparameters are
# configs/train/sac.yaml's, which never got SAC past the classic laws from scratch. New here is
# the warm start from the hybrid law (agents/warm_start.py warm_start_sac: actor, both critics,
# demonstrations in the replay buffer). Still to be chosen on the benchmark's `validation`
# split (never on `test`), each choice then recorded here:
# - the observation, noise and delay are ppo_sensors.yaml's (see its header: sensors read as the
#   classic laws read them, plus valve positions, speed and velocity estimates); the pressure
#   sensors are still to choose;
# - gamma 0.99, PPO's: a horizon of ~100 steps (0.5 s) spans half a body period, where sac.yaml's
#   0.95 (20 steps, 0.1 s) sees little of the body's response (reasoned, not tuned);
# - the reward weight;
# - the warm start: its controller, episodes, epochs and the actor's log_std (-1.5); whether SAC
#   needs it at all (issue 13: "or SAC is shown to learn without it");
# - ent_coef: 'auto_0.1' starts the entropy weight at 0.1 instead of SB3's 1.0, so the first
#   updates do not spread the warm-started actor far from the law (an assumption to test);
#   learning_starts 1000: SAC's first steps are uniformly random actions, kept few since the
#   buffer already holds the demonstrations;
# - n_timesteps within the 60-minute budget (one SAC update is ~20-30 ms here: measure).
# Result of seed 0 (600k steps, 15 minutes): the warm start clones the law (action error 0.05)
# but SAC drifts off it within the first 40k steps and ends below the passive front: -2.1
# [-2.7, -1.5] pts of a_w at equal tyre load on `validation` (suite full). A second run with
# learning rate 1e-4, a fixed entropy weight of 0.001 and 50 critic epochs drifted the same way
# (a_w 0.80, tyre load 1.10 of passive nominal on the training's evaluation roads).
# Randomisation ranges: configs/env/monoshock_randomised.yaml's (a test checks they agree).
MonoShock-v0:
  n_timesteps: 600000
  policy: 'MlpPolicy'
  n_envs: 8
  normalize: "dict(norm_obs=True, norm_reward=False)"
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
  learning_rate: 0.0003
  buffer_size: 1000000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto_0.1'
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
  warm_start_controller: hybrid
  warm_start_episodes: 64
  warm_start_epochs: 20
