# train.py's default (issue 41, 2026-12-25, third change): agents/ppo_teacher.yml from better students, each seed from
# its own: the residual's base is the student `distilled_v2_fresh` for seed 0 and `distilled_v2_fresh_seed<S>` for
# seed S (student_per_seed; agents/distill_v2_fresh.yml, DAgger with fresh training episodes every round), everything
# else ppo_teacher.yml's (PPO's loss plus anchor_coef · mean (μ − r*)², r* the oracle's residual over the student;
# asymmetric critic; 2 M steps).  Rows N and O of docs/training.md.
#   python train.py --seed S -o runs/ppo_fresh_sS
n_envs: 128
n_timesteps: 2_000_000
suite:
  version: v2
  families: all
env_id: LocoTraction-v4
env_kwargs: {}
algo: anchored_ppo
anchor_coef: 1.0
anchor_target: oracle
action_mode: residual
student_per_seed: true
residual:
  base: "student:distilled_v2_fresh"
  target: log_thresholds
  scale: 0.5
  alpha: 0.1
  shared_axles: false
asymmetric_critic: true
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
