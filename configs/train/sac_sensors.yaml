# SAC on MonoShock-v0 with measurable signals only and domain randomisation, in RL Baselines3
# Zoo's hyperparameter format (issue 13, items 1, 2 and 4): the recipe of the shipped policy
# agents/policies/sac/ (seed 0 of 0, 1, 2). Read by
#   shockenv train --algo sac --config configs/train/sac_sensors.yaml
# and by RL Zoo (the MonoShock-v0 block only: it trains from scratch, without the warm start).
#
# The env (observation, noise, delay, cars, reward form) is that of
# configs/train/ppo_sensors.yaml: sensors read as the classic laws read them, plus valve
# positions, speed and velocity estimates; per road ratios to passive, minus passive step by
# step, events 5/km, equal road classes. Every choice below was made on the benchmark's
# `validation` split (suite full, 72 ISO roads, full damper model; a_w gain at equal tyre load
# against the passive front, points) or for the reason given; `test` was read once, after them,
# for the shipped benchmark.
# - The warm start from mixed_sh_add, the best law without preview (its two-level commands are
#   cloned to a mean squared error of 0.03), driven with 0.2 of action noise in its 64
#   demonstration episodes, then 20,000 critic-only soft Bellman updates (agents/warm_start.py).
#   Without the noise and the TD phase, and without the regulariser below, SAC left the law
#   within 40k steps and ended below the passive front: -2.1 [-2.7, -1.5] pts (hybrid warm
#   start, 600k steps); the noise and TD phase alone did not stop that drift (on the preview
#   task it left the law on both axes, a_w and tyre load worse).
# - warm_start_bc_weight 1.0: after each SAC update the actor takes a step of the same size back
#   to the law's commands on the demonstrations (TD3+BC's remedy). With it SAC stays near the law.
# - road_holding 0.2: the weight whose lines of equal reward run along the passive front at
#   mixed_sh_add's point (python scripts/front_weight.py on a validation benchmark: 0.21).
# - gamma 0.95, learning rate 1e-4, a fixed entropy weight of 0.001 (reasoned, not tuned: a
#   shorter horizon and smaller steps for a critic that must first learn the action's effect).
# - n_timesteps 400k: SAC learns 570-720 steps/s here, so 12-14 minutes per seed plus 2 minutes
#   of warm start, with one or two other runs on the machine (seed 0: 15 minutes in all).
# Result, 3 seeds (shockenv evaluate RUN_s0 RUN_s1 RUN_s2 --suite full --split validation
# --fidelity full --controllers passive_nominal,mixed_sh_add): +1.9 [+1.7, +2.2], +1.4 [+1.1,
# +1.6], +1.4 [+1.2, +1.6]; against mixed_sh_add -0.8 [-1.0, -0.6], -1.4 [-1.6, -1.1],
# -1.3 [-1.6, -1.0]; seeds 1 and 2 touch the bump stops on 2 and 3 roads. Seed 0, the highest,
# is shipped. SAC ends near the front's soft end (a_w x0.65, tyre load x1.32 of passive nominal
# on its evaluation roads), below the law it started from.
# Tried since (seed 0, same command), not adopted: the no-preview bound `oracle` as a privileged
# teacher in place of mixed_sh_add (clone error 0.24; the regulariser then pulls towards the
# teacher's commands): +0.9 [+0.6, +1.2], -1.9 [-2.2, -1.5] against mixed_sh_add. The same
# teacher with the memory rows the shipped PPO reads (observation.sensor_wk, sensor_previous;
# clone error 0.147): +1.9 [+1.5, +2.3], -0.8 [-1.2, -0.5]; its evaluation-road return
# wandered about the clone's (800-823) for all 400k steps, where PPO's rose to 841. With those
# rows and teacher and gamma 0.99: +2.0, -0.7 [-1.1, -0.3]; and gamma 0.99 with learning rate
# 3e-5: +2.8 [+2.4, +3.2], +0.0 [-0.2, +0.3], level with the law (its return rose steadily, 828
# to 844, still rising at 400k). Run on to 800k steps, that run peaked at 845 near 400k and fell
# to 796 by 800k, sliding to softer settings (tyre load x1.22 of passive nominal on its
# evaluation roads); with warm_start_bc_weight 0.5 as well it stayed at 760-823. Neither was
# evaluated on `validation`: their own evaluation roads already show them below the 400k run.
# Later screening from that last run (memory rows, oracle teacher, gamma 0.99, learning rate
# 3e-5), seed 0, one change each: n-step returns (n_steps 5): the evaluation-road return fell from
# 823 to 809 over 400k steps, firmer (the uncorrected n-step target leans to the noisy
# demonstrations' actions); the same with 256-wide critics: falling alike by 160k, stopped;
# batch_size 1024: the highest evaluation-road return yet (852 to 856, softer: tyre load x1.25),
# but on `validation` +2.1 [+1.7, +2.5], -0.6 [-0.9, -0.3] against mixed_sh_add, weak on the
# smooth roads (class A +0.8, B +1.3, where the law gives +2.1, +2.9; class D +2.7 against
# +2.5): the evaluation roads (classes B to D) do not see it; batch_size 2048: the same
# evaluation-road return as 1024, stopped at 360k; warm_start_bc_weight 0: 864 at 40k, then it
# left the teacher and fell to 686-750; 256-unit layers for actor and critics (clone error 0.130
# against 0.147, 510 steps/s): +2.8 [+2.3, +3.3], +0.0 [-0.2, +0.4] against mixed_sh_add, level
# again, and again behind on the smooth roads (class A +1.3, B +1.9) and ahead on the rough ones
# (C +2.9, D +3.3; the law +2.6, +2.5). Where SAC falls short is the smooth roads.
# Without preview SAC does not get past the best classic law; PPO does by +0.5 per seed
# (ppo_sensors.yaml). The room is small (the oracle LQR bound, full true state: +3.5 [+2.8,
# +4.4] pts on `test`, against mixed_sh_add's +2.4).
# Randomisation ranges: configs/env/monoshock_randomised.yaml's (a test checks they agree).
MonoShock-v0:
  n_timesteps: 400000
  policy: 'MlpPolicy'
  n_envs: 8
  normalize: "dict(norm_obs=True, norm_reward=False)"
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
  warm_start_controller: mixed_sh_add
  warm_start_episodes: 64
  warm_start_epochs: 50
  warm_start_action_noise: 0.2
  warm_start_td_steps: 20000
  warm_start_bc_weight: 1.0
