# The distilled creep-target student on suite v2 (issue 40): the method of agents/distill.yml (DAgger
# distillation of the privileged oracle's creep targets into the creep threshold of the designed
# wear_pi_retuned loop), trained on suite v2's families (their training seeds) on LocoTraction-v4, the
# loop with suite v2's tuning (baselines/tuned/v2/).  Shipped as distilled_v2 and distilled_v2_seed1000 ...
# _seed4000 (five seeds; they supersede the suite v1 students of agents/distill.yml), ~8.5 min a seed on
# the 2-core machine, two at once.  The warm start of train.py's default, agents/ppo_anchored.yml (issue 41):
# python train.py --hyperparams agents/distill_v2.yml --seed S -o runs/distill_v2_sS
algo: distill
env_id: LocoTraction-v4
distill:
  base: wear_pi_retuned
  suite: v2
  tuning: v2
  alpha: 0.5
  families: all
  episodes_per_family: 8
  rounds: 4
  epochs: 20
  batch_size: 8192
  learning_rate: 1.0e-3
  hidden: [64, 64]
