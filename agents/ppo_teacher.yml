# train.py's default on 2026-12-25 until agents/ppo_fresh.yml (issue 41): PPO (stable-baselines3) from the distilled student, anchored to the
# privileged oracle's residual instead of to the student (agents/anchored_ppo.py, anchor_target: oracle; kickstarting).
# agents/ppo_anchored.yml's residual on the shipped student `distilled_v2` with its asymmetric critic, trained by
# PPO's loss plus anchor_coef · mean (μ − r*)², r* = clip((ln s*_oracle − ln s_student) / scale, −1, 1) the residual
# that would have set the oracle's creep target at the visited state (agents/residual.py, Residual.label_teacher;
# read from the privileged env during training only: the actor sees measurements, as before).
#   python train.py --hyperparams agents/ppo_teacher.yml --seed S -o runs/ppo_teacher_sS
# * anchor_target oracle: row K of docs/training.md (two pilots, 1.5 M steps: held-out return 1172.36 and 1172.21
#   against the warm start's 1171.04, outside the ±0.6 band in which row I's anchored seeds wandered).
# * n_timesteps 2 M (≈ 55 min with five runs at once on the 2-core machine); every other entry is ppo_anchored.yml's.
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
residual:
  base: "student:distilled_v2"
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
