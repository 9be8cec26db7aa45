# rl-zoo3 hyperparameters for TQC (sb3-contrib) on the HeliMan-Gym tasks (agents/configs/tqc;
# docs/training.md):
#   python -m rl_zoo3.train --algo tqc --env HeliMan/Traverse-v1 --gym-packages heliman_env \
#       --conf-file "$(python -m heliman_env.zoo tqc)"
# vec_env_wrapper heliman_env.zoo.NativeVecEnv: the native batched env instead of rl-zoo3's DummyVecEnv.
# `default` serves every registered task without an entry of its own (rl-zoo3 takes the env id's
# entry, else `default`): a new task needs no line here. Entries override keys of the default.

default: &default
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  vec_env_wrapper: heliman_env.zoo.NativeVecEnv
  normalize: "{'norm_obs': True, 'norm_reward': True, 'gamma': 0.99}"
  learning_rate: !!float 3e-4
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 4
  ent_coef: auto
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: "dict(log_std_init=-3.0, net_arch=[256, 256], n_quantiles=25, n_critics=2)"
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
