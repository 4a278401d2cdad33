# PPO on MonoShock-v0, in RL Baselines3 Zoo's hyperparameter format: read by scripts/train.py
# (agents/training.py) and, unchanged, by
#   python -m rl_zoo3.train --algo ppo --env MonoShock-v0 --gym-packages shockenv -conf configs/train/ppo.yaml
#
# STARTING POINT, NOT TUNED. The values are SB3/RL Zoo's usual PPO settings for continuous
# control (MuJoCo-style: lr 3e-4, 10 epochs, clip 0.2, GAE 0.95, two 64-unit layers, obs and
# reward normalisation), adapted to the task's time scales only by reasoning:
# - 200 Hz control, 2000-step (10 s) episodes. The body mode is ~1.2 Hz (~170 steps per
#   period), the wheel hop ~10 Hz (~20 steps). gamma 0.99 gives a horizon 1/(1-gamma) = 100
#   steps = 0.5 s, about half a body period: long enough to see what a valve setting does to
#   the body motion, short enough for low-variance advantages (the reward is a dense
#   per-step penalty, so no long credit assignment is needed).
# - n_envs 8 x n_steps 512 = 4096 transitions per update: two updates per 2000-step episode
#   length and 8 different roads in every batch; batch_size 256 -> 16 minibatches per epoch.
# - ent_coef 0: the Gaussian's own std explores; the action is clipped to [-1, 1].
# - fidelity reduced (quasi-static port valves), because it steps ~1.6x faster. Measured env
#   speed (MonoShockSB3VecEnv, random actions, one numba thread, two runs on the shared 2-core
#   dev machine at load 2-3): 8 cars batched full 11,100-17,600 steps/s, reduced
#   19,300-28,900 steps/s; 1 car full 10,900-15,300, reduced 16,100-16,400. (Two numba threads
#   on that busy machine: 2,500-6,500 steps/s batched, hence training.numba_threads = 1.)
#   Evaluate on the full model too: scripts/evaluate.py RUN --fidelity full.
# Tuned values will replace these (rl_zoo3 -optimize, or our own sweeps); none has been tuned yet.
MonoShock-v0:
  n_timesteps: 2000000
  policy: 'MlpPolicy'
  n_envs: 8
  normalize: true
  env_kwargs:
    fidelity: reduced
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64])"

# Not read by RL Zoo (it only reads the MonoShock-v0 block): how scripts/train.py runs and
# checks the training (agents.training.RunSettings). Frequencies in timesteps over all envs.
# (Under RL Zoo, set NUMBA_NUM_THREADS=1 in the environment for the same one-thread physics.)
training:
  eval_freq: 50000
  checkpoint_freq: 250000
  eval_scenarios:
    - {name: iso_B_30mps_s1, road_class: B, speed_mps: 30.0, road_seed: 1}
    - {name: iso_C_20mps_s1, road_class: C, speed_mps: 20.0, road_seed: 1}
    - {name: iso_D_10mps_s1, road_class: D, speed_mps: 10.0, road_seed: 1}
  baselines: [passive_nominal, skyhook]
