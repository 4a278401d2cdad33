# SAC on MonoShock-v0 on the full observation (true absolute velocities included: signal class
# `oracle`), trained from scratch: a labelled experiment, kept with what it showed. In RL Baselines3 Zoo's hyperparameter format. Read by scripts/train.py
# (agents/training.py) and, unchanged, by
#   python -m rl_zoo3.train --algo sac --env MonoShock-v0 --gym-packages shockenv -conf configs/train/sac_oracle.yaml
#
# NOT the shipped policy's config (that is configs/train/sac_sensors.yaml): within the 30-minute budget
# SAC did not get past the classic laws. What was tried, on the 2-core dev machine:
# - the env's default reward: "always soft", as PPO; road_holding 2 (not normalised), 437k
#   steps: -19.8 % a_w / +5.0 % tyre load on the benchmark's held-out split;
# - this config: reward.normalise_by = passive (comfort and tyre terms as ratios to the passive
#   damper on the same road, so every road counts alike and road_holding is the exchange rate
#   between their relative mean squares), random humps, potholes and steps on the roads
#   (road.events_per_km 10, equal class weights: policies trained on ISO roads alone fell
#   behind on the held-out events), gamma 0.95 (the valve acts on force, body acceleration
#   and tyre load within a few steps). road_holding 1.2: +9 % tyre on the evaluation roads
#   after 120k steps; 1.5 (here): held-out -15.0 % / +0.7 % after 200k steps, and on the
#   evaluation roads a_w x0.82-0.88 at 160-240k drifting back to x0.91 / tyre x1.02 at 440k
#   (two seeds), i.e. towards the passive damper.
# - The budget is the limit: one SAC update (batch 256, [64, 64], one torch thread) takes
#   ~20-30 ms here, so 600k transitions at one update per 8 (n_envs 8, train_freq 1,
#   gradient_steps 1) are ~75k updates in 30 minutes (~330 transitions/s with two runs
#   sharing the machine), a tenth of what SAC usually gets on control benchmarks.
# - This config trains SAC from scratch; a warm start from a classic law (run.warm_start_controller,
#   agents/warm_start.py: actor, critics and replay buffer from its demonstrations) exists for SAC
#   too since, and is what configs/train/sac_sensors.yaml uses.
# - fidelity reduced (quasi-static port valves, <1 % force difference): ~1.6x faster physics when chosen (~1.0x since solver v2, scripts/bench_env.py);
#   normalize observations only (the normalised reward is of order one: -(1 + 1.5) for the
#   passive damper). learning_rate, batch_size, tau, buffer: SB3/RL Zoo's usual SAC values.
MonoShock-v0:
  n_timesteps: 600000
  policy: 'MlpPolicy'
  n_envs: 8
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_kwargs:
    fidelity: reduced
    reward_weights: {road_holding: 1.5}
    overrides: [reward.normalise_by=passive, road.events_per_km=10.0, "road.class_weights=[0.25, 0.25, 0.25, 0.25]"]
  learning_rate: 0.0003
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.95
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"

# Not read by RL Zoo (it only reads the MonoShock-v0 block): how scripts/train.py runs and
# checks the training (agents.training.RunSettings). Frequencies in timesteps over all envs.
# The evaluation roads are from the benchmark's tuning split (road seed 1), not its held-out one.
# (Under RL Zoo, set NUMBA_NUM_THREADS=1 in the environment for the same one-thread physics.)
training:
  eval_freq: 40000
  checkpoint_freq: 200000
  eval_scenarios:
    - {name: iso_B_30mps_s1, road_class: B, speed_mps: 30.0, road_seed: 1}
    - {name: iso_C_20mps_s1, road_class: C, speed_mps: 20.0, road_seed: 1}
    - {name: iso_D_10mps_s1, road_class: D, speed_mps: 10.0, road_seed: 1}
  baselines: [passive_nominal, skyhook]
