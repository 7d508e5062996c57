n_envs: 128
n_timesteps: 2000000
suite:
  version: v2
  families:
  - thesis
  - low_adhesion_mixed
  - frequent_changes
  - mu0_field
  - crawling
  - ruling_grade
  - latency
  - radar_bias
  - tacho_fault
  - crawling_oil
  - part_throttle
  - notch_changes
  - very_low_adhesion
  - blends
  - long_grade
  - envelope_check
  weights:
    thesis: 1.0
    low_adhesion_mixed: 1.0
    frequent_changes: 1.0
    mu0_field: 1.0
    crawling: 1.0
    ruling_grade: 1.0
    latency: 1.0
    radar_bias: 1.0
    tacho_fault: 1.0
    crawling_oil: 1.0
    part_throttle: 1.0
    notch_changes: 1.0
    very_low_adhesion: 1.0
    blends: 1.0
    long_grade: 1.0
    envelope_check: 1.0
env_id: LocoTraction-v4
env_kwargs:
  version: LocoTraction-v4
  parameter_set: realistic
  integrator: trbdf2_balanced
  friction_events: located
  condition_set: monotone_oil
  privileged: true
algo: anchored_ppo
anchor_coef: 1.0
anchor_target: oracle
action_mode: residual
residual:
  base: student:distilled_v2_fresh
  target: log_thresholds
  scale: 0.5
  alpha: 0.1
  shared_axles: false
asymmetric_critic: true
critic_warmup: 250000
n_steps: 128
batch_size: 4096
n_epochs: 10
gamma: 0.98
gae_lambda: 0.95
learning_rate: 0.0003
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
policy_kwargs:
  net_arch:
  - 64
  - 64
  log_std_init: -1.0
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
seed: 0
frame_stack: 1
hyperparams_file: agents/ppo_teacher.yml
