# PPO on MonoShock-v0, in RL Baselines3 Zoo's hyperparameter format: read by scripts/train.py
# (agents/training.py) and, unchanged, by
#   python -m rl_zoo3.train --algo ppo --env MonoShock-v0 --gym-packages shockenv -conf configs/train/ppo.yaml
#
# The env (reward, roads) is the one configs/train/sac.yaml explains; the shipped policy is
# SAC's, because PPO did not get there within the 30-minute budget. What was tried (each on
# the benchmark's held-out split, or the evaluation roads below, on the 2-core dev machine):
# - default reward: PPO learns "always soft" (-32 % a_w, +25 % tyre load vs passive nominal);
#   road_holding 3: still soft (-40 % / +21 %);
# - reward normalised by road intensity, road_holding 40 / 80, gamma 0.99, ISO roads only,
#   1.1M steps: -24.1 % / +6.0 % and -17.5 % / +0.9 % held-out (reduced fidelity). A constant
#   mid valve setting (action 0) already gives -22.6 % / +6.9 %: PPO learned little more than
#   a softer passive damper;
# - passive-normalised reward with events (as SAC), road_holding 1.2, gamma 0.99 / 0.98 / 0.95,
#   log_std_init 0 / -1: training returns flat within 1M steps; on the evaluation roads
#   a_w x0.83-0.85, tyre x1.01-1.03 (skyhook: x0.81, x1.03).
# Kept from those: gamma 0.95 with gae_lambda 0.9 (the valve acts within a few steps),
# log_std_init -1 (less dithering of the valve than a unit-std Gaussian clipped to [-1, 1]),
# 16 cars x 512 steps per update, minibatch 512 (PPO's update cost: ~2,000 steps/s with two
# runs sharing the machine, so 2.2M steps take ~20 min). The rest is RL Zoo's usual PPO.

MonoShock-v0:
  n_timesteps: 2200000
  policy: 'MlpPolicy'
  n_envs: 16
  normalize: true
  env_kwargs:
    fidelity: reduced
    reward_weights: {road_holding: 1.5}
    overrides: [reward.normalise_by=passive, road.events_per_km=10.0, "road.class_weights=[0.25, 0.25, 0.25, 0.25]"]
  n_steps: 512
  batch_size: 512
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.95
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"

# Not read by RL Zoo (it only reads the MonoShock-v0 block): how scripts/train.py runs and
# checks the training (agents.training.RunSettings). Frequencies in timesteps over all envs.
# The evaluation roads are from the benchmark's tuning split (road seed 1), not its held-out one.
# (Under RL Zoo, set NUMBA_NUM_THREADS=1 in the environment for the same one-thread physics.)
training:
  eval_freq: 100000
  checkpoint_freq: 250000
  eval_scenarios:
    - {name: iso_B_30mps_s1, road_class: B, speed_mps: 30.0, road_seed: 1}
    - {name: iso_C_20mps_s1, road_class: C, speed_mps: 20.0, road_seed: 1}
    - {name: iso_D_10mps_s1, road_class: D, speed_mps: 10.0, road_seed: 1}
  baselines: [passive_nominal, skyhook]
