# PPO on suite v2 (issue 41), warm-started from the distilled student, with an asymmetric critic: issue 41's
# first candidate default; train.py's default is its anchored form, agents/ppo_anchored.yml.
#   python train.py --hyperparams agents/ppo_v2.yml -o runs/ppo_v2
# * The policy supervises the distilled student on suite v2 (agents/distill_v2.yml, shipped as `distilled_v2`;
#   another student: -p "residual={base: 'student:runs/distill_v2_s1000'}", a shipped name or a train.py dir).
#   The student sets each axle's creep threshold of its designed wear_pi_retuned loop (suite v2 tuning) to
#   exp(low-pass(ln s)); the residual multiplies it by exp(0.5 r) (0.61-1.65 x), r the policy's output low-passed
#   with alpha 0.1 (r += 0.1 (u - r)); the P/A threshold stays the student loop's.  r = 0 is the student exactly,
#   and a fresh policy outputs u ~ 0, so training starts at the student (agents/residual.py).
# * asymmetric_critic: the envs are privileged (true_mu0_1..6 in the observation); the critic reads all of it,
#   the actor only the measured columns and the residual's (agents/asymmetric.py), so the trained agent runs on
#   the ordinary env (agents.load(...).bind(env) reads its actor's columns by name).
# * Everything else is agents/ppo.yml's (its comments give the reasons), on the suite's families (their training
#   seeds; evaluation on their tuning seeds).
# * n_timesteps 8 M: ~40 min alone on the 2-core machine, measured on half of it (docs/training.md, issue 41
#   row G: 4 M steps in 1153 s, 3,470 steps/s with four evaluations).  At 4 M the held-out return had fallen
#   monotonically and the benchmark IQM was 0.950 against the student's 0.957 (CIs overlapping).  Anchored to the
#   student (agents/ppo_anchored.yml, rows H-J, the default) it stops falling and stays equal to the student.
n_envs: 128
n_timesteps: 8_000_000
suite:
  version: v2
  families: all
env_id: LocoTraction-v4
env_kwargs: {}
action_mode: residual
residual:
  base: "student:distilled_v2"
  target: log_thresholds
  scale: 0.5
  alpha: 0.1
  shared_axles: false
# the policy is agents.asymmetric.AsymmetricActorCriticPolicy (no `policy` entry: only MlpPolicy's may be named)
asymmetric_critic: true
# env steps with the policy held at its start (the student) while the value network learns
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
