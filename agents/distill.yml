# Issue 30's learned controller on suite v1 (train.py's default until issue 40; now agents/ppo_anchored.yml): distillation of the privileged
# oracle's creep targets into a non-privileged per-axle student that sets the creep threshold of the
# designed wear_pi_retuned loop (suite v1 tuning), trained by DAgger on suite v1's families (their
# training seeds).  agents/distill.py holds the method and DEFAULTS; the entries here override them.
# The attempts behind it (PPO on the same families, memory, the threshold range): docs/training.md.
# PPO: python train.py --hyperparams agents/ppo.yml
algo: distill
env_id: LocoTraction-v1
distill:
  base: wear_pi_retuned
  tuning: v1
  alpha: 0.5
  families: all
  episodes_per_family: 8
  rounds: 4
  epochs: 20
  batch_size: 8192
  learning_rate: 1.0e-3
  hidden: [64, 64]
