# PPO on MonoShock-v0 with Ray RLlib (new API stack): shockenv train --engine rllib --algo ppo.
# Format: agents/rllib/config.py. The env and reward are those of configs/train/ppo_oracle.yaml (the SB3
# path), on the measurable observation (obs_mode sensors: accelerometers and ride height), so the
# two engines can be compared; PPO's settings follow ppo_oracle.yaml where RLlib has the same knob
# (8192 transitions per update, minibatch 256, 10 epochs, lr 1e-4, gamma 0.99, lambda 0.95,
# clip 0.2, [64, 64] tanh). Differences from the SB3 path: no VecNormalize (the env's
# observations are already scaled to order one; the RLModule reads them as they are, which keeps
# the evaluated policy identical to the trained one), no warm start, and RLlib's own initial
# log-std (0, i.e. exploration noise of std 1 on a [-1, 1] action: expect slower early learning
# than ppo_oracle.yaml's -1.5). Not tuned: a starting point for the RLlib path, not a shipped policy.
algo: ppo
iterations: 120                     # x 8192 env steps: ~1M, as ppo_oracle.yaml
seed: 0
env_kwargs:
  fidelity: reduced
  obs_mode: sensors
  reward_weights: {road_holding: 2.0}
  overrides: [reward.normalise_by=passive, reward.relative_to_passive=true, road.events_per_km=5.0,
              "road.class_weights=[0.25, 0.25, 0.25, 0.25]"]
env_runners:
  num_env_runners: 0                # sampling in the driver: fastest on this 2-core machine (scripts/
                                    # bench_rllib_scaling.py: ~5.6k env steps/s vs ~2.8k with 1 runner); raise
                                    # it on a cluster or a many-core machine
  num_envs_per_env_runner: 16       # one batched, compiled step for all 16 cars
  vectorize: vector_entry_point
  rollout_fragment_length: 512      # 16 cars x 512 steps = the 8192-step train batch
training:                           # PPOConfig.training() keyword arguments
  train_batch_size_per_learner: 8192
  minibatch_size: 256
  num_epochs: 10
  lr: 0.0001
  gamma: 0.99
  lambda_: 0.95
  clip_param: 0.2
  entropy_coeff: 0.0
  vf_loss_coeff: 0.5
  grad_clip: 0.5
model:
  fcnet_hiddens: [64, 64]
  fcnet_activation: tanh
run:
  torch_threads: 1
  numba_threads: 1
  checkpoint_every: 40
# --tune: every combination of seeds x grid values is one trial (here 3 x 2 x 2 = 12), each of
# `iterations` iterations; the best by its last reported mean training return becomes the run.
tune:
  seeds: [0, 1, 2]
  grid:
    lr: [0.0001, 0.0003]
    gamma: [0.95, 0.99]
  iterations: 40
  metric: env_runners/episode_return_mean
  mode: max
  max_concurrent_trials: 1
