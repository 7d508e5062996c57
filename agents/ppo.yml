# Default PPO hyperparameters for LocoTraction-v0 (train.py --hyperparams).
# Start: RL-Zoo's continuous-control PPO settings (MuJoCo/PyBullet: gae_lambda 0.95,
# clip 0.2, lr 3e-4, small MLP); large batches (128 copies x 128 steps = 16 384 samples
# per update) keep the update cost down on two cores, and 128 copies amortise the
# per-step Python overhead.  gamma 0.98: creep settles in a few tens of milliseconds (a few
# control periods), so a 0.5 s horizon suffices.  The attempts behind each choice, with their
# held-out evaluation rewards: docs/training.md.
n_envs: 128
n_timesteps: 3_000_000
policy: MlpPolicy
# The policy supervises the designed wear_pi (agents/residual.py): per axle it scales wear_pi's
# creep and P/A thresholds by 1 + 0.5 r, r the low-passed output; u = 0 is wear_pi exactly.
# Earlier default 'lowpass' (policy output -> filtered torque compensation): 0.700 held-out eval
# reward/step at 12 M steps against wear_pi's 0.712; torque residuals on wear_pi: 0.709.
action_mode: residual
residual:
  base: wear_pi
  target: thresholds
  scale: 0.5
  shared_axles: false
# env steps with the policy held at its start (wear_pi) while the value network learns
critic_warmup: 250_000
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
