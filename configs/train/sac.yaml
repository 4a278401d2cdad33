# SAC on MonoShock-v0, in RL Baselines3 Zoo's hyperparameter format: read by scripts/train.py
# (agents/training.py) and, unchanged, by
#   python -m rl_zoo3.train --algo sac --env MonoShock-v0 --gym-packages shockenv -conf configs/train/sac.yaml
#
# STARTING POINT, NOT TUNED. SAC is the usual first choice for continuous control of this kind
# (off-policy, so every 200 Hz transition is reused many times). The values are SB3/RL Zoo's
# usual SAC settings (lr 3e-4, batch 256, tau 0.005, automatic entropy), adapted to the task
# only by reasoning and by cost:
# - 200 Hz control, 2000-step (10 s) episodes; body mode ~1.2 Hz (~170 steps), wheel hop
#   ~10 Hz (~20 steps). gamma 0.99: horizon 100 steps = 0.5 s, half a body period.
# - n_envs 4, train_freq 1, gradient_steps 2: one update per two transitions (4 cars step
#   together, two gradient steps per env step). The gradient steps, not the physics, cost
#   the time: 4 cars step in ~0.2 ms, one SAC update (batch 256, one torch thread) took
#   12.2 ms with two 256-unit layers, 6.0 ms with 128 and 4.4 ms with 64 on the dev machine.
# - net_arch [128, 128] instead of RL Zoo's [256, 256]: half the update cost, and the input is
#   only ~10 numbers (a choice by cost, not by comparing results).
# - learning_starts 10000 (five episodes of uniform random actions fill the buffer with
#   soft-to-firm switching on several roads); buffer 500000 transitions (~250 episodes).
# - normalize observations only: the per-step reward is already of order one (about -1 to -2
#   on class B-C roads: Wk-weighted a^2 in (m/s^2)^2), and SAC's automatic entropy
#   coefficient adapts to the reward scale.
# - fidelity reduced (quasi-static port valves), because it steps ~1.6x faster. Measured env
#   speed (MonoShockSB3VecEnv, random actions, one numba thread, two runs on the shared 2-core
#   dev machine at load 2-3): 8 cars batched full 11,100-17,600 steps/s, reduced
#   19,300-28,900 steps/s; 1 car full 10,900-15,300, reduced 16,100-16,400. (Two numba threads
#   on that busy machine: 2,500-6,500 steps/s batched, hence training.numba_threads = 1.)
#   Evaluate on the full model too: scripts/evaluate.py RUN --fidelity full.
# Tuned values will replace these (rl_zoo3 -optimize, or our own sweeps); none has been tuned yet.
MonoShock-v0:
  n_timesteps: 1000000
  policy: 'MlpPolicy'
  n_envs: 4
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_kwargs:
    fidelity: reduced
  learning_rate: 0.0003
  buffer_size: 500000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 2
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[128, 128])"

# Not read by RL Zoo (it only reads the MonoShock-v0 block): how scripts/train.py runs and
# checks the training (agents.training.RunSettings). Frequencies in timesteps over all envs.
# (Under RL Zoo, set NUMBA_NUM_THREADS=1 in the environment for the same one-thread physics.)
training:
  eval_freq: 20000
  checkpoint_freq: 100000
  eval_scenarios:
    - {name: iso_B_30mps_s1, road_class: B, speed_mps: 30.0, road_seed: 1}
    - {name: iso_C_20mps_s1, road_class: C, speed_mps: 20.0, road_seed: 1}
    - {name: iso_D_10mps_s1, road_class: D, speed_mps: 10.0, road_seed: 1}
  baselines: [passive_nominal, skyhook]
