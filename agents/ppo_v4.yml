# PPO on LocoTraction-v4 and suite v2 (issues 40, 41 item 4): agents/ppo.yml's method and settings (its
# comments give the reasons) retrained on the benchmark's version, over all suite v2 families (their training
# seeds; evaluation on their tuning seeds), with the base wear_pi_retuned on suite v2's tuning
# (baselines/tuned/v2/).  Shipped as ppo_v4 (--seed 0) and ppo_v4_seed1000 ... ppo_v4_seed4000, which supersede
# the LocoTraction-v1 agents ppo, ppo_seed1000, ppo_seed2000:
#   python train.py --hyperparams agents/ppo_v4.yml --seed S -o runs/ppo_v4_S
# The per-axle residual scales the base's creep and P/A thresholds by 1 + 0.5 r, r the output low-passed with
# alpha 0.1 (agents/residual.py); r = 0 is the base exactly.  Not the default learner (train.py's default is
# agents/ppo_anchored.yml, PPO from the distilled student, issue 41, whose agents supersede these).
n_envs: 128
n_timesteps: 3_000_000
suite:
  version: v2
  families: all
env_id: LocoTraction-v4
env_kwargs: {}
policy: MlpPolicy
action_mode: residual
residual:
  base: wear_pi_retuned
  tuning: v2
  target: thresholds
  scale: 0.5
  alpha: 0.1
  shared_axles: false
# env steps with the policy held at its start (the base) while the value network learns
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
