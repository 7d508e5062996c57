# PPO from the distilled student anchored to the oracle's residual (agents/ppo_teacher.yml) with the residual's
# authority doubled: residual scale 1.0 (the threshold moves by up to e^±1 from the student's, not e^±0.5).
# Why (docs/training.md, row L): at part throttle the student's creep threshold is off the oracle's s* by more than
# scale 0.5 can correct on part of the axle-steps (r* at its clip on 13 % of them on part_throttle's first 8 tuning
# episodes: python -m tools.warm_start_eval agents/zoo/ppo_teacher --agreement part_throttle);
# row K's pilot at scale 1.0 (runs/kick_b) ended level with scale 0.5 on the tuning episodes (1172.45 against
# 1172.36) with a higher ceiling (the oracle's own residual: 1178.09 against 1176.35).
#   python train.py --hyperparams agents/ppo_teacher_wide.yml --seed S -o runs/ppo_teacher_wide_sS
# Result (row L): five seeds level with ppo_teacher's on the benchmark (headline −0.001 [−0.002, 0.000], part
# throttle −0.008 [−0.035, 0.018]): tried, not shipped, not the default.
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
  scale: 1.0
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
