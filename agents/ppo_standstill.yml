# Row P of docs/training.md (issue 41, 2026-12-25, fourth change): agents/ppo_fresh.yml with standstill starts in
# training.  Suite v2 starts every episode at speed, so neither the students nor ppo_fresh's PPO stage ever met a
# start from rest, and from standstill on low adhesion (tools/heldout.py) PPO was level with its students.  Here a
# share of the low-adhesion families' training copies start every episode from rest (suite.standstill,
# agents/suite_env.py); the tools.heldout cases keep their own seed block, so their episodes stay unseen.
#   python train.py --hyperparams agents/ppo_standstill.yml --seed S -o runs/ppo_standstill_sS
n_envs: 128
n_timesteps: 2_000_000
suite:
  version: v2
  families: all
  standstill: {very_low_adhesion: 0.5, low_adhesion_mixed: 0.5, crawling: 0.25, frequent_changes: 0.25, mu0_field: 0.25}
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
