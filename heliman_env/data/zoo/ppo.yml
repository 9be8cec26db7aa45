# rl-zoo3 hyperparameters for PPO on the HeliMan-Gym tasks (the project's PPO settings at a 0.5 s control
# period: agents/configs and docs/training.md):
#   python -m rl_zoo3.train --algo ppo --env HeliMan/Traverse-v1 --gym-packages heliman_env \
#       --conf-file "$(python -m heliman_env.zoo ppo)"
# vec_env_wrapper heliman_env.zoo.NativeVecEnv swaps the n single envs rl-zoo3 makes for the native batched
# env (one plant for all n aircraft; delete the line to train on rl-zoo3's own DummyVecEnv).
# env_kwargs are written out in full so that the run records its settings (heliman bench reads them back:
# --controller sb3:ppo:logs/ppo/HeliMan-Traverse-v1_1).
# `default` serves every registered task without an entry of its own (rl-zoo3 takes the env id's
# entry, else `default`): a new task needs no line here. Entries override keys of the default.

default: &default
  n_envs: 32
  n_timesteps: !!float 3e6
  policy: MlpPolicy
  vec_env_wrapper: heliman_env.zoo.NativeVecEnv
  normalize: "{'norm_obs': True, 'norm_reward': True, 'gamma': 0.99}"
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[128, 128], vf=[128, 128]), activation_fn=nn.Tanh)"
  env_kwargs:
    disturbance: mixed
    control_period: 0.5
    actions: full

HeliMan/Straighten-v1:
  <<: *default

HeliMan/Traverse-v1:
  <<: *default

HeliMan/Stow-v1:
  <<: *default
  n_timesteps: !!float 6e6
