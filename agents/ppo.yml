# Default PPO hyperparameters for LocoTraction-v0 (train.py --hyperparams).
# Start: RL-Zoo's continuous-control PPO settings (MuJoCo/PyBullet: gae_lambda 0.95,
# clip 0.2, lr 3e-4, small MLP); large batches (128 copies x 128 steps = 16 384 samples
# per update) keep the update cost down on two cores, and 128 copies amortise the
# per-step Python overhead (13.7k steps/s against 9.2k with 64 on the 2-core machine).  gamma 0.98: creep settles in a
# few tens of milliseconds (a few control periods), so a 0.5 s horizon suffices.
n_envs: 128
n_timesteps: 12_000_000
policy: MlpPolicy
# Policy output u -> env action a_prev + 0.5 (u - a_prev) ('lowpass', agents/wrappers.py): with the
# plain 'absolute' map PPO settled on bang-bang outputs (held-out eval reward/step 0.696 at 12 M,
# 0.695 at 20 M steps); 'envelope_relative' learned slower (-0.24 at 4 M steps against 0.68).
action_mode: lowpass
n_steps: 128
batch_size: 4096
n_epochs: 10
gamma: 0.98
gae_lambda: 0.95
learning_rate: 3.0e-4
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
policy_kwargs:
  net_arch: [64, 64]
  log_std_init: -1.0
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
env_kwargs: {}
