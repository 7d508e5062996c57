# Off-policy comparison for issue 13 (train.py --hyperparams agents/tqc.yml): sb3-contrib TQC
# (Kuznetsov et al., "Controlling Overestimation Bias with Truncated Mixture of Continuous
# Distributional Quantile Critics", ICML 2020) on the same residual parameterisation and base as
# agents/ppo.yml, so the two differ only in the learning algorithm.  From RL-Zoo's TQC settings for
# the PyBullet tasks: lr 7.3e-4, gamma 0.98, tau 0.02, batch 256, log_std_init -3,
# 256x256 nets.  Ours: buffer 3e5, learning_starts 1e4, no gSDE (it lost on PPO,
# attempt 14d), top_quantiles_to_drop_per_net 2 (sb3-contrib's default).  With 64 copies one env step
# yields 64 transitions; one gradient step per env step (one update per 64 transitions, the zoo's is
# one per transition), because an update costs ~40 ms on one core here (a probe with 8 per env step:
# 272 env steps/s, so a 1 M-step run would take ~80 min).
# Its evaluation reward: docs/training.md (attempt 15).
algo: tqc
n_envs: 64
n_timesteps: 1_000_000
policy: MlpPolicy
action_mode: residual
residual:
  base: wear_pi_retuned
  target: thresholds
  scale: 0.5
  alpha: 0.1
  shared_axles: false
learning_rate: 7.3e-4
buffer_size: 300_000
batch_size: 256
learning_starts: 10_000
train_freq: 1
gradient_steps: 1
gamma: 0.98
tau: 0.02
top_quantiles_to_drop_per_net: 2
policy_kwargs:
  net_arch: [256, 256]
  log_std_init: -3.0
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
env_kwargs: {}
