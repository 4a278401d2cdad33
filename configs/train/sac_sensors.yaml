# SAC on MonoShock-v0 with measurable signals only and domain randomisation, in RL Baselines3
# Zoo's hyperparameter format (issue 13, items 1, 2 and 4): the recipe of the shipped policy
# agents/policies/sac/ (seed 0 of 0, 1, 2). Read by
#   shockenv train --algo sac --config configs/train/sac_sensors.yaml
# and by RL Zoo (the MonoShock-v0 block only: it trains from scratch, without the warm start).
#
# The env (observation, noise, delay, cars, reward form) is that of
# configs/train/ppo_sensors.yaml, memory rows included: sensors read as the classic laws read
# them, plus valve positions, speed, velocity estimates, the Wk filter's states on the body
# accelerometer and every row one step earlier; per road ratios to passive, minus passive step
# by step, events 5/km, equal road classes. Every choice below was made on the benchmark's
# `validation` split (suite full, 72 ISO roads, full damper model; a_w gain at equal tyre load
# against the passive front, points) or for the reason given; `test` was read once, after them,
# for the shipped benchmark.
# - The warm start from a privileged teacher, the no-preview bound `oracle` (agents/oracle.py,
#   the clipped LQR on the true state): it drives 64 demonstration episodes with 0.2 of action
#   noise; the actor is fitted to its commands from this file's observation (clone error 0.147),
#   the critics to the returns, then 20,000 critic-only soft Bellman updates (agents/warm_start.py).
#   Without the noise and the TD phase, and without the regulariser below, SAC left its warm
#   start within 40k steps and ended below the passive front: -2.1 [-2.7, -1.5] pts (hybrid
#   warm start, 600k steps).
# - warm_start_bc_weight 1.0: after each SAC update the actor takes a step of the same size back
#   to the teacher's commands on the demonstrations (TD3+BC's remedy). With it SAC stays near them.
# - road_holding 0.2: the weight whose lines of equal reward run along the passive front at
#   mixed_sh_add's point (python scripts/front_weight.py on a validation benchmark: 0.21).
# - gamma 0.99, learning rate 3e-5, a fixed entropy weight of 0.001 (the screening below).
# - keep_checkpoint best, with a class-A road among the evaluation roads: the run keeps the policy
#   of its best evaluation on the four roads (A to D, tuning split), 280k-320k steps into the
#   400k for seeds 0-2. The final policy of the same run is level with mixed_sh_add (below), and
#   the earlier evaluation roads (B to D) could not see the smooth roads, where SAC trails.
# - n_timesteps 400k: 900 steps/s here, so 10-11 minutes per seed plus 2.5-4 minutes of warm
#   start (seed 0: 12 minutes in all with one other run on the machine; three at once: 15.5).
# Result, 3 seeds (shockenv evaluate RUN_s0 RUN_s1 RUN_s2 --suite full --split validation
# --fidelity full --controllers passive_nominal,mixed_sh_add): +3.1 [+2.6, +3.6], +2.8 [+2.4,
# +3.3], +3.0 [+2.6, +3.6]; against mixed_sh_add +0.3 [+0.1, +0.7], +0.1 [-0.2, +0.4], +0.3
# [+0.0, +0.6]; as a family (agents.benchmark.front.family_gain) +3.0 [+2.5, +3.5], +0.2 [-0.0,
# +0.5] against mixed_sh_add. Per road class A / B / C / D, seed 0: +1.4 / +2.3 / +3.1 / +3.4
# (mixed_sh_add +2.1 / +2.9 / +2.6 / +2.5): behind on the smooth roads, ahead on the rough ones.
# Seed 0, the highest, is shipped. The seeds touch the bump stops on 1-3
# roads; peak travel +3 to +4 % over the compared passive point.
# The recipe shipped before (mixed_sh_add as teacher, clone error 0.03, no memory rows, gamma
# 0.95, learning rate 1e-4, the final policy, evaluation roads B to D): +1.9 [+1.7, +2.2], +1.4
# [+1.1, +1.6], +1.4 [+1.2, +1.6]; against mixed_sh_add -0.8 [-1.0, -0.6], -1.4 [-1.6, -1.1],
# -1.3 [-1.6, -1.0]; it ended near the front's soft end (a_w x0.65, tyre load x1.32 of passive
# nominal on its evaluation roads), below the law it started from. On `test` its family gave
# +1.5 [+1.1, +1.8], -1.0 [-1.3, -0.7] against mixed_sh_add.
# The screening from there, seed 0, the same validation command, one change at a time:
# the oracle teacher without the memory rows (clone error 0.24): +0.9 [+0.6, +1.2], -1.9 [-2.2,
# -1.5] against mixed_sh_add; with the memory rows (clone error 0.147): +1.9 [+1.5, +2.3], -0.8
# [-1.2, -0.5], the evaluation-road return wandering about the clone's (800-823); and gamma
# 0.99: +2.0, -0.7 [-1.1, -0.3]; and learning rate 3e-5: +2.8 [+2.4, +3.2], +0.0 [-0.2, +0.3],
# level with the law (final policy; its return rose from 828 to 844 over the 400k steps). Run on
# to 800k steps, that run peaked at 845 near 400k and fell to 796, sliding to softer settings
# (tyre load x1.22 of passive nominal); with warm_start_bc_weight 0.5 as well it stayed at
# 760-823 (neither evaluated on `validation`). From that run, one change each: n-step returns
# (n_steps 5): the return fell from 823 to 809 (the uncorrected n-step target leans to the noisy
# demonstrations' actions); the same with 256-wide critics: falling alike, stopped at 160k;
# batch_size 1024: the highest return on the B-D roads (852 to 856, softer), but on `validation`
# +2.1 [+1.7, +2.5], -0.6 [-0.9, -0.3] against mixed_sh_add, weak on the smooth roads (class A
# +0.8, B +1.3); batch_size 2048: like 1024, stopped at 360k; warm_start_bc_weight 0: 864 at 40k,
# then it left the teacher and fell to 686-750; 256-unit layers for actor and critics (clone
# error 0.130, 510 steps/s): +2.8 [+2.3, +3.3], +0.0 [-0.2, +0.4], behind on the smooth roads
# (A +1.3, B +1.9) and ahead on the rough ones (C +2.9, D +3.3). mixed_sh_add as teacher again
# with the memory rows, gamma 0.99, learning rate 3e-5 and the class-A evaluation road (clone
# error 0.028: a target the regulariser can reach): the return stayed at the clone's (B to D
# 874-882) and on `validation` +2.2 [+1.9, +2.5], -0.5 [-0.7, -0.4] (A +1.6, B +2.4, C +2.5, D
# +2.3): the clone of the two-level law, held; the same with warm_start_bc_weight 0.5 left the
# law at once (B to D return 708 at 40k), climbed back to 845-853 and ended at 833, class A the
# lowest (667 against 746): not evaluated. This file is the learning-rate-3e-5 run with the
# class-A evaluation road and its best checkpoint kept.
# The room without preview is small (the oracle LQR bound, full true state: +3.5 [+2.8, +4.4]
# pts on `test`, against mixed_sh_add's +2.4).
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
    overrides: [observation.sensor_estimates=true, observation.sensor_wk=true, observation.sensor_previous=true,
                observation.sensor_speed=true, observation.sensor_valves=true,
                reward.normalise_by=passive, reward.relative_to_passive=true,
                road.events_per_km=5.0, "road.class_weights=[0.25, 0.25, 0.25, 0.25]"]
  learning_rate: 0.00003
  buffer_size: 1000000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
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
    - {name: iso_A_30mps_s1, road_class: A, speed_mps: 30.0, road_seed: 1}
    - {name: iso_B_30mps_s1, road_class: B, speed_mps: 30.0, road_seed: 1}
    - {name: iso_C_20mps_s1, road_class: C, speed_mps: 20.0, road_seed: 1}
    - {name: iso_D_10mps_s1, road_class: D, speed_mps: 10.0, road_seed: 1}
  baselines: [passive_nominal, skyhook]
  warm_start_controller: oracle
  warm_start_episodes: 64
  warm_start_epochs: 50
  warm_start_action_noise: 0.2
  warm_start_td_steps: 20000
  warm_start_bc_weight: 1.0
  keep_checkpoint: best
