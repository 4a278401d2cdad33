# SAC on MonoShock-v0 with Ray RLlib (new API stack): shockenv train --engine rllib --algo sac.
# Format: agents/rllib/config.py. Env and reward as configs/train/sac_oracle.yaml (the SB3 path), on the
# measurable observation (obs_mode sensors). SAC settings as sac_oracle.yaml where RLlib has the knob:
# lr 3e-4 for actor, critic and temperature, batch 256, tau 0.005, gamma 0.95, 10k steps before
# learning, a 1M-transition buffer (uniform sampling, as SB3's), [64, 64]. No observation
# normalisation (the env scales its observations to order one). One iteration is one RLlib
# training step loop of at least one second; `iterations` bounds the run. Not tuned.
algo: sac
iterations: 600
seed: 0
env_kwargs:
  fidelity: reduced
  obs_mode: sensors
  reward_weights: {road_holding: 1.5}
  overrides: [reward.normalise_by=passive, road.events_per_km=10.0, "road.class_weights=[0.25, 0.25, 0.25, 0.25]"]
env_runners:
  num_env_runners: 0                # as rllib_ppo.yaml: on 2 cores the driver samples fastest
  num_envs_per_env_runner: 8
  vectorize: vector_entry_point
  rollout_fragment_length: 1
training:                           # SACConfig.training() keyword arguments
  actor_lr: 0.0003
  critic_lr: 0.0003
  alpha_lr: 0.0003
  gamma: 0.95
  tau: 0.005
  train_batch_size_per_learner: 256
  num_steps_sampled_before_learning_starts: 10000
  replay_buffer_config: {type: EpisodeReplayBuffer, capacity: 1000000}
model:
  fcnet_hiddens: [64, 64]
  fcnet_activation: relu
run:
  torch_threads: 1
  numba_threads: 1
  checkpoint_every: 200
tune:
  seeds: [0, 1, 2]
  grid:
    gamma: [0.95, 0.99]
  iterations: 200
  metric: env_runners/episode_return_mean
  mode: max
  max_concurrent_trials: 1
