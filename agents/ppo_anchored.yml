# train.py's default (issue 41): PPO (stable-baselines3) from the distilled student, anchored to it.
# agents/ppo_v2.yml's residual on the shipped student `distilled_v2` with its asymmetric critic (the critic reads
# the privileged true-μ0 columns, the actor only measurements), trained by agents/anchored_ppo.py (PPO's loss plus
# anchor_coef · mean μ², the policy's mean pulled back to the residual's zero, the student).  Shipped as
# ppo_anchored (--seed 0) and ppo_anchored_seed1000 ... _seed4000 (docs/training.md, issue 41); the distillation
# that gives the warm start stays available: --hyperparams agents/distill_v2.yml.
#   python train.py --seed S -o runs/ppo_anchored_sS
# * anchor_coef 1.0: the anchor term is then as large as PPO's surrogate loss once the mean has moved by ≈ 0.1
#   (a threshold × exp(0.05), 5 %; the unanchored row G had moved that far within 40 k steps of a smoke run).
# * n_timesteps 3 M (≈ 24 min with another run beside it on the 2-core machine); every other entry is ppo_v2.yml's.
n_envs: 128
n_timesteps: 3_000_000
suite:
  version: v2
  families: all
env_id: LocoTraction-v4
env_kwargs: {}
algo: anchored_ppo
anchor_coef: 1.0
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
